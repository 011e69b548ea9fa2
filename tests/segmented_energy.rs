#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
//! Energy of the segmented flexible shaft (`simulation.model = "segmented"`, the articulated
//! solver, N = 21) spinning freely with nothing that can add or remove energy, at 1600 and
//! 10 000 rpm. Run with `--nocapture` to see the measured figures.
//!
//! Undamped, at the step the model accepts (dt = 1.25e-5 s, ω·dt = 1.4 for the chain's highest
//! mode, within the model's 1.6), the spinning chain keeps its energy: its velocity-product terms
//! are taken at the step's midpoint (the articulated solver's module docs). Before, they were
//! linearly implicit, and a run with every damper off gained energy exponentially from any
//! perturbation and diverged, at 1600 rpm after 0.058 s, at 10 000 rpm after 0.010 s; the
//! default β = 1e-6 s suppressed it. Each speed is checked twice at the usual step: undamped, by
//! the energy itself, and with the default material damping, by its energy balance (energy plus
//! the work the dampers dissipated).

use rig_tests::run_toml;
use std::f64::consts::TAU;
use twin::ModelKind;

/// The usual step of the segmented shaft \[s\]: its chain's highest mode (1.1e5 rad/s at N = 21)
/// at ω·dt = 1.4, within the 1.6 the model accepts.
const DT: f64 = 1.25e-5;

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
    let f = measure("undamped", 1600.0, 0.0, 0.76, DT);
    assert!(f.revolutions >= 20.0);
    rig_tests::figures::figure(
        "segmented.energy.undamped.1600rpm",
        "segmented shaft, free motor, every damper off, 1600 rpm at dt = 1.25e-5 s: energy drift per revolution relative to E0 (fit), and the oscillation about the fit",
        format!("{:+.2e} per revolution, oscillation {:.2e}", f.fit_drift, f.oscillation),
    );
    // Measured, per revolution relative to E0: drift −9.46e-11 (fit), −2.62e-10 (last minus
    // first revolution); −4.30e-9 over the first half and +4.42e-9 over the second (no growth);
    // oscillation about the fit 2.42e-7; max |E − E0|/E0 2.40e-7. Before the midpoint: +2.54e-6
    // per revolution even at dt/16, and a divergence at this step. Nothing dissipates: the
    // balance is the energy.
    assert_eq!(f.dissipated, 0.0);
    assert!(f.fit_drift.abs() < 9e-10, "drift {:e}", f.fit_drift);
    assert!(f.end_drift.abs() < 2.6e-9, "drift {:e}", f.end_drift);
    for half in f.half_drifts {
        assert!(half.abs() < 4.4e-8, "half {half:e}");
    }
    assert!(f.oscillation < 2.4e-6, "oscillation {:e}", f.oscillation);
    assert!(f.max_deviation < 2.4e-6, "deviation {:e}", f.max_deviation);

    let g = measure("material damping", 1600.0, BETA, 0.76, DT);
    rig_tests::figures::figure(
        "segmented.energy.damped.1600rpm",
        "segmented shaft, free motor, the default material damping (β = 1e-6 s) only, 1600 rpm at dt = 1.25e-5 s: change per revolution of the energy plus the dampers' work, relative to E0 (fit)",
        format!("{:+.2e} per revolution", g.fit_drift),
    );
    // Measured: the balance changes by −9.50e-11 of E0 per revolution (fit; −2.46e-10 last minus
    // first), 1/200 of the 4.43e-7 of E0 the material damping dissipates over the run (before
    // the midpoint: −8.41e-7 per revolution, twice that). Oscillation about the fit 2.37e-7.
    assert!(g.fit_drift.abs() < 9.5e-10, "drift {:e}", g.fit_drift);
    assert!(g.end_drift.abs() < 2.5e-9, "drift {:e}", g.end_drift);
    assert!(g.oscillation < 2.4e-6, "oscillation {:e}", g.oscillation);
    assert!(g.dissipated > 100.0 * g.fit_drift.abs() * g.revolutions);
}

/// At 10 000 rpm (7.5 times the first critical speed), 25 revolutions (0.15 s).
#[test]
fn segmented_energy_at_10000_rpm() {
    let f = measure("undamped", 10000.0, 0.0, 0.15, DT);
    assert!(f.revolutions >= 20.0);
    rig_tests::figures::figure(
        "segmented.energy.undamped.10000rpm",
        "segmented shaft, free motor, every damper off, 10000 rpm at dt = 1.25e-5 s: energy drift per revolution relative to E0 (fit), and the oscillation about the fit",
        format!("{:+.2e} per revolution, oscillation {:.2e}", f.fit_drift, f.oscillation),
    );
    // Measured, per revolution relative to E0: drift −1.59e-8 (fit), +3.31e-8 (last minus first
    // revolution); −3.54e-8 over the first half and +7.77e-8 over the second; oscillation about
    // the fit 4.58e-6; max |E − E0|/E0 4.54e-6. Before the midpoint: a divergence at this step
    // after 0.010 s.
    assert_eq!(f.dissipated, 0.0);
    assert!(f.fit_drift.abs() < 1.6e-7, "drift {:e}", f.fit_drift);
    assert!(f.end_drift.abs() < 3.3e-7, "drift {:e}", f.end_drift);
    for half in f.half_drifts {
        assert!(half.abs() < 7.7e-7, "half {half:e}");
    }
    assert!(f.oscillation < 4.5e-5, "oscillation {:e}", f.oscillation);
    assert!(f.max_deviation < 4.5e-5, "deviation {:e}", f.max_deviation);

    let g = measure("material damping", 10000.0, BETA, 0.15, DT);
    rig_tests::figures::figure(
        "segmented.energy.damped.10000rpm",
        "segmented shaft, free motor, the default material damping (β = 1e-6 s) only, 10000 rpm at dt = 1.25e-5 s: change per revolution of the energy plus the dampers' work, relative to E0 (fit)",
        format!("{:+.2e} per revolution", g.fit_drift),
    );
    // Measured: the balance changes by −1.61e-8 of E0 per revolution (fit; +3.25e-8 last minus
    // first; −3.56e-8 / +7.74e-8 over the halves), against the 1.40e-5 of E0 the damping takes
    // over the run (before the midpoint: −4.28e-6 per revolution); oscillation about the fit
    // 4.57e-6.
    assert!(g.fit_drift.abs() < 1.6e-7, "drift {:e}", g.fit_drift);
    assert!(g.end_drift.abs() < 3.3e-7, "drift {:e}", g.end_drift);
    assert!(g.oscillation < 4.5e-5, "oscillation {:e}", g.oscillation);
    assert!(g.dissipated > 10.0 * g.fit_drift.abs() * g.revolutions);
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

/// The disc in a casing ring prestressed all around (δ = 20 µm, δ_ax = 40 µm), frictionless,
/// every damper off, at 1600 rpm, struck sideways at 0.05 m/s, 0.1 s at the usual step: it
/// rocks and whirls inside the ring pressed on both sides (its face line on one side, the rim's
/// mid-plane point on the other), and its energy stays as constant as a free shaft's. Measured:
/// largest |E − E0|/E0 1.1e-5. The face line's contact once fell back to one point when the
/// rims reached out on different sides, and the energy jumped at each switch until the disc ran
/// away within 0.05 s.
#[test]
fn a_disc_rocking_in_a_prestressed_ring_keeps_its_energy() {
    let text = format!(
        "preset = \"bench\"\n[casing]\nclearance = 2e-5\npreload = 4e-5\n\
         [casing.contact]\nfriction = 0.0\n[rub_screw]\nclearance = 5e-3\n\
         [damping]\naxial_ratio = 0.0\nlateral_ratio = 0.0\ntorsional_ratio = 0.0\n\
         [shaft]\nmaterial_damping = 0.0\n\
         [drive]\nprofile = \"constant\"\nspeed_rpm = 1600.0\n\
         [simulation]\nmodel = \"segmented\"\nduration = 0.1\ndt = {DT}\nsample_dt = {DT}\n\
         initial.vx = 0.05\n"
    );
    let (_, out) = run_toml(&text, ModelKind::Segmented);
    let s = &out.signals;
    let e0 = s.energy[0];
    let worst = s
        .energy
        .iter()
        .map(|e| (e - e0).abs() / e0)
        .fold(0.0, f64::max);
    let (drive, _) = s.work();
    let in_contact = s.casing.contact_fraction();
    println!(
        "E0 = {e0:.6} J, largest |E − E0|/E0 {worst:.3e}, drive work {drive:.3e} J, in contact \
         {in_contact:.3}"
    );
    assert!(in_contact > 0.99, "{in_contact}");
    assert!(worst < 2e-5, "{worst}");
}
