//! Heavy rub at the bench's own contact law (K_s = 2e7 N/m, μ = 0.2, v_s = 1 mm/s) at a constant
//! 1600 rpm with its imbalance, 1 s, dt = 1.25e-5 s, casing clearances 50–300 µm, in the three
//! dynamics: the reference model (adaptive, friction explicit), the lumped multibody and the
//! segmented shaft (both fixed-step, friction resolved at velocity level, `forces::slip_friction`).
//!
//! The disc falls into a dry-friction backward whirl. The lumped models whirl near √(1 + β) f_n
//! (β = K_s/K0 ≈ 740: f_n = 22.2 Hz, 605 Hz) with the disc rolling on the bore about 1.7 mm deep
//! in it (K_s is soft for this whirl: 60 kN). The segmented shaft whirls higher (470–800 Hz) with
//! a smaller orbit: at these frequencies, above its second bending mode (408 Hz), the flexible
//! shaft is no longer the lumped rotor's single mode (its disc rocks, its mass participates
//! differently), so the lumped and flexible models are not expected to agree on this whirl.
//! Before the velocity-level friction the segmented run diverged (the regularised friction's
//! viscous slope μF_N/v_s, 1.2e7 N s/m, taken explicitly on the disc).

use rig_tests::*;
use twin::sim::RunOutput;
use twin::ModelKind;

fn scenario(clearance: f64, model: &str) -> String {
    format!(
        "preset = \"bench\"\n[casing]\nclearance = {clearance}\n\
         [drive]\nprofile = \"constant\"\nspeed_rpm = 1600.0\n\
         [simulation]\nmodel = \"{model}\"\nduration = 1.0\ndt = 1.25e-5\nsample_dt = 1e-4\n"
    )
}

/// The whirl over the last half of a run: frequency from the zero crossings of X, signed by the
/// direction of the orbit's angular momentum (negative: backward) \[Hz\], and the mean orbit
/// radius \[m\].
fn whirl(out: &RunOutput) -> (f64, f64) {
    let s = &out.signals;
    let n = s.len();
    let r = n / 2..n;
    let f = zero_crossing_frequency(&s.time[r.clone()], &s.x[r.clone()], 0.0);
    let h: f64 = r.clone().map(|i| s.x[i] * s.vy[i] - s.y[i] * s.vx[i]).sum();
    let radius = r.clone().map(|i| s.x[i].hypot(s.y[i])).sum::<f64>() / r.len() as f64;
    (f * h.signum(), radius)
}

fn max_radius(out: &RunOutput) -> f64 {
    let s = &out.signals;
    s.x.iter()
        .zip(&s.y)
        .map(|(x, y)| x.hypot(*y))
        .fold(0.0, f64::max)
}

/// Every dynamics completes a bounded run. The lumped ones whirl backward, with an energy balance
/// (drive work − dissipation − stored change) that closes within 1 % of the drive work; they agree
/// with each other (measured: frequency within 1.31 %, mean radius within 3.8 %, both at 50 µm)
/// and whirl within 7 % below √(1 + β) f_n (measured −6.4 % at 300 µm, +0.2 % at 50 µm). The
/// segmented shaft whirls backward at all six clearances (425–796 Hz, 0.59–0.94 mm mean orbit):
/// its disc rocks against the casing's corners (tilts to 0.05 rad at 200 rad/s, measured), which
/// the lumped models cannot; the whirl is chaotic and its figures depend on the step.
fn heavy_rub(clearance: f64) {
    let mut lumped = Vec::new();
    for (name, kind) in [
        ("reference", ModelKind::Reference),
        ("multibody", ModelKind::Multibody),
        ("segmented", ModelKind::Segmented),
    ] {
        let (spec, out) = run_toml(&scenario(clearance, name), kind);
        let (f, r) = whirl(&out);
        let r_max = max_radius(&out);
        let rig = &spec.rig();
        let beta = rig.params().casing.contact.stiffness / rig.params().shaft.lateral_stiffness;
        let f_roll =
            (1.0 + beta).sqrt() * rig.natural_frequencies().lateral / (2.0 * std::f64::consts::PI);
        let f_n = out
            .signals
            .casing
            .normal_force
            .iter()
            .fold(0.0f64, |a, &b| a.max(b));
        let (drive, dissipated) = out.signals.work();
        let e = &out.signals.energy;
        let stored = e[e.len() - 1] - e[0];
        let residual = (drive - dissipated - stored) / drive;
        println!(
            "δ = {:.0} µm {name:>9}: whirl {f:9.3} Hz (√(1+β) f_n = {f_roll:.3} Hz), mean radius \
             {:.4} mm, max {:.4} mm, max F_N {f_n:.0} N; drive work {drive:.1} J, dissipated \
             {dissipated:.1} J, stored {stored:.2} J: balance {residual:+.5} of the drive work",
            clearance * 1e6,
            r * 1e3,
            r_max * 1e3
        );
        // Completed (run_toml panics on a failure) and bounded: measured at most 4.03 mm.
        assert!(r_max < 5e-3, "{name}: orbit {r_max} m");
        if kind != ModelKind::Segmented {
            assert!(f < 0.0, "{name}: the whirl is not backward ({f} Hz)");
            // Measured: at most 0.09 % (reference), 0.33 % (multibody). The segmented shaft's
            // balance does not close yet (−5.2 % to +12.2 %): printed, not asserted.
            assert!(
                residual.abs() < 0.01,
                "{name}: the energy balance misses by {residual:+.5} of the drive work"
            );
            let off = (-f - f_roll) / f_roll;
            assert!(
                (-0.07..0.01).contains(&off),
                "{name}: whirl {f} Hz is {off:+.4} off √(1+β) f_n"
            );
            lumped.push((f, r));
        }
    }
    let ((f_ref, r_ref), (f_mb, r_mb)) = (lumped[0], lumped[1]);
    let (df, dr) = (
        (f_mb - f_ref).abs() / f_ref.abs(),
        (r_mb - r_ref).abs() / r_ref,
    );
    println!("multibody against reference: whirl {df:.4}, radius {dr:.4}");
    let um = clearance * 1e6;
    rig_tests::figures::figure(
        &format!("heavy_rub.{um:03.0}um.multibody_vs_reference"),
        &format!("heavy rub at {um:.0} µm clearance, 1600 rpm: multibody against reference, relative difference of the backward whirl's frequency and of the mean orbit radius"),
        format!("whirl {df:.2e}, radius {dr:.2e}"),
    );
    assert!(df < 0.015, "whirl frequencies differ by {df}");
    assert!(dr < 0.05, "mean orbit radii differ by {dr}");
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
