//! The one-screen summary `rig run` prints.

use std::path::Path;
use twin::summary::{RunSummary, RESIDUAL_WARNING};

/// Prints the summary screen; a closed stdout (`rig run | head`) is not an error.
pub fn print_summary(s: &RunSummary, rrd: &Path, json: &Path) {
    let _ = write_summary(&mut std::io::stdout().lock(), s, rrd, json);
}

fn write_summary(
    out: &mut impl std::io::Write,
    s: &RunSummary,
    rrd: &Path,
    json: &Path,
) -> std::io::Result<()> {
    let lines: Vec<String> = s
        .dominant_frequencies_hz
        .iter()
        .zip(&s.dominant_amplitudes_m)
        .map(|(f, a)| format!("{f:.3} Hz ({a:.3e} m)"))
        .collect();
    writeln!(
        out,
        "{} — {} model{}{}",
        s.scenario,
        s.model,
        s.solver
            .as_ref()
            .map_or(String::new(), |solver| format!(" ({solver} solver)")),
        if s.completed {
            ""
        } else {
            " — STOPPED EARLY"
        }
    )?;
    if s.model == "reference" {
        writeln!(
            out,
            "  simulated       {:.3} s in {} adaptive steps ({} rejected), sampled every {:.1e} s",
            s.duration_s, s.steps, s.rejected_steps, s.sample_dt_s
        )?;
    } else {
        writeln!(
            out,
            "  simulated       {:.3} s in {} steps of {:.3e} s",
            s.duration_s, s.steps, s.dt_s
        )?;
    }
    writeln!(
        out,
        "  wall time       {:.3} s  (real-time factor {})",
        s.wall_s,
        significant(s.real_time_factor)
    )?;
    writeln!(
        out,
        "  max orbit       {:.4e} m at t = {:.3} s",
        s.max_orbit_radius_m, s.max_orbit_radius_at_s
    )?;
    match s.spectrum_window_s {
        Some([w0, w1]) => writeln!(
            out,
            "  dominant lines  {} (X, {w0:.2}–{w1:.2} s)",
            lines.join(", ")
        )?,
        None => writeln!(
            out,
            "  dominant lines  none: the run is too short for a spectrum"
        )?,
    }
    writeln!(
        out,
        "  natural freqs   lateral {:.3} Hz, axial {:.3} Hz, torsional {:.3} Hz (motor held)",
        s.natural_frequencies_hz.lateral,
        s.natural_frequencies_hz.axial,
        s.natural_frequencies_hz.torsional_locked
    )?;
    if !s.bending_modes_hz.is_empty() {
        let modes: Vec<String> = s
            .bending_modes_hz
            .iter()
            .map(|f| format!("{f:.3} Hz"))
            .collect();
        writeln!(
            out,
            "  bending modes   {} (the segmented chain at rest)",
            modes.join(", ")
        )?;
    }
    writeln!(
        out,
        "  energy change   {:.4e} J (stored: at the end less at the start)",
        s.energy_change_j
    )?;
    let b = &s.energy_balance;
    let share = b.residual_fraction.map_or(String::new(), |f| {
        format!(" ({:+.3} % of the drive work)", 100.0 * f)
    });
    writeln!(
        out,
        "  energy balance  drive work {:.4e} J, dissipated {:.4e} J, left over {:.3e} J{share}",
        b.drive_work_j, b.dissipated_j, b.residual_j
    )?;
    if let Some(f) = b.residual_fraction.filter(|f| f.abs() > RESIDUAL_WARNING) {
        let finer = if s.model == "reference" {
            "a tighter simulation.rtol".to_owned()
        } else {
            format!("a smaller simulation.dt (now {:.4e} s)", s.dt_s)
        };
        writeln!(
            out,
            "  warning         the integration leaves {:+.2} % of the drive work unaccounted \
             (above {} %): {finer} resolves the run better",
            100.0 * f,
            100.0 * RESIDUAL_WARNING,
        )?;
    }
    writeln!(
        out,
        "  contact         {:.2} % of the time (casing {:.2} %, rub screw {:.2} %), max F_N {:.3e} N",
        100.0 * s.contact_fraction,
        100.0 * s.contact_fraction_by_pair.casing,
        100.0 * s.contact_fraction_by_pair.rub_screw,
        s.max_normal_force_n
    )?;
    if s.contact_fraction > 0.0 {
        writeln!(
            out,
            "  penetration     max {:.3e} m into the casing, {:.3e} m into the rub screw",
            s.max_penetration_m.casing, s.max_penetration_m.rub_screw
        )?;
    }
    writeln!(
        out,
        "  whirl           {} (whirl index {:+.3} over the spectrum window)",
        s.whirl.direction, s.whirl.index
    )?;
    if let Some(st) = &s.steady_state {
        let lines = |l: &[[f64; 2]]| {
            if l.is_empty() {
                return "none within 60 dB".to_owned();
            }
            l.iter()
                .map(|[f, a]| format!("{f:+.2} Hz {a:.3e} m"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        writeln!(
            out,
            "  steady state    {:.2}–{:.2} s at {:.2} rad/s: 1X {:.4e} m at {:.4} rad, backward 1X {:.3e} m (the 1X whirls {})\n                  lines forward {}; backward {}",
            st.window_s[0],
            st.window_s[1],
            st.speed_rad_s,
            st.one_x_m,
            st.one_x_phase_rad,
            st.backward_one_x_m,
            st.whirl,
            lines(&st.forward_lines),
            lines(&st.backward_lines)
        )?;
    }
    if s.drive.on_bottom_fraction > 0.0 {
        writeln!(
            out,
            "  bit             on bottom {:.2} %, stuck {:.2} % of the time; mean TOB {:.4} N m, mean WOB {:.4e} N",
            100.0 * s.drive.on_bottom_fraction,
            100.0 * s.drive.stick_fraction,
            s.drive.mean_torque_on_bit_nm,
            s.drive.mean_weight_on_bit_n
        )?;
    }
    writeln!(out, "  recording       {}", rrd.display())?;
    writeln!(out, "  summary         {}", json.display())?;
    Ok(())
}

/// A ratio with three significant digits (12.1, 0.0188).
fn significant(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return format!("{v}");
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}
