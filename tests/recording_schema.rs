#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
//! The recordings against their schema, `docs/recording-schema.md` (the one source of their entity
//! paths): real runs are written to `.rrd` files, read back with Rerun's own decoder, and every
//! documented entity path must be there with a component of its documented archetype, static or on
//! the timeline as documented, and every entity in the file must be documented. The run
//! recording is checked on two runs that between them write every documented row; the analysis
//! recording on the probe analysis of a synthetic record.

use re_chunk::Chunk;
use re_log_encoding::rrd::DecoderApp;
use re_log_types::LogMsg;
use rig_tests::run_toml;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use twin::ModelKind;

const SCHEMA: &str = include_str!("../docs/recording-schema.md");

/// A fresh directory under the system's temporary one, removed when dropped.
struct TempDir(std::path::PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("rig-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a temporary directory");
        TempDir(dir)
    }

    fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// One row of a schema table.
#[derive(Clone, Debug)]
struct Row {
    /// The entity path as written, placeholders and all.
    path: String,
    /// The archetype's short name (`Scalars`).
    archetype: String,
    /// Whether the unit column says "static".
    is_static: bool,
    /// The meaning column.
    meaning: String,
}

/// Splits a Markdown table row on the pipes that are not escaped (`\|`).
fn cells(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cell = String::new();
    let mut chars = line.trim().trim_start_matches('|').chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                cell.push('|');
                chars.next();
            }
            '|' => out.push(std::mem::take(&mut cell).trim().to_owned()),
            _ => cell.push(c),
        }
    }
    out
}

/// The rows of the first table after the heading that starts with `heading`.
fn table(heading: &str) -> Vec<Row> {
    let mut lines = SCHEMA
        .lines()
        .skip_while(|l| !l.starts_with(heading))
        .skip(1)
        .take_while(|l| !l.starts_with("## "))
        .skip_while(|l| !l.starts_with('|'));
    let header = cells(lines.next().expect("the table's header"));
    assert_eq!(
        header[..4],
        ["entity path", "archetype", "unit / frame", "meaning"],
        "{heading}: columns"
    );
    let rows: Vec<Row> = lines
        .skip(1) // |---|
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            let c = cells(l);
            let strip = |s: &str| {
                s.strip_prefix('`')
                    .and_then(|s| s.strip_suffix('`'))
                    .unwrap_or_else(|| panic!("{heading}: `{s}` is not in backticks"))
                    .to_owned()
            };
            Row {
                path: strip(&c[0]),
                archetype: strip(&c[1]),
                is_static: c[2].starts_with("static"),
                meaning: c[3].clone(),
            }
        })
        .collect();
    assert!(rows.len() > 5, "{heading}: {} rows", rows.len());
    rows
}

/// The values a placeholder takes, from the row's meaning column: "`{p}` = a, b, c", each value
/// a backticked word or a bare one, or a range "1 … N" whose end may be a symbol from `symbols`.
fn placeholder_values(row: &Row, name: &str, symbols: &BTreeMap<&str, usize>) -> Vec<String> {
    let key = format!("`{{{name}}}` = ");
    let at = row.meaning.find(&key).unwrap_or_else(|| {
        panic!(
            "{}: the meaning does not list `{{{name}}}`'s values",
            row.path
        )
    });
    let mut rest = &row.meaning[at + key.len()..];
    let word = |s: &str| -> Option<(String, usize)> {
        if let Some(inner) = s.strip_prefix('`') {
            let end = inner.find('`')?;
            Some((inner[..end].to_owned(), end + 2))
        } else {
            let end = s
                .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                .unwrap_or(s.len());
            (end > 0).then(|| (s[..end].to_owned(), end))
        }
    };
    let number = |s: &str| -> usize {
        s.parse()
            .ok()
            .or_else(|| symbols.get(s).copied())
            .unwrap_or_else(|| panic!("{}: `{s}` is neither a number nor known", row.path))
    };
    let mut values = Vec::new();
    while let Some((first, used)) = word(rest) {
        rest = &rest[used..];
        if let Some(after) = rest.strip_prefix(" … ") {
            let (last, used) = word(after).unwrap_or_else(|| panic!("{}: a range", row.path));
            rest = &after[used..];
            values.extend((number(&first)..=number(&last)).map(|v| v.to_string()));
        } else {
            values.push(first);
        }
        match rest.strip_prefix(", ") {
            Some(r) => rest = r,
            None => break,
        }
    }
    assert!(!values.is_empty(), "{}: no values for {{{name}}}", row.path);
    values
}

/// The row's paths with every placeholder filled in.
fn expand(row: &Row, symbols: &BTreeMap<&str, usize>) -> Vec<String> {
    let mut paths = vec![row.path.clone()];
    while let Some(open) = paths[0].find('{') {
        let close = open + paths[0][open..].find('}').expect("a closing brace");
        let name = paths[0][open + 1..close].to_owned();
        let values = placeholder_values(row, &name, symbols);
        let key = format!("{{{name}}}");
        paths = paths
            .iter()
            .flat_map(|p| values.iter().map(|v| p.replacen(&key, v, 1)))
            .collect();
    }
    paths
}

/// What a recording holds for one entity path and archetype.
#[derive(Default, Debug)]
struct Logged {
    static_chunks: usize,
    /// The components of the static chunks (`Points3D:colors`).
    static_components: BTreeSet<String>,
    /// Chunks on a timeline, by timeline name.
    temporal_chunks: BTreeMap<String, usize>,
}

/// What a `.rrd` file holds.
struct Recording {
    /// (entity path, archetype short name) → its chunks.
    entries: BTreeMap<(String, String), Logged>,
    /// Components logged without an archetype, as "path: component".
    bare: Vec<String>,
    /// The application ids of the recording store's messages (one is expected).
    application_ids: BTreeSet<String>,
    /// Whether a blueprint chunk came before the first data chunk (Rerun's `/__properties` aside).
    blueprint_first: bool,
}

/// Reads a `.rrd` file with Rerun's decoder: the recording store's chunks (not the blueprint's,
/// nor Rerun's own `/__properties`).
fn read_rrd(path: &Path) -> Recording {
    let file = std::fs::File::open(path).expect("the recording opens");
    let mut rec = Recording {
        entries: BTreeMap::new(),
        bare: Vec::new(),
        application_ids: BTreeSet::new(),
        blueprint_first: false,
    };
    let (mut blueprint_seen, mut data_seen) = (false, false);
    for msg in DecoderApp::decode_lazy(std::io::BufReader::new(file)) {
        let msg = msg.expect("the recording decodes");
        let LogMsg::ArrowMsg(store, arrow) = &msg else {
            continue;
        };
        if !store.is_recording() {
            blueprint_seen = true;
            continue;
        }
        rec.application_ids
            .insert(store.application_id().as_str().to_owned());
        let chunk = Chunk::from_arrow_msg(arrow).expect("an arrow message is a chunk");
        let entity = chunk.entity_path().to_string();
        // Rerun's own `/__properties` (the recording's name) announce the recording: not data.
        if entity.starts_with("/__") {
            continue;
        }
        if !data_seen {
            data_seen = true;
            rec.blueprint_first = blueprint_seen;
        }
        for descriptor in chunk.component_descriptors() {
            let Some(archetype) = descriptor.archetype else {
                rec.bare.push(format!("{entity}: {}", descriptor.component));
                continue;
            };
            let name = archetype
                .full_name()
                .strip_prefix("rerun.archetypes.")
                .unwrap_or(archetype.full_name())
                .to_owned();
            let logged = rec.entries.entry((entity.clone(), name)).or_default();
            if chunk.is_static() {
                logged.static_chunks += 1;
                logged
                    .static_components
                    .insert(descriptor.component.to_string());
            }
            for timeline in chunk.timelines().keys() {
                *logged
                    .temporal_chunks
                    .entry(timeline.as_str().to_owned())
                    .or_default() += 1;
            }
        }
    }
    rec
}

/// Checks a recording against the rows it should hold (`expected`, expanded) and the rows it may
/// hold (`documented`, expanded): the documented archetype at every expected path, static or on
/// `sim_time` as documented, and nothing that is not documented. Returns the failures.
fn check(
    what: &str,
    rec: &Recording,
    expected: &[(String, &Row)],
    documented: &[(String, &Row)],
) -> Vec<String> {
    let mut failures = Vec::new();
    let mut fail = |m: String| failures.push(format!("{what}: {m}"));
    if !rec.bare.is_empty() {
        fail(format!("components without an archetype: {:?}", rec.bare));
    }
    if rec.application_ids != BTreeSet::from([twin_recording::APP_ID.to_owned()]) {
        fail(format!("application ids {:?}", rec.application_ids));
    }
    if !rec.blueprint_first {
        fail("the default layout is not written before the data".to_owned());
    }
    for (path, row) in expected {
        let Some(logged) = rec.entries.get(&(path.clone(), row.archetype.clone())) else {
            fail(format!(
                "{path} ({}) is not in the recording",
                row.archetype
            ));
            continue;
        };
        let timelines: BTreeSet<&str> = logged.temporal_chunks.keys().map(|s| s.as_str()).collect();
        if row.is_static && !timelines.is_empty() {
            fail(format!(
                "{path} ({}) is documented static but lies on {timelines:?}",
                row.archetype
            ));
        }
        if !row.is_static && timelines != BTreeSet::from([twin_recording::TIMELINE]) {
            fail(format!(
                "{path} ({}) is documented on `{}` but lies on {timelines:?}",
                row.archetype,
                twin_recording::TIMELINE
            ));
        }
    }
    // Entities drawn over time have their colour and radius logged statically under the same
    // archetype, except the contact arrows (their colour only) and points (neither): the schema's
    // conventions.
    for (path, row) in expected {
        if row.is_static
            || !["LineStrips3D", "Points3D", "Arrows3D"].contains(&row.archetype.as_str())
        {
            continue;
        }
        let style = rec
            .entries
            .get(&(path.clone(), row.archetype.clone()))
            .map(|l| l.static_components.clone())
            .unwrap_or_default();
        let parts: &[&str] = match row.path.as_str() {
            "/contacts/{name}/arrow" => &["colors"],
            "/contacts/{name}/point" => &[],
            _ => &["colors", "radii"],
        };
        for part in parts {
            if !style.contains(&format!("{}:{part}", row.archetype)) {
                fail(format!("{path} ({}): no static {part}", row.archetype));
            }
        }
    }
    // Every `Scalars` entity also has a static `SeriesLines` (the schema's conventions).
    let scalars: BTreeSet<&String> = documented
        .iter()
        .filter(|(_, r)| r.archetype == "Scalars")
        .map(|(p, _)| p)
        .collect();
    for ((path, archetype), logged) in &rec.entries {
        let known = documented
            .iter()
            .any(|(p, r)| p == path && &r.archetype == archetype);
        let series = archetype == "SeriesLines" && scalars.contains(path);
        if series && (logged.static_chunks == 0 || !logged.temporal_chunks.is_empty()) {
            fail(format!("{path}: its SeriesLines is not static"));
        }
        if !known && !series {
            fail(format!("{path} ({archetype}) is not documented"));
        }
    }
    for (path, row) in expected {
        if row.archetype == "Scalars"
            && !rec
                .entries
                .contains_key(&(path.clone(), "SeriesLines".into()))
        {
            fail(format!("{path}: no SeriesLines beside its Scalars"));
        }
    }
    failures
}

/// What a run wrote that decides the run table's conditional rows.
struct RunFacts {
    segmented: bool,
    cylindrical: bool,
    water: bool,
    sloshing_modes: usize,
    casing_events: bool,
    rub_screw_events: bool,
}

/// The run table's rows that only some runs write: (path, archetype, whether this run writes
/// the expanded path). Every other row is written by every run.
type Condition = fn(&RunFacts, &str) -> bool;
const CONDITIONAL: [(&str, &str, Condition); 9] = [
    ("/signals/shaft/{station}/{axis}", "Scalars", |f, _| {
        f.segmented
    }),
    ("/rig/tank", "Boxes3D", |f, _| !f.cylindrical),
    ("/rig/tank", "Cylinders3D", |f, _| f.cylindrical),
    ("/rig/water", "Boxes3D", |f, _| f.water && !f.cylindrical),
    ("/rig/water", "Cylinders3D", |f, _| f.water && f.cylindrical),
    ("/rig/water/surface", "LineStrips3D", |f, _| {
        f.sloshing_modes > 0 && f.cylindrical
    }),
    ("/fluid/modes/{mode}/{axis}", "Scalars", |f, _| {
        f.sloshing_modes > 0
    }),
    ("/contacts/{name}/arrow", "Arrows3D", contact_event),
    ("/contacts/{name}/point", "Points3D", contact_event),
];

fn contact_event(f: &RunFacts, path: &str) -> bool {
    if path.starts_with("/contacts/casing/") {
        f.casing_events
    } else {
        f.rub_screw_events
    }
}

/// Runs `text`, writes its recording to `dir` and checks it against the run table; returns the
/// expanded documented (path, archetype) pairs the run wrote, and the failures.
fn run_and_check(
    name: &str,
    text: &str,
    model: ModelKind,
    dir: &Path,
) -> (BTreeSet<(String, String)>, Vec<String>) {
    let (spec, out) = run_toml(text, model);
    let summary = twin::summary::summarize(&spec, &out);
    let path = dir.join(format!("{name}.rrd"));
    twin_recording::write_recording(&path, &spec, &out, &summary).expect("written");
    let p = spec.rig().params();
    let facts = RunFacts {
        segmented: !out.signals.shaft_nodes.is_empty(),
        cylindrical: p.tank.shape == twin::params::TankShape::Cylindrical,
        water: p.fluid.medium == twin::params::Medium::Water,
        sloshing_modes: out.signals.slosh.len() / 2,
        casing_events: !out.signals.casing.events.is_empty(),
        rub_screw_events: !out.signals.rub_screw.events.is_empty(),
    };
    let rows = table("## Run");
    let symbols = BTreeMap::from([("N", facts.sloshing_modes.max(1))]);
    let mut documented = Vec::new();
    let mut expected = Vec::new();
    for row in &rows {
        let condition = CONDITIONAL
            .iter()
            .find(|(p, a, _)| *p == row.path && *a == row.archetype)
            .map(|c| c.2);
        for expanded in expand(row, &symbols) {
            if condition.is_none_or(|c| c(&facts, &expanded)) {
                expected.push((expanded.clone(), row));
            }
            documented.push((expanded, row));
        }
    }
    let rec = read_rrd(&path);
    let failures = check(name, &rec, &expected, &documented);
    let written = expected
        .iter()
        .map(|(p, r)| (p.clone(), r.archetype.clone()))
        .collect();
    println!(
        "{name}: {} entity/archetype pairs in the recording, {} documented rows expected \
         (tank {}, water {}, {} sloshing modes, casing contact events {}, rub-screw events {})",
        rec.entries.len(),
        expected.len(),
        if facts.cylindrical {
            "cylindrical"
        } else {
            "rectangular"
        },
        facts.water,
        facts.sloshing_modes,
        out.signals.casing.events.len(),
        out.signals.rub_screw.events.len(),
    );
    (written, failures)
}

/// Two short runs write every row of the run table between them: Table 1's rig (cylindrical tank)
/// in water with two sloshing modes, rubbing its 20 µm casing and a rub screw set 10 µm from the
/// shaft, in the lumped multibody; and the bench (rectangular tank) in water on the segmented
/// shaft, nothing touching.
#[test]
fn run_recordings_match_the_schema() {
    let dir = TempDir::new("run-schema");
    let rubbing = "preset = \"paper\"\n[axial_load]\namplitude = 0.0\n\
                   [rub_screw]\nclearance = 1e-5\n\
                   [fluid]\nmedium = \"water\"\nmodel = \"sloshing\"\nmodes = 2\n\
                   [drive]\nprofile = \"constant\"\nspeed_rpm = 1600.0\n\
                   [simulation]\nduration = 0.3\ndt = 1e-4\n[simulation.initial]\nx = 1e-5\n";
    let bench = "preset = \"bench\"\n[fluid]\nmedium = \"water\"\n\
                 [drive]\nprofile = \"constant\"\nspeed_rpm = 1200.0\n\
                 [simulation]\nmodel = \"segmented\"\nduration = 0.1\ndt = 1.25e-5\nsample_dt = 1e-4\n";
    let (a, mut failures) = run_and_check("rubbing", rubbing, ModelKind::Multibody, dir.path());
    let (b, more) = run_and_check("bench", bench, ModelKind::Segmented, dir.path());
    failures.extend(more);
    // Both runs together leave no documented row unchecked.
    let rows = table("## Run");
    let all: BTreeSet<(String, String)> = rows
        .iter()
        .flat_map(|r| {
            expand(r, &BTreeMap::from([("N", 2)]))
                .into_iter()
                .map(|p| (p, r.archetype.clone()))
        })
        .collect();
    let written = &a | &b;
    let unchecked: Vec<_> = all.difference(&written).collect();
    if !unchecked.is_empty() {
        failures.push(format!("rows neither run writes: {unchecked:?}"));
    }
    // The conditions name rows the schema has.
    for (path, archetype, _) in CONDITIONAL {
        if !rows
            .iter()
            .any(|r| r.path == path && r.archetype == archetype)
        {
            failures.push(format!(
                "conditional row {path} ({archetype}) is not in the schema"
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The probe analysis of a synthetic record (2 s at 2 kHz: a forward whirl at 1X = 25 Hz with
/// 2X and 3X, and a speed column) writes every row of the analysis table.
#[test]
fn analysis_recording_matches_the_schema() {
    let dir = TempDir::new("analysis-schema");
    let (n, dt) = (4000, 5e-4);
    let omega = std::f64::consts::TAU * 25.0;
    let time: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
    let whirl = |t: f64, f: fn(f64) -> f64| {
        [1e-4, 3e-5, 1e-5]
            .iter()
            .enumerate()
            .map(|(k, a)| a * f((k + 1) as f64 * omega * t))
            .sum::<f64>()
    };
    let record = twin_signal::probes::ProbeRecord {
        x: time.iter().map(|&t| whirl(t, f64::cos)).collect(),
        y: time.iter().map(|&t| whirl(t, f64::sin)).collect(),
        z: None,
        speed_rad_s: Some(vec![omega; n]),
        time,
        dt,
    };
    let analysis = twin_signal::analyze::analyze(&record, "synthetic").expect("analysed");
    let path = dir.path().join("synthetic.analysis.rrd");
    twin_recording::analysis::write_analysis_recording(&path, &analysis).expect("written");
    let ridges = analysis.nwsst.ridges.len();
    assert_eq!(ridges, twin_signal::analyze::RIDGES, "ridges found");
    let rows = table("## Probe analysis");
    let documented: Vec<(String, &Row)> = rows
        .iter()
        .flat_map(|r| expand(r, &BTreeMap::new()).into_iter().map(move |p| (p, r)))
        .collect();
    let rec = read_rrd(&path);
    let failures = check("analysis", &rec, &documented, &documented);
    println!(
        "analysis: {} entity/archetype pairs in the recording, {} documented rows, {ridges} ridges",
        rec.entries.len(),
        documented.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The live recording of a short synthetic stream (3000 samples, 20 indicator windows, 20 spectra,
/// one alarm raised) writes every row of the live table.
#[test]
fn live_recording_matches_the_schema() {
    use twin_recording::live::{LiveRecorder, LiveSample};
    let dir = TempDir::new("live-schema");
    let path = dir.path().join("live.rrd");
    let mut rec =
        LiveRecorder::create(&path, "synthetic", &twin_recording::Live::None).expect("created");
    for i in 0..3000 {
        let t = i as f64 * 1e-4;
        rec.sample(LiveSample {
            t,
            probe: [1e-4 * (100.0 * t).cos(), 1e-4 * (100.0 * t).sin()],
            twin: [1e-4 * (100.0 * t).cos(), 0.9e-4 * (100.0 * t).sin()],
            speed: 100.0,
        })
        .expect("a sample");
    }
    for k in 0..20 {
        rec.indicators(&twin_signal::online::Indicators {
            t: 0.1 + 0.01 * k as f64,
            one_x_m: 1e-4,
            ..Default::default()
        })
        .expect("indicators");
    }
    // 20 spectra: the time–frequency map is drawn once
    for k in 0..twin_recording::live::TF_EVERY {
        rec.spectrum(twin_signal::online::FullSpectrum {
            t: 0.1 + 0.05 * k as f64,
            freq_hz: vec![-2.0, 0.0, 2.0],
            amplitude_m: vec![1e-6, 0.0, 1e-4],
        })
        .expect("a spectrum");
    }
    rec.alarm(
        0.0,
        &twin_signal::alarms::AlarmEvent {
            t: 0.2,
            rule: "residual".into(),
            raised: true,
            value: 3e-5,
            threshold: 2e-5,
        },
    )
    .expect("an alarm");
    rec.finish("# synthetic")
        .expect("finished")
        .commit()
        .expect("committed");
    let rows = table("## Live");
    let documented: Vec<(String, &Row)> = rows
        .iter()
        .flat_map(|r| expand(r, &BTreeMap::new()).into_iter().map(move |p| (p, r)))
        .collect();
    let recording = read_rrd(&path);
    let failures = check("live", &recording, &documented, &documented);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
