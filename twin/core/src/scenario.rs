//! A scenario file: a preset, overrides of any rig field, the drive and the simulation settings.
//!
//! ```toml
//! name = "run-up"                 # optional; defaults to the file stem
//! description = "bench in air"    # optional
//! preset = "bench"                # "paper" | "bench"
//! [disc]                          # any table of `RigParams` overrides the preset field by field
//! mass = 1.4
//! [drive]                         # replaces the default drive as a whole
//! profile = "ramp"
//! from_rpm = 0.0
//! to_rpm = 1600.0
//! start = 0.0
//! end = 6.0
//! [simulation]
//! duration = 8.0
//! dt = 1e-4
//! ```
//! Unknown keys anywhere are errors.

use crate::error::{Result, SyntaxError, TwinError};
use crate::params::RigParams;
use crate::presets;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Which dynamics advance the rig.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// The rapier3d multibody (the twin).
    Multibody,
    /// The independent Lagrange model of the paper's equations, integrated by Dormand–Prince 5(4).
    Reference,
    /// The flexible shaft as a multibody of `simulation.segments` rigid segments
    /// (`segmented/`, solved by `simulation.segmented_solver`): bending and torsion springs at the joints, the disc as a rigid body at
    /// its station, the rub screw and the bit where they are on the shaft.
    Segmented,
}

impl ModelKind {
    /// The name used on the command line and in summaries.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Multibody => "multibody",
            ModelKind::Reference => "reference",
            ModelKind::Segmented => "segmented",
        }
    }
}

/// How the motor moves: prescribed speed (constant, ramp, piecewise-linear profile) or driven by a
/// torque (a motor characteristic, the paper's eq 13, or none).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "profile", rename_all = "snake_case", deny_unknown_fields)]
pub enum DriveSpec {
    /// The motor is held at a constant speed.
    Constant {
        /// Ω: motor speed \[rpm\].
        speed_rpm: f64,
    },
    /// The motor speed follows a linear ramp between two holds (a run-up, or a coast-down when
    /// `to_rpm` < `from_rpm`).
    Ramp {
        /// Speed before `start` \[rpm\].
        from_rpm: f64,
        /// Speed after `end` \[rpm\].
        to_rpm: f64,
        /// Time the ramp starts \[s\].
        start: f64,
        /// Time the ramp ends \[s\].
        end: f64,
    },
    /// The motor speed is linear between the points `[time s, speed rpm]` (times strictly
    /// increasing) and holds the first speed before the first point and the last after the last.
    /// Steps are short segments: `[[1.0, 600], [1.05, 900]]`.
    Points {
        /// `[t, Ω]` pairs [s, rpm].
        points: Vec<[f64; 2]>,
    },
    /// The motor turns freely (no motor torque) from an initial speed: the rig conserves energy
    /// when damping and the axial load are off.
    Free {
        /// Initial speed of the motor and the disc \[rpm\].
        speed_rpm: f64,
    },
    /// A torque-driven motor with a linear (DC-motor) characteristic
    /// T_M = T_stall (1 − θ̇/Ω_nl): full torque at rest, none at the no-load speed.
    Torque {
        /// Initial speed of the motor and the disc \[rpm\].
        speed_rpm: f64,
        /// T_stall: torque at zero speed [N m].
        stall_torque: f64,
        /// Ω_nl: no-load speed \[rpm\].
        no_load_rpm: f64,
    },
    /// The paper's motor law, eq 13 as printed: T_M = −K0 θ + c_r ω_Rb, θ the motor angle and
    /// ω_Rb the bit speed. As printed it is a torsional spring from the motor to the ground (the
    /// motor cannot turn on) plus a torque that grows with the bit speed; kept for reproduction.
    PaperTorque {
        /// Initial speed of the motor and the disc \[rpm\].
        speed_rpm: f64,
        /// K0 of eq 13 [N m/rad].
        stiffness: f64,
        /// c_r of eq 13 [N m s/rad].
        damping: f64,
    },
}

impl Default for DriveSpec {
    fn default() -> Self {
        DriveSpec::Constant { speed_rpm: 1600.0 }
    }
}

/// Initial offsets from the static equilibrium (all zero by default).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialSpec {
    /// X offset of the disc \[m\].
    pub x: f64,
    /// Y offset of the disc \[m\].
    pub y: f64,
    /// Z offset of the disc \[m\].
    pub z: f64,
    /// ψ offset (torsional deflection) \[rad\].
    pub psi: f64,
    /// Ẋ [m/s].
    pub vx: f64,
    /// Ẏ [m/s].
    pub vy: f64,
    /// Ż [m/s].
    pub vz: f64,
    /// ψ̇ [rad/s].
    pub psi_rate: f64,
}

/// The `[live]` table: how `rig live` watches a probe stream against the twin. Every field has
/// a default; the alarms compare the online indicators (`twin_signal::online`) with these
/// thresholds, raise after `min_duration` beyond them and clear below `hysteresis × threshold`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LiveSpec {
    /// Sliding window of the indicators \[s\] (default 0.5).
    pub window: f64,
    /// Time between two evaluations \[s\] (default 0.02; at most 0.1 and the window).
    pub hop: f64,
    /// The probes' offsets (x, y) \[m\], subtracted before the comparison with the twin's disc
    /// centre (default 0, 0; `rig calibrate` fits them).
    pub probe_offset: [f64; 2],
    /// Residual alarm: the largest |probes − twin| over a hop above this \[m\] (default 20e-6).
    pub residual_alarm: f64,
    /// ½X alarm: |A_½|/|A_1| above this \[-\] (default 0.2).
    pub half_x_alarm: f64,
    /// 2X alarm: |A_2|/|A_1| above this \[-\] (default 0.5).
    pub two_x_alarm: f64,
    /// Backward-whirl alarm: |A_−1|/|A_1| above this \[-\] (default 1).
    pub backward_alarm: f64,
    /// Impact alarm: the probe acceleration's crest factor over a hop (its peak over its RMS in
    /// the window) above this \[-\] (default 5; a smooth orbit stays below about 2.3).
    pub impact_alarm: f64,
    /// The impact alarm is raised at the first hop beyond its threshold and cleared after this
    /// long below it \[s\] (default 0.5: impacts come one hop at a time).
    pub impact_hold: f64,
    /// The ratio alarms (½X, 2X, backward) watch only while the 1X amplitude is above this \[m\]
    /// (default 10e-6: not at rest or at low speed, where the 1X is in the noise).
    pub one_x_floor: f64,
    /// How long a quantity stays beyond its threshold before the alarm changes \[s\] (default
    /// 0.02).
    pub min_duration: f64,
    /// Clear below this fraction of the threshold \[-\] (default 0.8; in (0, 1]).
    pub hysteresis: f64,
    /// How long the 1X of the probes against the twin's is learned, once both are above
    /// `one_x_floor`: the centre of the band the 1X drift alarms watch \[s\] (default 1).
    pub baseline: f64,
    /// 1X amplitude drift alarm: `| (|A_1|/|A_1 twin|) / baseline − 1 |` above this \[-\]
    /// (default 0.25).
    pub one_x_amplitude_band: f64,
    /// 1X phase drift alarm: `arg A_1 − arg A_1 twin` further than this from its baseline
    /// \[rad\] (default 0.35, 20°).
    pub one_x_phase_band: f64,
    /// With a keyphasor (`rig live --keyphasor-column`): the disc angle φ at which its signal
    /// rises through its level \[rad\] (default 0, the mark of `rig run --csv`'s keyphasor).
    pub keyphasor_angle: f64,
    /// The recording's full spectrum and time–frequency map span −this…this \[Hz\] (default
    /// 100; at most the stream's Nyquist frequency is drawn).
    pub spectrum_max: f64,
    /// With a keyphasor: the time constant with which the twin's disc angle is brought to the
    /// keyphasor's (at least one revolution) \[s\] (default 0.1).
    pub phase_lock: f64,
}

impl Default for LiveSpec {
    fn default() -> Self {
        Self {
            window: 0.5,
            hop: 0.02,
            probe_offset: [0.0, 0.0],
            residual_alarm: 20e-6,
            half_x_alarm: 0.2,
            two_x_alarm: 0.5,
            backward_alarm: 1.0,
            impact_alarm: 5.0,
            impact_hold: 0.5,
            one_x_floor: 10e-6,
            min_duration: 0.02,
            hysteresis: 0.8,
            baseline: 1.0,
            one_x_amplitude_band: 0.25,
            one_x_phase_band: 0.35,
            keyphasor_angle: 0.0,
            phase_lock: 0.1,
            spectrum_max: 100.0,
        }
    }
}

impl LiveSpec {
    /// The ranges: every field finite, window > 0, 0 < hop ≤ min(0.1 s, window), thresholds > 0,
    /// one_x_floor ≥ 0, impact_hold ≥ 0, min_duration ≥ 0, hysteresis in (0, 1], baseline > 0,
    /// bands > 0 (the phase's at most π), phase_lock > 0, spectrum_max > 0.
    pub fn check(&self) -> Result<()> {
        let range = |field: &str, value: f64, unit: &'static str, ok: bool, allowed: &str| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(TwinError::OutOfRange {
                    field: format!("live.{field}"),
                    value,
                    unit,
                    allowed: allowed.to_owned(),
                })
            }
        };
        range("window", self.window, "s", self.window > 0.0, "> 0")?;
        range(
            "hop",
            self.hop,
            "s",
            self.hop > 0.0 && self.hop <= 0.1 && self.hop <= self.window,
            "0 < hop <= 0.1 s and <= live.window",
        )?;
        for (i, v) in self.probe_offset.iter().enumerate() {
            range(&format!("probe_offset[{i}]"), *v, "m", true, "finite")?;
        }
        for (field, v, unit) in [
            ("residual_alarm", self.residual_alarm, "m"),
            ("half_x_alarm", self.half_x_alarm, "-"),
            ("two_x_alarm", self.two_x_alarm, "-"),
            ("backward_alarm", self.backward_alarm, "-"),
            ("impact_alarm", self.impact_alarm, "-"),
        ] {
            range(field, v, unit, v > 0.0, "> 0")?;
        }
        range(
            "impact_hold",
            self.impact_hold,
            "s",
            self.impact_hold >= 0.0,
            ">= 0",
        )?;
        range(
            "one_x_floor",
            self.one_x_floor,
            "m",
            self.one_x_floor >= 0.0,
            ">= 0",
        )?;
        range(
            "min_duration",
            self.min_duration,
            "s",
            self.min_duration >= 0.0,
            ">= 0",
        )?;
        range(
            "hysteresis",
            self.hysteresis,
            "-",
            self.hysteresis > 0.0 && self.hysteresis <= 1.0,
            "in (0, 1]",
        )?;
        range("baseline", self.baseline, "s", self.baseline > 0.0, "> 0")?;
        range(
            "one_x_amplitude_band",
            self.one_x_amplitude_band,
            "-",
            self.one_x_amplitude_band > 0.0,
            "> 0",
        )?;
        range(
            "one_x_phase_band",
            self.one_x_phase_band,
            "rad",
            self.one_x_phase_band > 0.0 && self.one_x_phase_band <= std::f64::consts::PI,
            "in (0, π]",
        )?;
        range(
            "keyphasor_angle",
            self.keyphasor_angle,
            "rad",
            true,
            "finite",
        )?;
        range(
            "phase_lock",
            self.phase_lock,
            "s",
            self.phase_lock > 0.0,
            "> 0",
        )?;
        range(
            "spectrum_max",
            self.spectrum_max,
            "Hz",
            self.spectrum_max > 0.0,
            "> 0",
        )
    }
}

/// Simulation settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationSpec {
    /// Simulated time \[s\].
    pub duration: f64,
    /// Time step of the multibody \[s\]; the reference model's steps are adaptive.
    pub dt: f64,
    /// Sampling interval of the recorded signals \[s\]; a whole multiple of `dt`. Default: `dt`.
    pub sample_dt: Option<f64>,
    /// Which dynamics to use (the command line's `--model` overrides it).
    pub model: ModelKind,
    /// N: rigid segments of the `segmented` shaft \[-\] (default 21, from the convergence study in
    /// `modal/mod.rs`: the first three frequencies within 1 %; odd N puts a midspan disc at a
    /// segment's centre).
    pub segments: usize,
    /// Which solver advances the `segmented` shaft: `"articulated"` (default; Featherstone's
    /// articulated-body algorithm, O(N) per step) or `"rapier"` (rapier3d's multibody, the
    /// independent implementation it is checked against, about 50 times slower).
    pub segmented_solver: SegmentedSolver,
    /// Relative tolerance of the reference model's adaptive integrator \[-\].
    pub rtol: f64,
    /// Absolute tolerance of the reference model's adaptive integrator [state units].
    pub atol: f64,
    /// A lateral orbit radius √(X² + Y²) or an axial excursion |Z| beyond this stops the run as diverged \[m\].
    pub max_displacement: f64,
    /// Start from the static equilibrium under gravity (true) or from the unloaded springs.
    pub start_at_equilibrium: bool,
    /// Offsets from the starting configuration.
    pub initial: InitialSpec,
}

impl Default for SimulationSpec {
    fn default() -> Self {
        SimulationSpec {
            duration: 1.0,
            dt: 1.0e-4,
            sample_dt: None,
            model: ModelKind::Multibody,
            segments: twin_modal::segmented::DEFAULT_SEGMENTS,
            segmented_solver: SegmentedSolver::default(),
            rtol: 1.0e-8,
            atol: 1.0e-12,
            max_displacement: 0.05,
            start_at_equilibrium: true,
            initial: InitialSpec::default(),
        }
    }
}

/// A parsed scenario: rig parameters still unvalidated (see `RigModel::new`).
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Short name used for output files and the recording.
    pub name: String,
    /// Free text.
    pub description: String,
    /// The preset the rig started from.
    pub preset: String,
    /// The rig's parameters after the overrides.
    pub rig: RigParams,
    /// The drive.
    pub drive: DriveSpec,
    /// The simulation settings.
    pub simulation: SimulationSpec,
    /// How `rig live` watches a probe stream against this twin.
    pub live: LiveSpec,
    /// The scenario text as written (stored in the recording).
    pub text: String,
    /// The rig fields the scenario writes, by path (`disc.mass`): the others come from the preset
    /// or, for the lumped quantities, from the geometry ([`crate::derived`]).
    pub set_fields: std::collections::BTreeSet<String>,
}

/// Top-level keys that are not rig tables.
const SCENARIO_KEYS: [&str; 6] = [
    "name",
    "description",
    "preset",
    "drive",
    "simulation",
    "live",
];

impl Scenario {
    /// Reads and parses a scenario file.
    pub fn from_path(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| TwinError::ReadScenario {
            path: path.to_owned(),
            source,
        })?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scenario".to_owned());
        Self::from_toml(&text, &path.display().to_string(), &stem)
    }

    /// Parses scenario text; `origin` names it in errors, `default_name` is used when it has no `name`.
    pub fn from_toml(text: &str, origin: &str, default_name: &str) -> Result<Self> {
        let syntax = |source: SyntaxError| TwinError::ScenarioSyntax {
            origin: origin.to_owned(),
            source,
        };
        let mut doc: toml::Table = text.parse().map_err(|error: toml::de::Error| {
            let line_column = error.span().map(|span| {
                let before = &text[..span.start.min(text.len())];
                let line = before.matches('\n').count() + 1;
                let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
                (line, column)
            });
            syntax(SyntaxError::NotToml {
                line_column,
                error: Box::new(error),
            })
        })?;

        let take_string = |doc: &mut toml::Table, key: &str| -> Result<Option<String>> {
            match doc.remove(key) {
                None => Ok(None),
                Some(toml::Value::String(s)) => Ok(Some(s)),
                Some(other) => Err(syntax(SyntaxError::WrongType {
                    field: key.to_owned(),
                    expected: "string",
                    found: other.type_str(),
                })),
            }
        };
        let name = take_string(&mut doc, "name")?.unwrap_or_else(|| default_name.to_owned());
        let description = take_string(&mut doc, "description")?.unwrap_or_default();
        let preset = take_string(&mut doc, "preset")?.ok_or_else(|| {
            syntax(SyntaxError::MissingPreset {
                allowed: presets::PRESET_NAMES.join(", "),
            })
        })?;
        let drive: DriveSpec = match doc.remove("drive") {
            None => DriveSpec::default(),
            Some(value) => deserialize_at(value, "drive").map_err(syntax)?,
        };
        let simulation: SimulationSpec = match doc.remove("simulation") {
            None => SimulationSpec::default(),
            Some(value) => deserialize_at(value, "simulation").map_err(syntax)?,
        };
        let live: LiveSpec = match doc.remove("live") {
            None => LiveSpec::default(),
            Some(value) => deserialize_at(value, "live").map_err(syntax)?,
        };
        live.check()?;
        debug_assert!(SCENARIO_KEYS.iter().all(|k| !doc.contains_key(*k)));

        let base = presets::preset(&preset).ok_or_else(|| TwinError::UnknownPreset {
            value: preset.clone(),
            allowed: presets::PRESET_NAMES.join(", "),
        })?;
        let mut merged = toml::Table::try_from(&base)
            .map_err(|e| syntax(SyntaxError::PresetDoesNotSerialise(e)))?;
        let mut set_fields = std::collections::BTreeSet::new();
        leaf_paths(&doc, "", &mut set_fields);
        merge_tables(&mut merged, doc, "").map_err(syntax)?;
        let mut rig: RigParams = deserialize_at(toml::Value::Table(merged), "").map_err(syntax)?;
        // One parameter set: the lumped quantities follow the geometry the scenario describes,
        // unless it (or a preset that states them) sets them.
        if !crate::derived::preset_states_lumped(&preset) {
            crate::derived::derive_checked(&rig, |field| set_fields.contains(field))?
                .apply(&mut rig, |field| set_fields.contains(field));
        }

        Ok(Scenario {
            name,
            description,
            preset,
            rig,
            drive,
            simulation,
            live,
            text: text.to_owned(),
            set_fields,
        })
    }

    /// The lumped quantities: the value the dynamics use, the geometry's, and where the value
    /// comes from (for `rig check`).
    pub fn lumped_lines(&self) -> Vec<crate::derived::LumpedLine> {
        use crate::derived::{Lumped, LumpedLine, Source, LUMPED_FIELDS};
        let derived = Lumped::from_geometry(&self.rig).values();
        let value = Lumped::of(&self.rig).values();
        LUMPED_FIELDS
            .iter()
            .enumerate()
            .map(|(i, &field)| LumpedLine {
                field,
                value: value[i],
                derived: derived[i],
                source: if self.set_fields.contains(field) {
                    Source::Scenario
                } else if crate::derived::preset_states_lumped(&self.preset) {
                    Source::Preset
                } else {
                    Source::Derived
                },
            })
            .collect()
    }
}

/// The dotted paths of `table`'s leaves (values that are not tables).
fn leaf_paths(table: &toml::Table, prefix: &str, out: &mut std::collections::BTreeSet<String>) {
    for (key, value) in table {
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        match value {
            toml::Value::Table(t) => leaf_paths(t, &path, out),
            _ => {
                out.insert(path);
            }
        }
    }
}

/// Deserialises `value` and reports errors with the full key path (`disc.mass`).
fn deserialize_at<T: serde::de::DeserializeOwned>(
    value: toml::Value,
    prefix: &str,
) -> Result<T, SyntaxError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let inner = e.path().to_string();
        let path = match (prefix.is_empty(), inner == ".") {
            (true, _) => inner,
            (false, true) => prefix.to_owned(),
            (false, false) => format!("{prefix}.{inner}"),
        };
        SyntaxError::Field {
            path: if path == "." { String::new() } else { path },
            error: Box::new(e.into_inner()),
        }
    })
}

/// Overrides `base` with `over`, table by table; a key absent from `base` is unknown.
fn merge_tables(
    base: &mut toml::Table,
    over: toml::Table,
    prefix: &str,
) -> Result<(), SyntaxError> {
    for (key, value) in over {
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        match (base.get_mut(&key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge_tables(b, o, &path)?,
            (Some(toml::Value::Table(_)), other) => {
                return Err(SyntaxError::WrongType {
                    field: path,
                    expected: "table",
                    found: other.type_str(),
                })
            }
            (Some(slot), value) => *slot = value,
            (None, value) => {
                // Optional fields (absent from the preset) are accepted when the type knows them;
                // anything else is reported as unknown by the typed deserialisation.
                base.insert(key, value);
            }
        }
    }
    Ok(())
}

/// Which solver advances the segmented shaft (`simulation.segmented_solver`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SegmentedSolver {
    /// Featherstone's articulated-body algorithm, O(N) per step (`articulated.rs`).
    #[default]
    Articulated,
    /// rapier3d-f64's multibody, O(N³) per step (`rapier.rs`).
    Rapier,
}

impl SegmentedSolver {
    /// The name used in scenarios and summaries.
    pub fn name(self) -> &'static str {
        match self {
            SegmentedSolver::Articulated => "articulated",
            SegmentedSolver::Rapier => "rapier",
        }
    }
}

#[cfg(test)]
mod tests {
    /// A scenario that changes the shaft changes its lumped quantities; a value it sets stays, and
    /// is reported beside the geometry's; the paper's Table 1 values stay as the preset states them.
    #[test]
    fn scenarios_derive_what_they_do_not_set() {
        use crate::derived::{Source, WARN_ABOVE};
        let base = Scenario::from_toml(
            "preset = \"bench\"\n[shaft]\nbeam = \"euler_bernoulli\"\n",
            "b.toml",
            "b",
        )
        .unwrap()
        .rig;
        let text = "preset = \"bench\"\n[shaft]\ndiameter = 0.012\ntorsional_stiffness = 50.0\n\
                    beam = \"euler_bernoulli\"\n";
        let s = Scenario::from_toml(text, "t.toml", "t").unwrap();
        let scale = 1.2f64.powi(4);
        // the shaft's bending 1.2⁴ as stiff (Euler–Bernoulli sections: no shear, which scales
        // as 1.2²), the bottom bearing in series unchanged
        let (a, l) = (base.disc.height, base.shaft.length);
        let bearing = ((l - a) / l).powi(2) / base.shaft.bearing_stiffness;
        let bending = |k0: f64| 1.0 / (1.0 / k0 - bearing);
        assert!(
            (bending(s.rig.shaft.lateral_stiffness)
                / bending(base.shaft.lateral_stiffness)
                / scale
                - 1.0)
                .abs()
                < 1e-12
        );
        assert_eq!(s.rig.shaft.torsional_stiffness, 50.0);
        let lines = s.lumped_lines();
        let t = lines
            .iter()
            .find(|l| l.field == "shaft.torsional_stiffness")
            .unwrap();
        assert_eq!(t.source, Source::Scenario);
        assert!((t.derived / (base.shaft.torsional_stiffness * scale) - 1.0).abs() < 1e-14);
        assert!(t.relative_difference().abs() > WARN_ABOVE);
        let k = lines
            .iter()
            .find(|l| l.field == "shaft.lateral_stiffness")
            .unwrap();
        assert_eq!((k.source, k.relative_difference()), (Source::Derived, 0.0));
        let paper = Scenario::from_toml("preset = \"paper\"\n", "p.toml", "p").unwrap();
        assert_eq!(paper.rig, crate::presets::paper());
        assert!(paper
            .lumped_lines()
            .iter()
            .all(|l| l.source == Source::Preset));
    }

    use super::*;

    fn parse(text: &str) -> Result<Scenario> {
        Scenario::from_toml(text, "test.toml", "test")
    }

    #[test]
    fn preset_and_override() {
        let s = parse("preset = \"bench\"\n[disc]\nmass = 2.5\n").unwrap();
        assert_eq!(s.rig.disc.mass, 2.5);
        assert_eq!(s.rig.shaft.length, presets::bench().shaft.length);
        assert_eq!(s.name, "test");
    }

    #[test]
    fn unknown_key_is_named() {
        let e = parse("preset = \"bench\"\n[disc]\nmas = 2.5\n").unwrap_err();
        let msg = e.report();
        assert!(msg.contains("disc") && msg.contains("mas"), "{msg}");
        let e = parse("preset = \"bench\"\n[discs]\nmass = 2.5\n").unwrap_err();
        assert!(e.report().contains("discs"), "{}", e.report());
        let e = parse("preset = \"bench\"\n[simulation]\nstep = 1e-4\n").unwrap_err();
        assert!(
            e.report().contains("simulation") && e.report().contains("step"),
            "{}",
            e.report()
        );
    }

    #[test]
    fn unknown_preset_lists_the_allowed() {
        let e = parse("preset = \"lab\"\n").unwrap_err();
        assert!(e.report().contains("paper, bench"), "{}", e.report());
    }

    #[test]
    fn not_toml() {
        let e = parse("preset = \n").unwrap_err();
        assert!(e.report().contains("not valid TOML"), "{}", e.report());
        // The cause is typed: the parser's place and its own error.
        assert!(
            matches!(
                e,
                TwinError::ScenarioSyntax {
                    source: SyntaxError::NotToml {
                        line_column: Some((1, _)),
                        ..
                    },
                    ..
                }
            ),
            "{e:?}"
        );
    }

    #[test]
    fn drive_variants() {
        let s =
            parse("preset = \"paper\"\n[drive]\nprofile = \"free\"\nspeed_rpm = 100.0\n").unwrap();
        assert_eq!(s.drive, DriveSpec::Free { speed_rpm: 100.0 });
        let e = parse("preset = \"paper\"\n[drive]\nprofile = \"free\"\nspeed = 1\n").unwrap_err();
        assert!(e.report().contains("speed"), "{}", e.report());
    }

    #[test]
    fn optional_damping_coefficient() {
        let s = parse("preset = \"paper\"\n[damping]\nlateral_coefficient = 100.44\n").unwrap();
        assert_eq!(s.rig.damping.lateral_coefficient, Some(100.44));
    }
}
