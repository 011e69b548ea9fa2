//! Heavy rub at the bench's own contact law (K_s = 2e7 N/m, μ = 0.2, v_s = 1 mm/s) at a constant
//! 1600 rpm with its imbalance, 1 s, casing clearances 50–300 µm, in the three dynamics: the
//! reference model (adaptive, friction explicit), the lumped multibody and the segmented shaft
//! (both fixed-step, dt = 1.25e-5 s, friction resolved at velocity level, `forces::slip_friction`).
//!
//! The disc falls into a dry-friction backward whirl, rolling on the bore with some slip. A
//! rolling whirl runs at the natural frequency of the rotor with the contact's stiffness at the
//! disc: √(1 + β) f_n for the lumped rotor (β = K_s/K0 ≈ 740, 605.3 Hz) and, for the flexible
//! shaft, its disc mode with K_s added at the disc (637.7 Hz for the chain of 21 segments with
//! shear; 637.8 Hz without). The two oracles differ by 5.4 %: the lumped rotor moves
//! a mass M (the disc and the shaft's share at its first mode) on one spring, while at 640 Hz,
//! above the shaft's second bending mode (388 Hz), the flexible shaft takes part with other
//! shapes. So the lumped and the flexible models are not expected to agree on this whirl's
//! frequency; each is held to its own oracle, and to the other through that ratio.
//!
//! What the tests hold:
//! - the lumped pair agree with each other (the same lumped model, two integrators);
//! - the segmented shaft's contact is a line along the disc's face (`forces::rub`): with one
//!   point at the deeper rim the contact energy jumped as it passed from rim to rim, the disc
//!   rocked on its corners and the shaft whirled at 750–800 Hz with a 0.9 mm orbit;
//! - every run's energy balance (drive work − dissipated − stored change) closes within 1 % of
//!   the drive work, the segmented shaft at the bench's step and at a quarter of it. Before, the
//!   articulated step left 0.5–2.8 % there: its velocity-product terms at a midpoint that left out
//!   the friction's loads, and its implicit torsion and axial springs, whose hk damped on top of
//!   the rig's dampers (`segmented::step_damping`).

use rig_tests::*;
use twin::sim::RunOutput;
use twin::ModelKind;
use twin_modal::{LateralMap, LinearRotor, RotorMatrices};

/// The bench's step \[s\].
const DT: f64 = 1.25e-5;

/// The whirl is measured over the run's last quarter second (the widest clearance settles into
/// it after 0.65 s) \[s\].
const WINDOW_FROM: f64 = 0.75;

fn scenario(clearance: f64, model: &str, dt: f64) -> String {
    format!(
        "preset = \"bench\"\n[casing]\nclearance = {clearance}\n\
         [drive]\nprofile = \"constant\"\nspeed_rpm = 1600.0\n\
         [simulation]\nmodel = \"{model}\"\nduration = 1.0\ndt = {dt}\nsample_dt = 1e-4\n"
    )
}

/// A run's figures.
#[derive(Debug)]
struct Whirl {
    /// Over the window: the frequency from the zero crossings of X, signed by the direction of
    /// the orbit's angular momentum (negative: backward) \[Hz\], and the mean orbit radius \[m\].
    frequency: f64,
    radius: f64,
    /// The largest orbit radius of the run \[m\].
    max_radius: f64,
    /// (Drive work − dissipated − stored change) / drive work \[-\].
    balance: f64,
}

fn whirl(out: &RunOutput) -> Whirl {
    let s = &out.signals;
    let n = s.len();
    let first = s.time.iter().position(|&t| t >= WINDOW_FROM).unwrap_or(0);
    let r = first..n;
    let f = zero_crossing_frequency(&s.time[r.clone()], &s.x[r.clone()], 0.0);
    let h: f64 = r.clone().map(|i| s.x[i] * s.vy[i] - s.y[i] * s.vx[i]).sum();
    let radius = r.clone().map(|i| s.x[i].hypot(s.y[i])).sum::<f64>() / r.len() as f64;
    let max_radius =
        s.x.iter()
            .zip(&s.y)
            .map(|(x, y)| x.hypot(*y))
            .fold(0.0, f64::max);
    let (drive, dissipated) = s.work();
    let stored = s.energy[n - 1] - s.energy[0];
    Whirl {
        frequency: f * h.signum(),
        radius,
        max_radius,
        balance: (drive - dissipated - stored) / drive,
    }
}

/// A linear rotor with a radial spring at its disc.
struct WithContact {
    matrices: RotorMatrices,
    map: LateralMap,
}

impl LinearRotor for WithContact {
    fn matrices(&self) -> &RotorMatrices {
        &self.matrices
    }
    fn lateral_map(&self) -> &LateralMap {
        &self.map
    }
}

/// The natural frequency of `rotor`'s disc-dominated backward mode with the contact's stiffness
/// `ks` \[N/m\] added at the disc, at `spin` [rad/s] \[Hz\].
fn rolling_frequency(rotor: &dyn LinearRotor, ks: f64, spin: f64) -> f64 {
    let mut matrices = rotor.matrices().clone();
    let map = rotor.lateral_map().clone();
    let (x, y) = (map.x.row(map.disc), map.y.row(map.disc));
    matrices.stiffness += (x.transpose() * x + y.transpose() * y) * ks;
    let with = WithContact { matrices, map };
    let modes = twin_modal::modes(&with, spin).expect("modes");
    let disc = modes
        .iter()
        .filter(|m| m.whirl == twin_modal::Whirl::Backward)
        .max_by(|a, b| a.disc_amplitude().total_cmp(&b.disc_amplitude()))
        .expect("a backward mode");
    disc.omega / std::f64::consts::TAU
}

fn heavy_rub(clearance: f64) {
    let um = clearance * 1e6;
    let run = |model: &str, kind: ModelKind, dt: f64| {
        let (spec, out) = run_toml(&scenario(clearance, model, dt), kind);
        let w = whirl(&out);
        println!(
            "δ = {um:.0} µm {model:>9} dt = {dt:.3e} s: whirl {:9.3} Hz, mean radius {:.4} mm, \
             max {:.4} mm, max F_N {:.0} N, largest penetration {:.4} mm; balance {:+.5} of the \
             drive work",
            w.frequency,
            w.radius * 1e3,
            w.max_radius * 1e3,
            out.signals
                .casing
                .normal_force
                .iter()
                .fold(0.0f64, |a, &b| a.max(b)),
            out.signals.casing.max_penetration() * 1e3,
            w.balance
        );
        // Completed (run_toml panics on a failure), bounded (measured at most 3.47 mm) and
        // whirling backward.
        assert!(w.max_radius < 5e-3, "{model}: orbit {} m", w.max_radius);
        assert!(
            w.frequency < 0.0,
            "{model}: not backward ({} Hz)",
            w.frequency
        );
        (spec, w)
    };
    let (spec, reference) = run("reference", ModelKind::Reference, DT);
    let (_, multibody) = run("multibody", ModelKind::Multibody, DT);
    let (_, segmented) = run("segmented", ModelKind::Segmented, DT);
    let (_, fine) = run("segmented", ModelKind::Segmented, DT / 4.0);

    let rig = spec.rig();
    let ks = rig.params().casing.contact.stiffness;
    let beta = ks / rig.params().shaft.lateral_stiffness;
    let lumped_roll =
        (1.0 + beta).sqrt() * rig.natural_frequencies().lateral / (2.0 * std::f64::consts::PI);
    let spin = 1600.0 * std::f64::consts::PI / 30.0;
    let chain = twin_modal::Segmented::new(&twin::model::shaft_spec(rig), 21).expect("chain");
    let flexible_roll = rolling_frequency(&chain, ks, spin);
    let off = |w: &Whirl, oracle: f64| (-w.frequency - oracle) / oracle;
    println!(
        "oracles: √(1+β) f_n = {lumped_roll:.3} Hz, the chain's disc mode with K_s = \
         {flexible_roll:.3} Hz; off them: reference {:+.4}, multibody {:+.4}, segmented {:+.4}, \
         at dt/4 {:+.4}",
        off(&reference, lumped_roll),
        off(&multibody, lumped_roll),
        off(&segmented, flexible_roll),
        off(&fine, flexible_roll)
    );

    // The energy balance, within 1 % of the drive work: measured at most 0.062 % (reference),
    // 0.103 % (multibody), 0.21 % (segmented) and 0.018 % (segmented at dt/4).
    for (name, w, bound) in [
        ("reference", &reference, 0.005),
        ("multibody", &multibody, 0.01),
        ("segmented", &segmented, 0.01),
        ("segmented at dt/4", &fine, 0.001),
    ] {
        assert!(
            w.balance.abs() < bound,
            "{name}: the energy balance misses by {:+.5} of the drive work",
            w.balance
        );
    }

    // The lumped pair: measured within 0.51 % (frequency) and 1.73 % (radius).
    let (df, dr) = (
        (multibody.frequency - reference.frequency).abs() / reference.frequency.abs(),
        (multibody.radius - reference.radius).abs() / reference.radius,
    );
    println!("multibody against reference: whirl {df:.4}, radius {dr:.4}");
    rig_tests::figures::figure(
        &format!("heavy_rub.{um:03.0}um.multibody_vs_reference"),
        &format!("heavy rub at {um:.0} µm clearance, 1600 rpm: multibody against reference, relative difference of the backward whirl's frequency and of the mean orbit radius"),
        format!("whirl {df:.2e}, radius {dr:.2e}"),
    );
    assert!(df < 0.01, "whirl frequencies differ by {df}");
    assert!(dr < 0.02, "mean orbit radii differ by {dr}");

    // The flexible shaft falls below its rolling frequency as the lumped rotor falls below its
    // own: measured within 2.06 % of each other (segmented at dt/4 against the reference).
    let across = off(&fine, flexible_roll) - off(&reference, lumped_roll);
    rig_tests::figures::figure(
        &format!("heavy_rub.{um:03.0}um.segmented_vs_lumped"),
        &format!("heavy rub at {um:.0} µm clearance, 1600 rpm: the segmented shaft's backward whirl (dt/4) relative to its rolling frequency (the chain's disc mode with K_s at the disc), less the reference model's relative to √(1 + β) f_n"),
        format!("{across:+.2e}"),
    );
    assert!(
        across.abs() < 0.03,
        "off their rolling frequencies, the segmented shaft and the lumped rotor differ by {across:+.4}"
    );

    // Each whirls just below its rolling frequency, the more so the wider the clearance (the
    // disc slips more): measured −6.4 % … +0.7 % (lumped), −8.5 % … −0.5 % (segmented).
    for (name, w, oracle) in [
        ("reference", &reference, lumped_roll),
        ("multibody", &multibody, lumped_roll),
        ("segmented", &segmented, flexible_roll),
        ("segmented at dt/4", &fine, flexible_roll),
    ] {
        let off = off(w, oracle);
        assert!(
            (-0.1..0.01).contains(&off),
            "{name}: whirl {} Hz is {off:+.4} off its rolling frequency {oracle} Hz",
            w.frequency
        );
    }
}

#[test]
fn heavy_rub_50_um() {
    heavy_rub(50e-6);
}

#[test]
fn heavy_rub_100_um() {
    heavy_rub(100e-6);
}

#[test]
fn heavy_rub_150_um() {
    heavy_rub(150e-6);
}

#[test]
fn heavy_rub_200_um() {
    heavy_rub(200e-6);
}

#[test]
fn heavy_rub_250_um() {
    heavy_rub(250e-6);
}

#[test]
fn heavy_rub_300_um() {
    heavy_rub(300e-6);
}
