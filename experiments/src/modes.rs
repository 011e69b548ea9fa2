//! `rig modes`: the flexible shaft's natural frequencies, whirl directions and Campbell diagram.

use crate::plot::{self, Curve};
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::path::Path;
use twin_modal::{FeBeam, LinearRotor, Segmented};

/// Which linear model of the shaft.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum ModalModel {
    /// N rigid segments with bending springs EI/ℓ (the segmented multibody's linearisation).
    Segmented,
    /// Euler–Bernoulli finite elements (the independent reference).
    Fe,
}

/// Finite elements of the `fe` model.
pub const FE_ELEMENTS: usize = 32;
/// Modes tracked on the Campbell diagram.
pub const CAMPBELL_MODES: usize = 6;

/// Parses `FROM..TO` \[rpm\] given to the option `flag` (named in the errors).
pub fn parse_speeds(flag: &str, text: &str) -> Result<(f64, f64)> {
    let (a, b) = text
        .split_once("..")
        .with_context(|| format!("{flag} {text}: expected FROM..TO in rpm, e.g. 0..10000"))?;
    let parse = |v: &str| {
        v.trim()
            .parse::<f64>()
            .with_context(|| format!("{flag} {text}: `{v}` is not a number"))
    };
    let (from, to) = (parse(a)?, parse(b)?);
    if !(from.is_finite() && to.is_finite() && from >= 0.0 && to > from && to <= 1.0e6) {
        anyhow::bail!("{flag} {text}: need 0 ≤ FROM < TO ≤ 1e6 rpm (got FROM = {from}, TO = {to})");
    }
    Ok((from, to))
}

/// The rotor of a rig.
fn rotor(rig: &twin::RigModel, model: ModalModel, segments: usize) -> Result<Box<dyn LinearRotor>> {
    let spec = twin::model::shaft_spec(rig);
    Ok(match model {
        ModalModel::Segmented => Box::new(Segmented::new(&spec, segments)?),
        ModalModel::Fe => Box::new(FeBeam::new(&spec, FE_ELEMENTS)?),
    })
}

/// Everything `rig modes` computes and writes.
pub struct ModesReport {
    /// Printable text.
    pub text: String,
}

/// The logarithmic decrement 2πζ/√(1 − ζ²) of a damping ratio ζ \[-\].
fn log_decrement(zeta: f64) -> f64 {
    std::f64::consts::TAU * zeta / (1.0 - zeta * zeta).sqrt()
}

/// A bearing's stiffness as `rig modes` names it: one figure when isotropic, else x and y.
fn bearing_text(b: &twin::params::BearingAxes) -> String {
    let [kx, ky] = b.stiffness.map(twin::error::Sig6);
    let [cx, cy] = b.damping.map(twin::error::Sig6);
    let stiffness = if b.stiffness[0] == b.stiffness[1] {
        format!("{kx} N/m")
    } else {
        format!("k_xx {kx} / k_yy {ky} N/m")
    };
    match (b.damping[0] == b.damping[1], b.damping == [0.0; 2]) {
        (_, true) => stiffness,
        (true, false) => format!("{stiffness}, {cx} N s/m"),
        (false, false) => format!("{stiffness}, c_xx {cx} / c_yy {cy} N s/m"),
    }
}

/// Runs the modal analysis and writes `DIR/NAME.campbell.{csv,svg,rrd}`.
#[allow(clippy::too_many_arguments)]
pub fn run(
    name: &str,
    rig: &twin::RigModel,
    model: ModalModel,
    segments: usize,
    speeds_rpm: (f64, f64),
    steps: usize,
    dir: &Path,
) -> Result<ModesReport> {
    let rotor = rotor(rig, model, segments)?;
    let mut text = String::new();
    let label = match model {
        ModalModel::Segmented => format!("segmented shaft, N = {segments}"),
        ModalModel::Fe => format!("Timoshenko FE, {FE_ELEMENTS} elements"),
    };
    let shaft = &rig.params().shaft;
    let top = match shaft.top_bearing() {
        Some(t) => format!("the top bearing {}", bearing_text(&t)),
        None => "pinned at the top".to_owned(),
    };
    writeln!(
        text,
        "{name}: {label}, the bottom bearing {}, {top}",
        bearing_text(&shaft.bottom_bearing())
    )?;
    let at_rest = twin_modal::modes(rotor.as_ref(), 0.0)?;
    writeln!(text, "\nat rest:")?;
    // An isotropic rotor's modes come in x/y pairs at rest: each frequency listed once.
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-6 * b.max(1.0);
    let mut listed = 0;
    let mut i = 0;
    while i < at_rest.len() && listed < CAMPBELL_MODES {
        let f = at_rest[i].frequency_hz;
        let pair = at_rest.get(i + 1).is_some_and(|m| same(m.frequency_hz, f));
        listed += 1;
        let kind = if pair { "an x/y pair" } else { "one plane" };
        let zeta = at_rest[i].damping_ratio;
        let damped = if zeta != 0.0 {
            format!(", ζ = {zeta:.5}, log. decrement {:.5}", log_decrement(zeta))
        } else {
            String::new()
        };
        writeln!(text, "  mode {listed}: {f:>10.3} Hz ({kind}{damped})")?;
        i += if pair { 2 } else { 1 };
    }
    let speeds: Vec<f64> = (0..steps)
        .map(|i| {
            let u = if steps > 1 {
                i as f64 / (steps - 1) as f64
            } else {
                0.0
            };
            twin_modal::rpm_to_rad_per_s(speeds_rpm.0 + u * (speeds_rpm.1 - speeds_rpm.0))
        })
        .collect();
    let table = twin_modal::campbell(rotor.as_ref(), &speeds, CAMPBELL_MODES)?;
    let mut criticals = Vec::new();
    for order in [1.0, 2.0, 3.0] {
        criticals.extend(table.critical_speeds(order)?);
    }
    writeln!(
        text,
        "\nCampbell diagram ({} speeds):\n{table}",
        speeds.len()
    )?;
    writeln!(text, "critical speeds (crossings with 1X, 2X, 3X):")?;
    for c in &criticals {
        writeln!(
            text,
            "  {:.0}X × mode {} ({}): {:.1} rpm at {:.3} Hz",
            c.order,
            c.branch + 1,
            c.whirl,
            c.rpm,
            c.frequency_hz
        )?;
    }
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let rpm: Vec<f64> = speeds
        .iter()
        .map(|&w| twin_modal::rad_per_s_to_rpm(w))
        .collect();
    let against_speed = |values: &[f64]| -> Vec<(f64, Option<f64>)> {
        rpm.iter()
            .zip(values)
            .map(|(&r, &v)| (r, Some(v)))
            .collect()
    };
    let mut curves: Vec<Curve> = table
        .branches
        .iter()
        .enumerate()
        .map(|(k, b)| Curve {
            label: format!(
                "mode {} ({})",
                k + 1,
                b.whirl.last().map_or("?".to_owned(), |w| w.to_string())
            ),
            points: against_speed(&b.frequency_hz),
        })
        .collect();
    let file = |ext: &str| dir.join(format!("{name}.campbell.{ext}"));
    // A damped rotor: each branch's damping ratio against the speed (the stability map), in the
    // table and its own plot.
    let damped = table.is_damped();
    let mut columns = curves.clone();
    if damped {
        let damping: Vec<Curve> = table
            .branches
            .iter()
            .zip(&curves)
            .map(|(b, c)| Curve {
                label: format!("{} ζ", c.label),
                points: against_speed(&b.damping_ratio),
            })
            .collect();
        columns.extend(damping.iter().cloned());
        plot::line_plot_with_markers(
            &dir.join(format!("{name}.damping.svg")),
            &format!("{name}: damping ratio of each mode ({label})"),
            "spin speed [rpm]",
            "damping ratio ζ [-]",
            &damping,
            &[],
        )?;
    }
    plot::write_csv(&file("csv"), "speed [rpm]", &columns)?;
    for order in [1.0, 2.0, 3.0] {
        curves.push(Curve {
            label: format!("{order:.0}X"),
            points: rpm.iter().map(|&r| (r, Some(order * r / 60.0))).collect(),
        });
    }
    let markers: Vec<(f64, f64)> = criticals.iter().map(|c| (c.rpm, c.frequency_hz)).collect();
    plot::line_plot_with_markers(
        &file("svg"),
        &format!("{name}: Campbell diagram ({label}); dots: critical speeds"),
        "spin speed [rpm]",
        "natural frequency [Hz]",
        &curves,
        &markers,
    )?;
    twin_recording::modes::write_campbell_recording(
        &file("rrd"),
        name,
        &table,
        &format!("```text\n{text}\n```"),
    )?;
    writeln!(
        text,
        "\nwrote {}, {}{} and {}",
        file("csv").display(),
        file("svg").display(),
        if damped {
            format!(", {}", dir.join(format!("{name}.damping.svg")).display())
        } else {
            String::new()
        },
        file("rrd").display()
    )?;
    Ok(ModesReport { text })
}
