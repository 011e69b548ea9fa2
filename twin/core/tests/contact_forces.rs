//! The contact law (`twin::forces::contact_force`) against the geometry's golden vectors, whose
//! forces the generator (`geometry/tests/contact_queries.rs`) wrote out from the law's definition,
//! and the law's properties: no force apart, continuity at onset, dissipative friction bounded
//! by μF_N (Coulomb) and √2 μF_N (the paper's split).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // a test may fail loudly

use geometry::Contact;
use parry3d_f64::math::Vector;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use serde_json::Value;
use twin::forces::contact_force;
use twin::params::{ContactParams, FrictionModel};

const GOLDEN: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../geometry/tests/data/contact_golden.json"
);

fn vec3(v: &Value) -> Vector {
    let a: [f64; 3] = serde_json::from_value(v.clone()).unwrap();
    Vector::new(a[0], a[1], a[2])
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

#[test]
fn golden_presets_are_the_twins() {
    let golden: Value = serde_json::from_str(&std::fs::read_to_string(GOLDEN).unwrap()).unwrap();
    for name in ["bench", "paper"] {
        let p = twin::presets::preset(name).unwrap();
        let d = &golden["presets"][name];
        let pairs = [
            ("shaft_length", p.shaft.length),
            ("shaft_radius", 0.5 * p.shaft.diameter),
            ("disc_radius", p.disc.radius),
            ("disc_thickness", p.disc.thickness),
            ("disc_height", p.disc.height),
            ("casing_clearance", p.casing.clearance),
            ("casing_length", p.casing.length),
            ("rub_screw_height", p.rub_screw.height),
            ("rub_screw_angle", p.rub_screw.angle),
            ("rub_screw_clearance", p.rub_screw.clearance),
            ("rock_side", p.rock.side),
            ("rock_height", p.rock.height),
            ("rock_gap", p.rock.gap),
        ];
        for (key, value) in pairs {
            let g = num(&d[key]);
            assert!(
                (g - value).abs() <= 1e-15 * value.abs(),
                "{name}.{key}: golden {g} twin {value}"
            );
        }
    }
}

#[test]
fn contact_force_matches_the_golden_vectors() {
    let golden: Value = serde_json::from_str(&std::fs::read_to_string(GOLDEN).unwrap()).unwrap();
    let cases = golden["cases"].as_array().unwrap();
    assert!(cases.len() >= 200);
    let (mut checked, mut touching, mut paper) = (0, 0, 0);
    let mut worst = 0.0f64;
    for case in cases {
        let e = &case["expected"];
        if !e["contact"].as_bool().unwrap() {
            continue;
        }
        let id = case["id"].as_str().unwrap();
        let law: ContactParams = serde_json::from_value(case["law"].clone()).unwrap();
        let preload = num(&case["preload"]);
        let c = Contact {
            gap: num(&e["gap"]),
            point: vec3(&e["point"]),
            normal: vec3(&e["normal"]),
            relative_velocity: vec3(&e["relative_velocity"]),
        };
        let f = contact_force(&law, preload, &c);
        let fn_expected = num(&e["normal_force"]);
        let friction = vec3(&e["friction"]);
        // Same formula on the same inputs: only rounding differs (a few ulp of the largest term,
        // K_s·|preload − gap| or the friction's μF_N).
        let scale = 1.0 + fn_expected.abs();
        let tol = 1e-12 * scale;
        let df = (f.normal_force - fn_expected).abs();
        let fr = f.law_friction(&law);
        let dfr = (Vector::new(fr.x, fr.y, fr.z) - friction).length();
        worst = worst.max(df / scale).max(dfr / scale);
        assert!(df <= tol, "{id}: F_N {} vs {fn_expected}", f.normal_force);
        assert!(dfr <= tol, "{id}: friction {fr:?} vs {friction:?}");
        // The normal force's vector and the penetration follow.
        let expected_load = -c.normal * fn_expected;
        let load = Vector::new(f.normal_load.x, f.normal_load.y, f.normal_load.z);
        assert!(
            (load - expected_load).length() <= 2.0 * tol,
            "{id}: normal load {load:?} vs {expected_load:?}"
        );
        assert_eq!(f.penetration, (preload - c.gap).max(0.0), "{id}");
        assert_eq!(f.gap, c.gap);
        assert_eq!(f.in_contact(), fn_expected > 0.0, "{id}");
        checked += 1;
        touching += (fn_expected > 0.0) as usize;
        paper += (law.friction_model == FrictionModel::Paper && fn_expected > 0.0) as usize;
    }
    eprintln!(
        "{checked} contacts checked ({touching} with force, {paper} of them with the paper's \
         friction); worst relative force difference {worst:.1e}"
    );
    assert!(touching >= 50 && paper >= 10);
}

fn config() -> Config {
    Config {
        cases: 512,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(0x00c0_ffee),
        ..Config::default()
    }
}

fn law(stiffness: f64, mu: f64, damping: f64, vs: f64, paper: bool) -> ContactParams {
    ContactParams {
        stiffness,
        friction: mu,
        damping,
        slip_velocity: vs,
        friction_model: if paper {
            FrictionModel::Paper
        } else {
            FrictionModel::Coulomb
        },
    }
}

/// A unit normal: horizontal (the casing and the untilted rub screw) or any direction.
fn normal(horizontal: bool, phi: f64, elevation: f64) -> Vector {
    let el = if horizontal { 0.0 } else { elevation };
    Vector::new(el.cos() * phi.cos(), el.cos() * phi.sin(), el.sin())
}

fn contact(gap: f64, n: Vector, v: [f64; 3]) -> Contact {
    Contact {
        gap,
        point: n * 0.04,
        normal: n,
        relative_velocity: Vector::new(v[0], v[1], v[2]),
    }
}

fn velocity() -> impl Strategy<Value = [f64; 3]> {
    prop_oneof![
        [-10.0..10.0f64, -10.0..10.0f64, -10.0..10.0f64],
        [-1e-3..1e-3f64, -1e-3..1e-3f64, -1e-3..1e-3f64],
    ]
}

proptest! {
    #![proptest_config(config())]

    /// Apart beyond the preload: no force, whatever the velocity.
    #[test]
    fn no_force_beyond_the_preload(
        k in 1e5..1e8f64, mu in 0.0..1.0f64, c in 0.0..500.0f64, vs in 1e-4..1e-2f64,
        paper in any::<bool>(), preload in 0.0..1e-5f64, beyond in 1e-15..1e-2f64,
        phi in 0.0..std::f64::consts::TAU, el in -1.5..1.5f64, v in velocity(),
    ) {
        let law = law(k, mu, c, vs, paper);
        let f = contact_force(&law, preload, &contact(preload + beyond, normal(false, phi, el), v));
        prop_assert_eq!(f.normal_force, 0.0);
        prop_assert_eq!(f.law_friction(&law).norm(), 0.0);
        prop_assert_eq!(f.normal_load.norm(), 0.0);
        prop_assert!(!f.in_contact());
    }

    /// The force grows from zero at onset, with or without contact damping and whatever the
    /// approach speed: |F| ≤ 2(1 + √2 μ) K_s ε at a penetration ε (the damper is capped by the
    /// elastic force).
    #[test]
    fn force_is_continuous_at_onset(
        k in 1e5..1e8f64, mu in 0.0..1.0f64, c in 0.0..500.0f64, vs in 1e-4..1e-2f64,
        paper in any::<bool>(), preload in 0.0..1e-5f64, eps in 1e-15..1e-9f64,
        phi in 0.0..std::f64::consts::TAU, el in -1.5..1.5f64, v in velocity(),
    ) {
        let n = normal(false, phi, el);
        let (bare, rough) = (law(k, mu, 0.0, vs, paper), law(k, mu, c, vs, paper));
        let undamped = contact_force(&bare, preload, &contact(preload - eps, n, v));
        let total = |f: &twin::forces::RubForce, law| (f.normal_load + f.law_friction(law)).norm();
        let bound = (1.0 + 2f64.sqrt() * mu) * k * eps * (1.0 + 1e-12);
        prop_assert!(total(&undamped, &bare) <= bound, "{} > {bound}", total(&undamped, &bare));
        prop_assert!((undamped.normal_force - k * (preload - (preload - eps))).abs() <= 1e-9 * k * eps + 1e-300);
        let damped = contact_force(&rough, preload, &contact(preload - eps, n, v));
        prop_assert!(total(&damped, &rough) <= 2.0 * bound, "{} > {}", total(&damped, &rough), 2.0 * bound);
        prop_assert!(damped.normal_force >= 0.0);
    }

    /// Friction never does positive work: friction · v_rel ≤ 0, for both friction models and any
    /// normal (the paper's axial direction is the shaft axis projected on the tangent plane).
    #[test]
    fn friction_never_does_positive_work(
        k in 1e5..1e8f64, mu in 0.0..1.0f64, c in 0.0..500.0f64, vs in 1e-4..1e-2f64,
        paper in any::<bool>(), pen in 0.0..1e-3f64, horizontal in any::<bool>(),
        phi in 0.0..std::f64::consts::TAU, el in -1.5..1.5f64, v in velocity(),
    ) {
        let n = normal(horizontal, phi, el);
        let law = law(k, mu, c, vs, paper);
        let f = contact_force(&law, 0.0, &contact(-pen, n, v));
        let fr = f.law_friction(&law);
        let fr = Vector::new(fr.x, fr.y, fr.z);
        let vel = Vector::new(v[0], v[1], v[2]);
        let scale = fr.length() * vel.length();
        prop_assert!(fr.dot(vel) <= 1e-12 * scale, "friction {fr:?} · v {vel:?} = {}", fr.dot(vel));
    }

    /// |friction| ≤ μF_N (Coulomb), ≤ √2 μF_N (paper), and reaches μF_N when sliding fast.
    #[test]
    fn friction_is_bounded(
        k in 1e5..1e8f64, mu in 0.0..1.0f64, c in 0.0..500.0f64, vs in 1e-4..1e-2f64,
        paper in any::<bool>(), pen in 0.0..1e-3f64,
        phi in 0.0..std::f64::consts::TAU, el in -1.5..1.5f64, v in velocity(),
    ) {
        let law = law(k, mu, c, vs, paper);
        let f = contact_force(&law, 0.0, &contact(-pen, normal(false, phi, el), v));
        let friction = f.law_friction(&law).norm();
        let limit = if paper { 2f64.sqrt() } else { 1.0 } * mu * f.normal_force;
        prop_assert!(friction <= limit * (1.0 + 1e-12), "{} > {limit}", friction);
        if !paper && f.slip.norm() > 1e3 * vs {
            prop_assert!(friction >= mu * f.normal_force * (1.0 - 1e-6));
        }
    }
}
