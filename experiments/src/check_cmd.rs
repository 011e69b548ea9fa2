//! `rig check` and `rig preset`: a scenario validated and described (its frequencies, its lumped
//! quantities beside the geometry's, the plausible mistakes), and a preset printed as an annotated
//! scenario.

use crate::{input, load, Failure};
use anyhow::Context;
use std::path::Path;
use twin::{RunSpec, TwinError};

/// `rig check`: validates a scenario, prints its frequencies, its lumped quantities beside the
/// geometry's, its recording's size and its warnings.
pub fn check(path: &Path) -> Result<(), Failure> {
    let scenario = load(Some(path)).map_err(input)?;
    let spec = RunSpec::new(&scenario, None).map_err(input)?;
    let nf = spec.rig().natural_frequencies();
    let hz = |w: f64| w / (2.0 * std::f64::consts::PI);
    println!(
        "{}: valid ({} preset, {} model, {} s at dt = {} s)\n  lateral {:.3} Hz, axial {:.3} Hz, torsional {:.3} Hz (motor held) / {:.3} Hz (free)",
        path.display(),
        scenario.preset,
        spec.sim().model().name(),
        spec.sim().duration(),
        spec.sim().dt(),
        hz(nf.lateral),
        hz(nf.axial),
        hz(nf.torsional_locked),
        hz(nf.torsional_free)
    );
    // The lumped quantities beside their geometry's, and a warning for a set value far from it.
    println!("  lumped quantities (value, from the shaft's and the disc's geometry, source):");
    for line in scenario.lumped_lines() {
        let unit = twin::params::field_unit(line.field)
            .and_then(|u| u.split(" — ").next())
            .unwrap_or("");
        println!(
            "    {:<26} {:>12.6e} {unit:<7} geometry {:>12.6e}  {}",
            line.field,
            line.value,
            line.derived,
            line.source.name()
        );
    }
    for line in scenario.lumped_lines() {
        let d = line.relative_difference();
        let advice = match line.source {
            twin::derived::Source::Derived => continue,
            twin::derived::Source::Scenario => "remove it to derive it from the geometry",
            twin::derived::Source::Preset => {
                "the preset states it (Table 1), not its geometry; set it to use another"
            }
        };
        if d.abs() > twin::derived::WARN_ABOVE {
            println!(
                "  warning: {} = {:.6e} ({}) is {:+.2} % from the {:.6e} its shaft and disc give: {advice}",
                line.field,
                line.value,
                line.source.name(),
                100.0 * d,
                line.derived
            );
        }
    }
    for warning in plausible_mistakes(&spec) {
        println!("  warning: {warning}");
    }
    let samples = spec.sim().samples() + 1;
    let bytes = RECORDING_BYTES_PER_SAMPLE * samples as f64;
    println!(
        "  recording about {} on disk ({samples} samples every {} s); memory does not grow with \
         the duration",
        human_bytes(bytes),
        spec.sim().sample_dt()
    );
    if bytes > LARGE_RECORDING_BYTES {
        println!(
            "  warning: the recording will be about {} (simulation.duration = {} s sampled every \
             simulation.sample_dt = {} s): a coarser sample_dt or a shorter duration makes it smaller",
            human_bytes(bytes),
            spec.sim().duration(),
            spec.sim().sample_dt()
        );
    }
    let depth = twin::whirl_check::casing_whirl_depth(spec.rig(), spec.drive().max_speed());
    if let Some((whirl, p)) = depth.too_deep() {
        println!(
            "  warning: the casing contact is soft for its rub: {whirl} at {:.0} rpm would press the \
             disc {:.3e} m into the casing, deeper than its clearance {:.3e} m \
             (casing.contact.stiffness = {:.3e} N/m)",
            spec.drive().max_speed() / twin::model::RPM,
            p,
            depth.clearance,
            spec.rig().params().casing.contact.stiffness
        );
    }
    Ok(())
}

/// A run recording's size per sample \[bytes\], measured: 400 for the default scenario
/// (multibody, 10 kHz), 353 for the segmented shaft (docs/performance.md).
const RECORDING_BYTES_PER_SAMPLE: f64 = 400.0;

/// `rig check` warns above this recording size \[bytes\].
const LARGE_RECORDING_BYTES: f64 = 2.0e9;

/// `1.2 GB`, `35 MB`, `800 kB`.
fn human_bytes(b: f64) -> String {
    match b {
        b if b >= 1e9 => format!("{:.1} GB", b / 1e9),
        b if b >= 1e6 => format!("{:.0} MB", b / 1e6),
        b => format!("{:.0} kB", b / 1e3),
    }
}

/// `rig preset`: a preset as an annotated scenario.
pub fn preset(name: &str) -> Result<(), Failure> {
    let params = twin::presets::preset(name).ok_or_else(|| {
        input(TwinError::UnknownPreset {
            value: name.to_owned(),
            allowed: twin::presets::PRESET_NAMES.join(", "),
        })
    })?;
    let table = toml::Table::try_from(&params)
        .context("serialising the preset")
        .map_err(Failure::Run)?;
    let lumped = if twin::derived::preset_states_lumped(name) {
        "stated by the preset (Table 1), not derived"
    } else {
        "derived from the shaft's and the disc's geometry (uncomment to set)"
    };
    let mut out = format!(
        "# Preset `{name}`: every rig field in SI units (m, kg, s, N, rad), each with its unit,\n\
         # symbol and meaning. Keep the lines you change; the rest comes from the preset. The\n\
         # lumped quantities (K0, K_ZZ, K_T, M, J_D) are {lumped}.\n\
         # See docs/guide.md, \"Scenario format\".\npreset = \"{name}\"\n"
    );
    annotated_table(
        &table,
        "",
        &mut out,
        lumped,
        !twin::derived::preset_states_lumped(name),
    );
    print!("{out}");
    Ok(())
}

/// Steps above which a run is worth a second look.
const MANY_STEPS: usize = 100_000_000;

/// Valid but probably not meant: an initial offset beyond a clearance, a very long run.
pub fn plausible_mistakes(spec: &RunSpec) -> Vec<String> {
    let mut out = Vec::new();
    let p = spec.rig().params();
    let i = spec.sim().initial();
    let r0 = i.x.hypot(i.y);
    if r0 > p.casing.clearance {
        out.push(format!(
            "simulation.initial (x, y) = ({}, {}) m puts the disc {} m off the axis, beyond the \
             casing clearance {} m: about {} N of contact at the first step",
            twin::error::Sig6(i.x),
            twin::error::Sig6(i.y),
            twin::error::Sig6(r0),
            twin::error::Sig6(p.casing.clearance),
            twin::error::Sig6(p.casing.contact.stiffness * (r0 - p.casing.clearance))
        ));
    }
    let bearings = [Some(p.shaft.bottom_bearing()), p.shaft.top_bearing()];
    let lumped = !matches!(spec.sim().model(), twin::ModelKind::Segmented);
    for (b, end) in bearings.iter().zip(["bottom", "top"]) {
        let Some(b) = b.filter(|b| lumped && b.is_anisotropic()) else {
            continue;
        };
        out.push(format!(
            "the {end} bearing differs along x and y (k {} / {} N/m, c {} / {} N s/m), but the \
             lumped shaft is isotropic: its K0 takes the bearing's mean compliance, {} N/m, and \
             no bearing damping (the segmented model and `rig modes` take both axes)",
            twin::error::Sig6(b.stiffness[0]),
            twin::error::Sig6(b.stiffness[1]),
            twin::error::Sig6(b.damping[0]),
            twin::error::Sig6(b.damping[1]),
            twin::error::Sig6(b.mean_stiffness()),
        ));
    }
    let steps = spec.sim().steps();
    if steps > MANY_STEPS {
        out.push(format!(
            "simulation.duration = {} s at dt = {} s is {} steps: hours of computing \
             (a coarser dt or a shorter duration runs faster)",
            twin::error::Sig6(spec.sim().duration()),
            twin::error::Sig6(spec.sim().dt()),
            twin::error::Sig6(steps as f64)
        ));
    }
    out
}

/// Writes `table`'s scalar fields under their `[section]` headers, each with its unit and meaning
/// from `twin::params::FIELD_UNITS`, then its sub-tables.
fn annotated_table(
    table: &toml::Table,
    prefix: &str,
    out: &mut String,
    lumped: &str,
    derives: bool,
) {
    use std::fmt::Write as _;
    let scalars: Vec<_> = table.iter().filter(|(_, v)| !v.is_table()).collect();
    if !prefix.is_empty() && !scalars.is_empty() {
        let _ = writeln!(out, "\n[{prefix}]");
    }
    let width = scalars
        .iter()
        .map(|(k, v)| k.len() + v.to_string().len() + 2)
        .max()
        .unwrap_or(0);
    for (key, value) in scalars {
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        let is_lumped = twin::derived::LUMPED_FIELDS.contains(&path.as_str());
        // A derived quantity is printed commented out: a copy of the preset whose shaft is
        // changed derives it again; uncommented, it is set.
        let line = if is_lumped && derives {
            format!("# {key} = {value}")
        } else {
            format!("{key} = {value}")
        };
        let unit = twin::params::field_unit(&path).unwrap_or("");
        let derived = if is_lumped {
            format!("; {lumped}")
        } else {
            String::new()
        };
        let _ = writeln!(out, "{line:<w$}  # {unit}{derived}", w = width + 3);
    }
    // The optional fields the preset leaves out, listed so that a user sees them.
    if !prefix.is_empty() {
        for (path, unit) in twin::params::FIELD_UNITS {
            let Some(key) = path
                .strip_prefix(prefix)
                .and_then(|rest| rest.strip_prefix('.'))
                .filter(|key| !key.contains('.') && !table.contains_key(*key))
            else {
                continue;
            };
            let line = format!("# {key} (optional, not set)");
            let _ = writeln!(out, "{line:<w$}  # {unit}", w = width + 3);
        }
    }
    for (key, value) in table {
        if let Some(t) = value.as_table() {
            let path = if prefix.is_empty() {
                key.clone()
            } else {
                format!("{prefix}.{key}")
            };
            annotated_table(t, &path, out, lumped, derives);
        }
    }
}
