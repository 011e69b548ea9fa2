//! Rub against physics-notes §3, both dynamics: the rub onset speed and the synchronous full
//! annular rub radius of a Jeffcott rotor in a casing.

use rig_tests::figures::figure;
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
/// orbit is circular and its radius matches a root (`rub.annular_radius.*`).
#[test]
fn full_annular_rub_radius() {
    let base = twin::RigModel::new(twin::presets::bench()).unwrap();
    let eps = base.mass_eccentricity();
    let k = base.params().shaft.lateral_stiffness;
    let (beta, rho, omega) = (5.0, 0.5, 1.2);
    let delta = eps / rho;
    let mut worst = [0.0f64; 2];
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
        for (m, model) in MODELS.into_iter().enumerate() {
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
            worst[m] = worst[m].max(err.abs());
            println!("{model:?} f = {f}: R = {r_sim:.5} (roots {roots:.5?}), error {err:+.2e}, orbit spread {spread:.1e}");
            // 10× the largest error measured: 2.3e-4 (multibody), 4.2e-9 (reference).
            let tol = match model {
                ModelKind::Reference => 4.2e-8,
                _ => 2.3e-3,
            };
            assert!(
                err.abs() < tol,
                "{model:?} f = {f}: R = {r_sim}, roots {roots:?}, error {err:+.2e} (measured at most 2.3e-4 multibody, 4.2e-9 reference)"
            );
            assert!(spread < 0.01, "{model:?}: orbit not circular ({spread})");
            assert!(
                s.casing.normal_force[5 * n / 6..].iter().all(|f| *f > 0.0),
                "contact must be permanent"
            );
        }
    }
    for (model, worst) in MODELS.into_iter().zip(worst) {
        figure(
            &format!("rub.annular_radius.{}", model.name()),
            &format!(
                "synchronous full annular rub (β = 5, friction 0 and 0.03) against the closed-form orbit radius, {}, largest relative error",
                model.name()
            ),
            format!("{worst:.1e}"),
        );
    }
}

/// (x ẏ − y ẋ) averaged over the last quarter: > 0 forward whirl, < 0 backward.
fn whirl(out: &twin::sim::RunOutput) -> f64 {
    let s = &out.signals;
    let n = s.len();
    (3 * n / 4..n)
        .map(|i| s.x[i] * s.vy[i] - s.y[i] * s.vx[i])
        .sum::<f64>()
        / (n / 4) as f64
}

/// Dry-friction backward whirl (massless stator, friction against the sliding velocity at the
/// contact point): sustained when f > 2ξ√(1 + β)/β, here 0.028 with β = 5. Started in contact and
/// whirling backward at the slipping-whirl speed λω_n, λ = (ξ + √(ξ² + f²))/f, with no imbalance:
/// at f = 0.1 the rotor keeps rubbing and whirls backward against its spin; at f = 0.01 it leaves
/// the casing and the whirl dies out.
#[test]
fn dry_friction_backward_whirl_threshold() {
    let base = twin::RigModel::new(twin::presets::bench()).unwrap();
    let k = base.params().shaft.lateral_stiffness;
    let xi = base.params().damping.lateral_ratio;
    let beta: f64 = 5.0;
    let threshold = 2.0 * xi * (1.0 + beta).sqrt() / beta;
    let delta = 1e-4;
    let m = base.params().disc.mass;
    let omega_n = (k / m).sqrt();
    for (f, sustained) in [(3.5 * threshold, true), (0.35 * threshold, false)] {
        let lambda = (xi + (xi * xi + f * f).sqrt()) / f;
        let x0 = 1.2 * delta;
        let text = format!(
            "preset = \"bench\"\n[imbalance]\nmass = 0.0\n[casing]\nclearance = {delta}\n\
             [casing.contact]\nstiffness = {}\nfriction = {f}\n[rub_screw]\nclearance = 0.01\n\
             [drive]\nprofile = \"constant\"\nspeed_rpm = 1600.0\n[simulation]\nduration = 1.0\n\
             [simulation.initial]\nx = {x0}\nvy = {}\n",
            beta * k,
            -lambda * omega_n * x0
        );
        for model in MODELS {
            let (_, out) = run_toml(&text, model);
            let n = out.signals.len();
            let late_contact = out.signals.casing.normal_force[3 * n / 4..]
                .iter()
                .filter(|v| **v > 0.0)
                .count() as f64
                / (n - 3 * n / 4) as f64;
            let w = whirl(&out);
            println!(
                "{model:?} f = {f:.4} (threshold {threshold:.4}): contact {:.1} % of the last 0.25 s, whirl {w:+.3e} m²/s",
                100.0 * late_contact
            );
            if sustained {
                assert!(
                    late_contact > 0.9 && w < 0.0,
                    "{model:?}: backward whirl must be sustained"
                );
            } else {
                assert!(
                    late_contact == 0.0,
                    "{model:?}: the rotor must leave the casing"
                );
            }
        }
    }
}

/// Stable at the paper's K_s = 6.9e7 N/m with the default step dt = 1e-4 s (ω·dt = 0.2 for the
/// contact): Table 1's rig at 1600 rpm rubs its 20 µm casing (its free 1X orbit would be 28 µm).
/// With μ = 0.2 far above its backward-whirl threshold 2ξ√(1 + β)/β = 0.006 (β = 94) it falls into
/// dry-friction backward whirl, which grows until it also strikes the rub screw. That is the
/// model's physics, not the integrator's: both dynamics finish (no divergence) and agree on the
/// contact duty (within 0.01) and the largest orbit (within 15 %), and the whirl is backward.
#[test]
fn stable_at_the_papers_casing_stiffness() {
    // Table 1's axial force (Pf = 50 kN, ±59 % of K0 at the spin frequency) is off to isolate the
    // contact.
    let text =
        "preset = \"paper\"\n[axial_load]\namplitude = 0.0\n[drive]\nprofile = \"constant\"\n\
                speed_rpm = 1600.0\n[simulation]\nduration = 1.0\ndt = 1e-4\n";
    let mut figures = Vec::new();
    for model in MODELS {
        let (spec, out) = run_toml(text, model);
        let delta = spec.rig().params().casing.clearance;
        let r_max = out
            .signals
            .orbit_radius()
            .iter()
            .fold(0.0f64, |a, r| a.max(*r));
        let duty = out.signals.casing.contact_fraction();
        let w = whirl(&out);
        println!(
            "{model:?}: max orbit {r_max:.3e} m (δ = {delta:.1e} m), casing contact duty {duty:.4}, whirl {w:+.3e} m²/s"
        );
        assert!(duty > 0.05 && w < 0.0, "{model:?}");
        figures.push((r_max, duty));
    }
    let ((r0, d0), (r1, d1)) = (figures[0], figures[1]);
    assert!((d0 - d1).abs() < 0.01, "duties {d0} vs {d1}");
    assert!((r0 - r1).abs() / r1 < 0.15, "orbits {r0} vs {r1}");
}

/// A casing ring prestressed all around (Table 1's δ_ax = 60 µm above its δ = 20 µm: eq 11's third
/// case) holds the disc from both sides while the offset stays below the 40 µm interference: the
/// lateral stiffness is K0 + 2K_s, and a small free vibration (10 µm, frictionless, undamped)
/// rings at √((K0 + 2K_s)/m) within 0.5 % in both models — where eq 9 as printed is singular.
#[test]
fn prestressed_ring_stiffens_both_sides() {
    let text = "preset = \"paper\"\n[imbalance]\nmass = 0.0\n[damping]\nlateral_ratio = 0.0\n\
                lateral_coefficient = 0.0\n[axial_load]\nmean = 0.0\namplitude = 0.0\n\
                [casing]\nclearance = 2e-5\npreload = 6e-5\n[casing.contact]\nfriction = 0.0\n\
                [drive]\nprofile = \"constant\"\nspeed_rpm = 0.0\n\
                [simulation]\nduration = 0.05\ndt = 5e-5\nsample_dt = 5e-5\n[simulation.initial]\nx = 1e-5\n";
    for model in MODELS {
        let (spec, out) = run_toml(text, model);
        let p = spec.rig().params();
        let k = p.shaft.lateral_stiffness + 2.0 * p.casing.contact.stiffness;
        let expected = (k / spec.rig().lateral_mass()).sqrt() / (2.0 * std::f64::consts::PI);
        let f = zero_crossing_frequency(&out.signals.time, &out.signals.x, 0.0);
        let both = out.signals.casing.normal_force.iter().all(|&n| n > 0.0);
        println!(
            "{model:?}: {f:.3} Hz (K0 + 2K_s: {expected:.3} Hz); in contact throughout: {both}"
        );
        assert!((f / expected - 1.0).abs() < 5e-3, "{model:?}");
        assert!(both);
    }
}

/// A rub screw turned in past the shaft's surface (clearance c < 0, held by its preload δ_ax ≥ −c)
/// presses the shaft aside at rest. With the screw along +x the interference at rest is
/// p0 = δ_ax − c and the shaft settles where its spring balances the contact, mapped to the disc
/// coordinate by the lumped shape s at the screw: K0 X = −s K_s (p0 + s X), so
/// X = −s K_s p0 / (K0 + s² K_s). Damped (ζ = 0.2, friction off, no spin), after 0.6 s the
/// transient is below e^{−15}: both dynamics settle on the closed form within 1e-6.
#[test]
fn turned_in_rub_screw_presses_the_shaft_to_its_static_equilibrium() {
    let (c, preload) = (-1.0e-4, 1.0e-4);
    let text = format!(
        "preset = \"bench\"\n[imbalance]\nmass = 0.0\n[damping]\nlateral_ratio = 0.2\n\
         [rub_screw]\nclearance = {c}\npreload = {preload}\n[rub_screw.contact]\nfriction = 0.0\n\
         [drive]\nprofile = \"constant\"\nspeed_rpm = 0.0\n\
         [simulation]\nduration = 0.6\ndt = 2e-5\nsample_dt = 1e-4\n"
    );
    for model in MODELS {
        let (spec, out) = run_toml(&text, model);
        let p = spec.rig().params();
        let s = spec.rig().rub_screw_shape();
        let (k0, ks) = (p.shaft.lateral_stiffness, p.rub_screw.contact.stiffness);
        let expected = -s * ks * (preload - c) / (k0 + s * s * ks);
        let n = out.signals.len();
        let (x, y) = (out.signals.x[n - 1], out.signals.y[n - 1]);
        let force = out.signals.rub_screw.normal_force[n - 1];
        println!(
            "{model:?}: X = {x:.9e} m (closed form {expected:.9e}), Y = {y:.1e} m, screw F_N = {force:.4} N \
             (K_s(p0 + sX) = {:.4} N)",
            ks * (preload - c + s * expected)
        );
        assert!((x / expected - 1.0).abs() < 1e-6, "{model:?}");
        assert!(y.abs() < 1e-12 * expected.abs().max(1.0));
        // F_N = K_s(p0 + sX) is a small difference of large terms: its tolerance is the one on
        // X carried through, s K_s · 1e-6 |X|.
        let f_expected = ks * (preload - c + s * expected);
        assert!((force - f_expected).abs() < s * ks * 1e-6 * expected.abs());
    }
}

/// A disc thrown past a (deliberately soft) casing reaches the tank's wall: the run stops there
/// with a clear error naming the wall, in both dynamics, and keeps its signals up to then. The
/// rectangular bench tank's nearest wall (y = ±0.125 m) is 0.0875 m from the rim at rest; the
/// disc starts at 20 m/s along y, so the free orbit (20/ω_n ≈ 0.13 m) would carry it past.
#[test]
fn disc_striking_the_tank_wall_stops_the_run() {
    let text = "preset = \"bench\"\n[tank]\nheight = 0.5\n[casing]\nclearance = 0.05\n\
                [casing.contact]\nstiffness = 1.0\n[drive]\nprofile = \"constant\"\nspeed_rpm = 0.0\n\
                [simulation]\nduration = 0.05\ndt = 1e-5\nsample_dt = 1e-5\nmax_displacement = 1.0\n\
                [simulation.initial]\nvy = 20.0\n";
    for model in MODELS {
        let scenario = twin::Scenario::from_toml(text, "tank wall", "test").unwrap();
        let spec = twin::RunSpec::new(&scenario, Some(model)).unwrap();
        let out = twin::sim::run(&spec, &mut |_| {}).unwrap();
        let e = out.failure.as_ref().map(|e| e.report()).unwrap_or_default();
        let n = out.signals.len();
        let y = out.signals.y[n - 1];
        println!(
            "{model:?}: stopped at t = {:.5} s, Y = {y:.5} m: {e}",
            out.signals.time[n - 1]
        );
        assert!(e.contains("tank wall"), "{model:?}: {e}");
        // The rim (R_d = 37.5 mm) is at the wall, to within one sample's travel (20 m/s · 1e-5 s).
        assert!((y + 0.0375 - 0.125).abs() < 2e-4, "{model:?}: {y}");
    }
}
