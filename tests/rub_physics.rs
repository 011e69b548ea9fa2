//! Rub against physics-notes §3, both dynamics: the rub onset speed and the synchronous full
//! annular rub radius of a Jeffcott rotor in a casing.

use rig_tests::*;
use twin::ModelKind;

const MODELS: [ModelKind; 2] = [ModelKind::Multibody, ModelKind::Reference];
const ZETA: f64 = 0.05;

fn bench_with(casing: &str, r: f64, duration: f64) -> String {
    let base = twin::RigModel::new(twin::presets::bench()).unwrap();
    let rpm = r * base.natural_frequencies().lateral / twin::model::RPM;
    format!(
        "preset = \"bench\"\n[damping]\nlateral_ratio = {ZETA}\n[casing]\n{casing}\n\
         [drive]\nprofile = \"constant\"\nspeed_rpm = {rpm}\n[simulation]\nduration = {duration}\ndt = 1e-4\n"
    )
}

/// Free (contact-less) Jeffcott amplitude at r, in units of ε.
fn jeffcott(r: f64) -> f64 {
    r * r / ((1.0 - r * r).powi(2) + (2.0 * ZETA * r).powi(2)).sqrt()
}

/// Onset: contact starts where ρΩ²/√((1 − Ω²)² + (2ξΩ)²) = 1, ρ = ε/δ. With δ set for onset at
/// r = 0.8, the steady orbit (after e^{−ζω_n t} < 1e-4) stays clear at 0.99 r_on and touches at
/// 1.01 r_on: the onset speed is reproduced within 1 %.
#[test]
fn rub_onset_speed() {
    let eps = twin::RigModel::new(twin::presets::bench())
        .unwrap()
        .mass_eccentricity();
    let r_on = 0.8;
    let delta = eps * jeffcott(r_on);
    for model in MODELS {
        for (r, touches) in [(0.99 * r_on, false), (1.01 * r_on, true)] {
            let (_, out) = run_toml(&bench_with(&format!("clearance = {delta}"), r, 2.0), model);
            let n = out.signals.len();
            let duty = out.signals.casing.normal_force[3 * n / 4..]
                .iter()
                .filter(|f| **f > 0.0)
                .count();
            println!(
                "{model:?}: r = {r:.4} (onset {r_on}): {duty} contact samples in the last 0.5 s"
            );
            assert_eq!(duty > 0, touches, "{model:?} r = {r}");
        }
    }
}

/// Synchronous full annular rub: |1 − Ω² + P + i(2ξΩ + fP)| R = ρΩ², P = β(1 − 1/R), R the orbit
/// radius over δ, β = K_s/k. Soft casing (β = 5) so that R differs clearly from 1; friction f = 0
/// and f = 0.03 (below the backward-whirl threshold 2ξ√(1+β)/β = 0.049). The simulated steady
/// orbit is circular and its radius matches a root within 1 %.
#[test]
fn full_annular_rub_radius() {
    let base = twin::RigModel::new(twin::presets::bench()).unwrap();
    let eps = base.mass_eccentricity();
    let k = base.params().shaft.lateral_stiffness;
    let (beta, rho, omega) = (5.0, 0.5, 1.2);
    let delta = eps / rho;
    for f in [0.0, 0.03] {
        // The roots of g(R) = |…| R − ρΩ² on (1, 10], by bisection between sign changes.
        let g = |r: f64| {
            let p = beta * (1.0 - 1.0 / r);
            ((1.0 - omega * omega + p).powi(2) + (2.0 * ZETA * omega + f * p).powi(2)).sqrt() * r
                - rho * omega * omega
        };
        let mut roots = Vec::new();
        let grid: Vec<f64> = (0..=9000).map(|i| 1.0 + i as f64 * 1e-3).collect();
        for w in grid.windows(2) {
            let (mut a, mut b) = (w[0], w[1]);
            if g(a) * g(b) <= 0.0 {
                for _ in 0..60 {
                    let m = 0.5 * (a + b);
                    if g(a) * g(m) <= 0.0 {
                        b = m
                    } else {
                        a = m
                    }
                }
                roots.push(0.5 * (a + b));
            }
        }
        assert!(!roots.is_empty());
        let casing = format!(
            "clearance = {delta}\n[casing.contact]\nstiffness = {}\nfriction = {f}\n",
            beta * k
        );
        for model in MODELS {
            let (_, out) = run_toml(&bench_with(&casing, omega, 3.0), model);
            let s = &out.signals;
            let n = s.len();
            let radius = s.orbit_radius();
            let tail = &radius[5 * n / 6..];
            let mean = tail.iter().sum::<f64>() / tail.len() as f64;
            let spread = tail.iter().fold(0.0f64, |a, r| a.max((r - mean).abs())) / mean;
            let r_sim = mean / delta;
            let nearest = roots.iter().copied().fold(f64::NAN, |a, r| {
                if a.is_nan() || (r - r_sim).abs() < (a - r_sim).abs() {
                    r
                } else {
                    a
                }
            });
            let err = (r_sim - nearest) / nearest;
            println!("{model:?} f = {f}: R = {r_sim:.5} (roots {roots:.5?}), error {err:+.2e}, orbit spread {spread:.1e}");
            assert!(
                err.abs() < 0.01,
                "{model:?} f = {f}: R = {r_sim}, roots {roots:?}"
            );
            assert!(spread < 0.01, "{model:?}: orbit not circular ({spread})");
            assert!(
                s.casing.normal_force[5 * n / 6..].iter().all(|f| *f > 0.0),
                "contact must be permanent"
            );
        }
    }
}
