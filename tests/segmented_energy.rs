#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
//! Energy of the segmented flexible shaft (`simulation.model = "segmented"`, the articulated
//! solver, N = 21) spinning freely with nothing that can add or remove energy, at 1600 and
//! 10 000 rpm. Run with `--nocapture` to see the measured figures.
//!
//! Undamped, the spinning chain is not stable at the step the model accepts: with every damper
//! off, including the material damping β, a run at dt = 1.25e-5 s (ω·dt = 1.4 for the chain's
//! highest mode, within the model's 1.6) gains energy exponentially from any perturbation and
//! diverges, at 1600 rpm after 0.058 s, at 10 000 rpm after 0.010 s. A smaller step only slows the
//! growth (1600 rpm: diverged after 0.089 s at dt = 1e-5 s, 0.17 s at 6.25e-6 s, 0.73 s at
//! 1.5625e-6 s). At rest it does not grow, and spinning without any perturbation (no imbalance, no
//! offset) it stays constant to the last bit. The default
//! β = 1e-6 s suppresses it (β = 1e-7 s holds at 1600 rpm, and β = 3e-7 s does not at 10 000 rpm).
//! So each speed is checked twice: undamped, at dt = 7.8125e-7 s, 16 times below the usual step,
//! which holds for 20 revolutions (the growth shows in their second half); and with
//! the default material damping at the usual step, by its energy balance (energy plus the work the
//! dampers dissipated).

use rig_tests::run_toml;
use std::f64::consts::TAU;
use twin::ModelKind;

/// The usual step of the segmented shaft \[s\]: its chain's highest mode (1.1e5 rad/s at N = 21)
/// at ω·dt = 1.4, within the 1.6 the model accepts.
const DT: f64 = 1.25e-5;

/// The step of the undamped runs \[s\]: DT / 16.
const DT_UNDAMPED: f64 = DT / 16.0;

/// The preset's material damping β \[s\].
const BETA: f64 = 1e-6;

/// The bench's shaft with every damper off (lateral, axial and torsional ratios, the bottom
/// bearing's damping, and the material damping β \[s\] unless given), in air, without gravity, the
/// bit off the rock, the casing and the rub screw out of reach, and the motor free: it turns at
/// `rpm` from the start and no torque acts on it. The 3.2 g imbalance and a 0.2 mm initial offset
/// of the disc set the bending modes ringing.
fn scenario(rpm: f64, beta: f64, duration: f64, dt: f64, sample_dt: f64, shaft: &str) -> String {
    format!(
        "preset = \"bench\"\n\
         [shaft]\nmaterial_damping = {beta}\nbearing_damping = 0.0\n{shaft}\
         [damping]\nlateral_ratio = 0.0\naxial_ratio = 0.0\ntorsional_ratio = 0.0\n\
         [environment]\ngravity = 0.0\n\
         [bit]\nweight_model = \"none\"\n\
         [fluid]\nmedium = \"air\"\n\
         [casing]\nclearance = 0.03\n[rub_screw]\nclearance = 0.02\n\
         [drive]\nprofile = \"free\"\nspeed_rpm = {rpm}\n\
         [simulation]\nmodel = \"segmented\"\nduration = {duration}\ndt = {dt}\nsample_dt = {sample_dt}\n\
         [simulation.initial]\nx = 2e-4\n"
    )
}

/// What one run measured, on the balance B = E + ∫(dissipation − drive power) dt (the energy
/// itself when nothing dissipates), relative to the total energy E0 at the start.
#[derive(Debug)]
struct Figures {
    /// Motor revolutions over the run.
    revolutions: f64,
    /// Slope of the least-squares line B(revolution) over E0, per revolution.
    fit_drift: f64,
    /// (mean B over the last whole revolution − mean B over the first) / E0, per revolution
    /// between them.
    end_drift: f64,
    /// The same slope fitted over the first and the second half of the run.
    half_drifts: [f64; 2],
    /// Largest |B − the fitted line| over E0.
    oscillation: f64,
    /// Largest |B − E0| over E0.
    max_deviation: f64,
    /// Dissipated energy over E0.
    dissipated: f64,
}

/// Least-squares slope and intercept of v(r).
fn line(r: &[f64], v: &[f64]) -> (f64, f64) {
    let n = r.len() as f64;
    let (mr, mv) = (r.iter().sum::<f64>() / n, v.iter().sum::<f64>() / n);
    let (mut srr, mut srv) = (0.0, 0.0);
    for (a, b) in r.iter().zip(v) {
        srr += (a - mr) * (a - mr);
        srv += (a - mr) * (b - mv);
    }
    let slope = srv / srr;
    (slope, mv - slope * mr)
}

fn measure(label: &str, rpm: f64, beta: f64, duration: f64, dt: f64) -> Figures {
    measure_with(label, rpm, beta, duration, dt, "")
}

/// [`measure`] with more `[shaft]` lines.
fn measure_with(label: &str, rpm: f64, beta: f64, duration: f64, dt: f64, shaft: &str) -> Figures {
    let sample_dt = 2.5e-5;
    let (_, out) = run_toml(
        &scenario(rpm, beta, duration, dt, sample_dt, shaft),
        ModelKind::Segmented,
    );
    let s = &out.signals;
    let (drive_work, dissipated) = s.work();
    assert_eq!(drive_work, 0.0, "a free motor takes no drive work");
    // B = E + the work dissipated so far − the drive work so far (the trapezoid of `work`).
    let mut balance = Vec::with_capacity(s.len());
    let mut lost = 0.0;
    for k in 0..s.len() {
        if k > 0 {
            let h = s.time[k] - s.time[k - 1];
            let net = |i: usize| s.dissipation[i] - s.drive_power[i];
            lost += 0.5 * (net(k - 1) + net(k)) * h;
        }
        balance.push(s.energy[k] + lost);
    }
    let e0 = s.energy[0];
    let rev: Vec<f64> = s.theta.iter().map(|th| (th - s.theta[0]) / TAU).collect();
    let (slope, intercept) = line(&rev, &balance);
    let oscillation = rev
        .iter()
        .zip(&balance)
        .map(|(r, b)| (b - (intercept + slope * r)).abs())
        .fold(0.0, f64::max)
        / e0;
    let half = rev.len() / 2;
    let half_drifts = [
        line(&rev[..half], &balance[..half]).0 / e0,
        line(&rev[half..], &balance[half..]).0 / e0,
    ];
    let revolutions = rev[rev.len() - 1];
    let mean_over = |lo: f64, hi: f64| {
        let (sum, count) = rev
            .iter()
            .zip(&balance)
            .filter(|(r, _)| **r >= lo && **r < hi)
            .fold((0.0, 0usize), |(s, c), (_, b)| (s + b, c + 1));
        sum / count as f64
    };
    let last = revolutions.floor();
    let end_drift = (mean_over(last - 1.0, last) - mean_over(0.0, 1.0)) / e0 / (last - 1.0);
    let max_deviation = balance.iter().map(|b| (b - e0).abs()).fold(0.0, f64::max) / e0;
    let f = Figures {
        revolutions,
        fit_drift: slope / e0,
        end_drift,
        half_drifts,
        oscillation,
        max_deviation,
        dissipated: dissipated / e0,
    };
    println!(
        "{label}, {rpm} rpm, β = {beta:e} s: {:.3} revolutions in {duration} s, {} steps of {dt:e} s \
         in {:.2} s wall; E0 = {e0:.6e} J; per revolution, relative to E0: drift {:+.2e} (fit), \
         {:+.2e} (last minus first revolution), {:+.2e} / {:+.2e} (fit over the first / second half); \
         oscillation about the fit {:.2e}; max |B − E0|/E0 {:.2e}; dissipated {:.2e} of E0",
        f.revolutions,
        out.steps,
        out.wall_s,
        f.fit_drift,
        f.end_drift,
        f.half_drifts[0],
        f.half_drifts[1],
        f.oscillation,
        f.max_deviation,
        f.dissipated,
    );
    f
}

/// At 1600 rpm (above the first critical speed, 1332 rpm), 20.3 revolutions (0.76 s).
#[test]
fn segmented_energy_at_1600_rpm() {
    let f = measure("undamped", 1600.0, 0.0, 0.76, DT_UNDAMPED);
    assert!(f.revolutions >= 20.0);
    rig_tests::figures::figure(
        "segmented.energy.undamped.1600rpm",
        "segmented shaft, free motor, every damper off, 1600 rpm at dt = 7.8125e-7 s: energy drift per revolution relative to E0 (fit), and the oscillation about the fit",
        format!("{:+.2e} per revolution, oscillation {:.2e}", f.fit_drift, f.oscillation),
    );
    // Measured, per revolution relative to E0: drift +2.54e-6 (fit), +4.06e-6 (last minus first
    // revolution); −1.45e-8 over the first half and +8.03e-6 over the second (the growth);
    // oscillation about the fit 7.88e-5; max |E − E0|/E0 1.15e-4. Nothing dissipates: the
    // balance is the energy.
    assert_eq!(f.dissipated, 0.0);
    assert!(f.fit_drift.abs() < 2.5e-5, "drift {:e}", f.fit_drift);
    assert!(f.end_drift.abs() < 4e-5, "drift {:e}", f.end_drift);
    assert!(
        f.half_drifts[0].abs() < 1.4e-7,
        "first half {:e}",
        f.half_drifts[0]
    );
    assert!(
        f.half_drifts[1].abs() < 8e-5,
        "second half {:e}",
        f.half_drifts[1]
    );
    assert!(f.oscillation < 7.8e-4, "oscillation {:e}", f.oscillation);
    assert!(f.max_deviation < 1.1e-3, "deviation {:e}", f.max_deviation);

    let g = measure("material damping", 1600.0, BETA, 0.76, DT);
    rig_tests::figures::figure(
        "segmented.energy.damped.1600rpm",
        "segmented shaft, free motor, the default material damping (β = 1e-6 s) only, 1600 rpm at dt = 1.25e-5 s: change per revolution of the energy plus the dampers' work, relative to E0 (fit)",
        format!("{:+.2e} per revolution", g.fit_drift),
    );
    // Measured: the balance loses 8.41e-7 of E0 per revolution (fit; 8.33e-7 last minus first),
    // steadily (8.75e-7 / 7.97e-7 over the halves), about twice what the material damping itself
    // dissipates over the run (3.95e-7 of E0); half the step halves it (4.29e-7 at 6.25e-6 s): an
    // O(dt) loss of the solver. Oscillation about the fit 4.85e-7.
    assert!(
        g.fit_drift < 0.0,
        "the solver creates energy: {:e}",
        g.fit_drift
    );
    assert!(g.fit_drift.abs() < 8e-6, "drift {:e}", g.fit_drift);
    assert!(g.end_drift.abs() < 8e-6, "drift {:e}", g.end_drift);
    assert!(g.oscillation < 4.8e-6, "oscillation {:e}", g.oscillation);
}

/// At 10 000 rpm (7.5 times the first critical speed), 25 revolutions (0.15 s).
#[test]
fn segmented_energy_at_10000_rpm() {
    let f = measure("undamped", 10000.0, 0.0, 0.15, DT_UNDAMPED);
    assert!(f.revolutions >= 20.0);
    rig_tests::figures::figure(
        "segmented.energy.undamped.10000rpm",
        "segmented shaft, free motor, every damper off, 10000 rpm at dt = 7.8125e-7 s: energy drift per revolution relative to E0 (fit), and the oscillation about the fit",
        format!("{:+.2e} per revolution, oscillation {:.2e}", f.fit_drift, f.oscillation),
    );
    // Measured, per revolution relative to E0: drift +2.89e-7 (fit), +5.50e-7 (last minus first
    // revolution); −6.56e-7 over the first half and +2.39e-6 over the second; oscillation about
    // the fit 4.10e-5; max |E − E0|/E0 4.11e-5.
    assert_eq!(f.dissipated, 0.0);
    assert!(f.fit_drift.abs() < 2.8e-6, "drift {:e}", f.fit_drift);
    assert!(f.end_drift.abs() < 5.5e-6, "drift {:e}", f.end_drift);
    assert!(
        f.half_drifts[0].abs() < 6.5e-6,
        "first half {:e}",
        f.half_drifts[0]
    );
    assert!(
        f.half_drifts[1].abs() < 2.3e-5,
        "second half {:e}",
        f.half_drifts[1]
    );
    assert!(f.oscillation < 4.1e-4, "oscillation {:e}", f.oscillation);
    assert!(f.max_deviation < 4.1e-4, "deviation {:e}", f.max_deviation);

    let g = measure("material damping", 10000.0, BETA, 0.15, DT);
    rig_tests::figures::figure(
        "segmented.energy.damped.10000rpm",
        "segmented shaft, free motor, the default material damping (β = 1e-6 s) only, 10000 rpm at dt = 1.25e-5 s: change per revolution of the energy plus the dampers' work, relative to E0 (fit)",
        format!("{:+.2e} per revolution", g.fit_drift),
    );
    // Measured: the balance loses 4.28e-6 of E0 per revolution (fit; 4.68e-6 last minus first;
    // 6.78e-6 / 2.17e-6 over the halves; 3.38e-6 at half the step); oscillation about the fit
    // 2.26e-5; max |B − E0|/E0 1.13e-4.
    assert!(
        g.fit_drift < 0.0,
        "the solver creates energy: {:e}",
        g.fit_drift
    );
    assert!(g.fit_drift.abs() < 4e-5, "drift {:e}", g.fit_drift);
    assert!(g.end_drift.abs() < 4.5e-5, "drift {:e}", g.end_drift);
    assert!(g.oscillation < 2.2e-4, "oscillation {:e}", g.oscillation);
}

/// A top bearing (`shaft.top_bearing_stiffness`, the top joint's lateral spring, explicit, and
/// damper, implicit) in the energy and the dissipation: the shaft at rest ringing from its
/// 0.2 mm offset (spread along the pinned shape, so the top's own mode on the bearing rings too),
/// every other damper off, 0.5 s. The energy plus the dampers' work is as constant as the pinned
/// shaft's energy, with the bearing's damper off and on, while the damper takes a fifth of it.
/// Measured, largest deviation relative to E0: pinned 1.13e-3, the bearing 1.60e-3, with its
/// damper 1.12e-3 (the damper took 0.216).
#[test]
fn a_top_bearing_keeps_the_energy_balance() {
    let run = |shaft: &str| {
        let (_, out) = run_toml(
            &scenario(0.0, 0.0, 0.5, DT, DT, shaft),
            ModelKind::Segmented,
        );
        let s = &out.signals;
        let (_, dissipated) = s.work();
        let e0 = s.energy[0];
        let (mut lost, mut worst) = (0.0, 0.0f64);
        for k in 1..s.len() {
            let h = s.time[k] - s.time[k - 1];
            lost += 0.5 * (s.dissipation[k - 1] + s.dissipation[k]) * h;
            worst = worst.max((s.energy[k] + lost - e0).abs() / e0);
        }
        println!(
            "{}: E0 = {e0:.4e} J, dissipated {:.3e} of E0, largest |E + dissipated − E0|/E0 \
             {worst:.3e}",
            if shaft.is_empty() {
                "pinned top"
            } else {
                shaft.trim()
            },
            dissipated / e0,
        );
        (dissipated / e0, worst)
    };
    let (_, pinned) = run("");
    let (none, undamped) = run("top_bearing_stiffness = 3e5\n");
    let (taken, damped) = run("top_bearing_stiffness = 3e5\ntop_bearing_damping = 300.0\n");
    assert_eq!(none, 0.0);
    assert!(taken > 0.1, "the bearing's damper took {taken} of E0");
    assert!(undamped < 2.0 * pinned, "{undamped} against {pinned}");
    assert!(damped < 2.0 * pinned, "{damped} against {pinned}");
}
