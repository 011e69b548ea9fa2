//! The twin's error type: one enum, each message naming the field, the value and the allowed range.

use crate::dopri5::Dopri5Error;
use std::path::PathBuf;

/// Everything that can go wrong between a scenario file and a finished run.
#[derive(Debug, thiserror::Error)]
pub enum TwinError {
    /// The scenario file could not be read.
    #[error("cannot read scenario {path}")]
    ReadScenario {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// The scenario is not valid TOML, or a key is unknown or of the wrong type.
    #[error("scenario {origin}")]
    ScenarioSyntax {
        origin: String,
        #[source]
        source: SyntaxError,
    },

    /// The scenario names a preset that does not exist.
    #[error("scenario field `preset` = {value:?}: unknown preset (allowed: {allowed})")]
    UnknownPreset { value: String, allowed: String },

    /// A physical field is outside its allowed range.
    #[error("scenario field `{field}` = {shown} {unit}: {allowed}", shown = Sig6(*.value))]
    OutOfRange {
        field: String,
        value: f64,
        unit: &'static str,
        allowed: String,
    },

    /// An input set between steps (`Simulator::set_*`) is outside its range or does not fit the
    /// drive.
    #[error("input `{input}` = {shown} {unit}: {allowed}", shown = Sig6(*.value))]
    Input {
        input: String,
        value: f64,
        unit: &'static str,
        allowed: String,
    },

    /// Two fields are each valid but contradict each other.
    #[error("scenario fields {message}")]
    Inconsistent { message: String },

    /// The rig's shaft cannot be cut into `segments` segments, or the chain has no modes.
    #[error("scenario fields the segmented shaft (simulation.segments = {segments})")]
    SegmentedShaft {
        segments: usize,
        #[source]
        source: twin_modal::ModalError,
    },

    /// The time step is too coarse for the stiffest element of the rig.
    #[error(
        "scenario field `simulation.dt` = {dt} s is too coarse for {element}: \
         ω·dt = {omega_dt:.3} with ω = {omega:.1} rad/s (allowed: ω·dt ≤ {limit}, i.e. dt ≤ {dt_max:.3e} s)"
    )]
    StepTooCoarse {
        dt: f64,
        element: String,
        omega: f64,
        omega_dt: f64,
        limit: f64,
        dt_max: f64,
    },

    /// The run diverged (NaN or a runaway amplitude); the signals up to `t` \[s\] are kept.
    #[error("run diverged at t = {t:.6} s")]
    Diverged {
        t: f64,
        #[source]
        reason: Divergence,
    },

    /// The reference model's integrator could not start.
    #[error("reference integrator failed")]
    Integrator(#[from] Dopri5Error),

    /// The multibody could not be assembled, or a solver lost an invariant of its assembly.
    #[error("multibody assembly failed")]
    Assembly(#[from] AssemblyError),

    /// Signal analysis failed.
    #[error("analysis")]
    Analysis(#[from] twin_signal::AnalysisError),

    /// The run is too short for its spectra.
    #[error("analysis: a spectrum needs at least 16 samples; the run has {samples}")]
    RunTooShort { samples: usize },
}

impl TwinError {
    /// The message followed by its causes, `error: cause: cause`, as the command line prints it
    /// (the same text as `anyhow`'s `{:#}`).
    pub fn report(&self) -> String {
        let mut text = self.to_string();
        let mut cause = std::error::Error::source(self);
        while let Some(e) = cause {
            text.push_str(": ");
            text.push_str(&e.to_string());
            cause = e.source();
        }
        text
    }
}

/// What is wrong with the text of a scenario file.
#[derive(Debug, thiserror::Error)]
pub enum SyntaxError {
    /// The text is not TOML; `line_column` is 1-based where the parser knows the place.
    #[error(
        "not valid TOML{}: {}",
        line_column.map(|(l, c)| format!(" at line {l}, column {c}")).unwrap_or_default(),
        one_line(error.message())
    )]
    NotToml {
        line_column: Option<(usize, usize)>,
        error: Box<toml::de::Error>,
    },

    /// A field holds a value of the wrong kind (a number where a table belongs).
    #[error("field `{field}` must be a {expected}, found {found}")]
    WrongType {
        field: String,
        expected: &'static str,
        found: &'static str,
    },

    /// The file names no preset.
    #[error("missing field `preset` (allowed: {allowed})")]
    MissingPreset { allowed: String },

    /// A field is unknown, missing or not of its type; `path` is its full key (`disc.mass`,
    /// empty for the whole table).
    #[error(
        "{}{}",
        if path.is_empty() { String::new() } else { format!("field `{path}`: ") },
        first_line(error)
    )]
    Field {
        path: String,
        error: Box<toml::de::Error>,
    },

    /// A built-in preset could not be written as a table to merge the file onto.
    #[error("internal: preset does not serialise")]
    PresetDoesNotSerialise(#[source] toml::ser::Error),
}

/// The words of `text` on one line.
fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The first line of an error's message: toml appends its own context on further lines
/// ("in `disc`"), which the key path already says.
fn first_line(error: &toml::de::Error) -> String {
    error
        .to_string()
        .lines()
        .next()
        .unwrap_or_default()
        .to_owned()
}

/// Why a run was stopped as diverged.
#[derive(Debug, thiserror::Error)]
pub enum Divergence {
    /// A state variable is NaN or infinite.
    #[error("the state is not finite (NaN or infinity)")]
    NotFinite,

    /// The disc's lateral orbit radius or axial excursion `distance` \[m\] passed `limit` \[m\].
    #[error(
        "the disc moved {distance:.4e} m from the axis (or axially), beyond simulation.max_displacement = {limit} m"
    )]
    Runaway { distance: f64, limit: f64 },

    /// The disc reached the tank wall at `world_from_contact` \[m\] with the gap `gap` \[m\] (≤ 0).
    #[error(
        "the disc struck the tank wall at ({:.4}, {:.4}, {:.4}) m (gap {gap:.3e} m)",
        world_from_contact[0], world_from_contact[1], world_from_contact[2]
    )]
    TankWall {
        world_from_contact: [f64; 3],
        gap: f64,
    },

    /// The reference model's adaptive integrator could not take the next step.
    #[error("the reference integrator stopped")]
    IntegratorStopped(#[source] Dopri5Error),
}

/// An invariant of a multibody's assembly that the physics engine or a solver did not keep.
#[derive(Debug, thiserror::Error)]
pub enum AssemblyError {
    /// rapier refused a joint of `structure` (`the rig tree`, `the segmented shaft`).
    #[error("rapier refused a joint of {structure}")]
    JointRefused { structure: &'static str },

    /// A body of `structure` is not a link of a multibody.
    #[error("a {structure} body is not a multibody link")]
    NotALink { structure: &'static str },

    /// The links of `structure` are split over several multibodies.
    #[error("the links of {structure} are not one multibody")]
    NotOneMultibody { structure: &'static str },

    /// The multibody's handle no longer names a multibody.
    #[error("multibody index")]
    MissingMultibody,

    /// A link id names no link of the multibody.
    #[error("link index")]
    MissingLink,

    /// The assembled multibody has a different number of degrees of freedom.
    #[error("expected {expected} DoFs, found {found}")]
    DofCount { expected: usize, found: usize },

    /// The articulated solver's joint-space inertia of `segment` cannot be inverted.
    #[error("segment {segment}'s joint-space inertia is singular")]
    SingularSegment { segment: usize },

    /// The engine gave no joint-space inertia to solve against.
    #[error("the engine has no joint-space inertia")]
    NoJointSpaceInertia,

    /// The solver has no exact resolution of the dry spin friction.
    #[error("this solver does not resolve dry spin friction exactly")]
    NoExactSpinFriction,
}

/// Shorthand for results of the twin.
pub type Result<T, E = TwinError> = std::result::Result<T, E>;

/// A number as messages print it: 6 significant digits, trailing zeros dropped, exponent form
/// beyond [1e-4, 1e6) (`1e308`, not its 309 digits).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sig6(pub f64);

impl std::fmt::Display for Sig6 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        if !v.is_finite() || v == 0.0 {
            return write!(f, "{v}");
        }
        let trim = |s: &str| -> String {
            if s.contains('.') {
                s.trim_end_matches('0').trim_end_matches('.').to_owned()
            } else {
                s.to_owned()
            }
        };
        let a = v.abs();
        if (1e-4..1e6).contains(&a) {
            let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
            write!(f, "{}", trim(&format!("{v:.decimals$}")))
        } else {
            let s = format!("{v:.5e}");
            match s.split_once('e') {
                Some((m, e)) => write!(f, "{}e{e}", trim(m)),
                None => write!(f, "{s}"),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Sig6;

    #[test]
    fn six_significant_digits() {
        for (v, want) in [
            (1e308, "1e308"),
            (0.0382, "0.0382"),
            (22.181, "22.181"),
            (1234567.0, "1.23457e6"),
            (-3.25e-7, "-3.25e-7"),
            (0.1 + 0.2, "0.3"),
            (5e7, "5e7"),
            (0.0, "0"),
            (100.0, "100"),
        ] {
            assert_eq!(Sig6(v).to_string(), want, "{v}");
        }
    }
}
