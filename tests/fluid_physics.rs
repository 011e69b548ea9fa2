//! The liquid against closed forms, both dynamics: the wet/dry natural-frequency ratio
//! √((M + m_u)/(M + m_u + m_a)), the fluid's lowering of the first critical speed and of the
//! resonant 1X amplitude, and the energy balance of time-domain sloshing.

use rig_tests::figures::figure;
use rig_tests::*;
use twin::ModelKind;

const MODELS: [ModelKind; 2] = [ModelKind::Multibody, ModelKind::Reference];

/// The bench with its tank deepened (0.5 m) and filled to 0.35 m, so that the disc is submerged.
const BENCH_WET: &str =
    "[tank]\nheight = 0.5\n[fluid]\nmedium = \"water\"\nmodel = \"confined\"\nlevel = 0.35\n";

fn rig(text: &str) -> twin::RigModel {
    let s = twin::Scenario::from_toml(text, "t.toml", "t").unwrap();
    twin::RunSpec::new(&s, None).unwrap().rig().clone()
}

/// Free lateral vibration (no imbalance, no damping, motor at rest) in air and in water: the
/// frequency ratio equals √(m/(m + m_a)) in both models (`fluid.wet_to_dry.*`), for the paper's eq 39
/// added mass (12.54 kg on 17.1 kg) and for the bench's submerged disc (strip theory, Fritz).
#[test]
fn wet_to_dry_frequency_ratio() {
    let mut worst = [0.0f64; 2];
    for (preset, wet) in [
        ("paper", "[fluid]\nmedium = \"water\"\n"),
        ("bench", BENCH_WET),
    ] {
        let base = format!(
            "preset = \"{preset}\"\n[imbalance]\nmass = 0.0\n[damping]\nlateral_ratio = 0.0\n\
             lateral_coefficient = 0.0\n[axial_load]\nmean = 0.0\namplitude = 0.0\n\
             [drive]\nprofile = \"constant\"\nspeed_rpm = 0.0\n\
             [simulation]\nduration = 0.5\ndt = 2e-5\nsample_dt = 2e-5\n[simulation.initial]\nx = 1e-5\n"
        );
        let dry_rig = rig(&base);
        let wet_text = format!("{base}{wet}");
        let wet_rig = rig(&wet_text);
        let m = dry_rig.moving_mass();
        let m_a = wet_rig.lateral_added_mass();
        let expected = (m / (m + m_a)).sqrt();
        for (m, model) in MODELS.into_iter().enumerate() {
            let f = |text: &str| {
                let (_, out) = run_toml(text, model);
                zero_crossing_frequency(&out.signals.time, &out.signals.x, 0.0)
            };
            let (f_dry, f_wet) = (f(&base), f(&wet_text));
            let ratio = f_wet / f_dry;
            println!(
                "{preset} {model:?}: m_a = {m_a:.5} kg, f dry {f_dry:.4} Hz, wet {f_wet:.4} Hz, ratio {ratio:.6} (expected {expected:.6})"
            );
            assert!(m_a > 0.0);
            // 10× the largest error measured: 3.1e-7 (multibody), 2.5e-10 (reference).
            let tol = match model {
                ModelKind::Reference => 2.5e-9,
                _ => 3.1e-6,
            };
            let err = (ratio / expected - 1.0).abs();
            assert!(
                err < tol,
                "{preset} {model:?}: ratio off by {err:.2e} (measured at most 3.1e-7 multibody, 2.5e-10 reference)"
            );
            worst[m] = worst[m].max(err);
        }
    }
    for (model, worst) in MODELS.into_iter().zip(worst) {
        figure(
            &format!("fluid.wet_to_dry.{}", model.name()),
            &format!(
                "free lateral vibration in water over air against √(m/(m + m_a)) (paper eq 39, bench strip theory), {}, largest relative error",
                model.name()
            ),
            format!("{worst:.1e}"),
        );
    }
}

/// Steady 1X response of the bench at its first critical speed, in air and with the disc
/// submerged: the critical speed drops to √(m/(m + m_a)) of the dry one, and the resonant
/// amplitude m_u e ω_n/c (the lateral damper c keeps its coefficient) drops by the same factor;
/// both within 1 %. A slow run-up in water peaks at the wet critical speed within 1 %.
#[test]
fn fluid_lowers_the_critical_speed_and_the_resonant_amplitude() {
    let dry_rig = rig("preset = \"bench\"\n");
    let wet_rig = rig(&format!("preset = \"bench\"\n{BENCH_WET}"));
    let (wn_dry, wn_wet) = (
        dry_rig.natural_frequencies().lateral,
        wet_rig.natural_frequencies().lateral,
    );
    let m = dry_rig.moving_mass();
    let factor = (m / (m + wet_rig.lateral_added_mass())).sqrt();
    assert!((wn_wet / wn_dry / factor - 1.0).abs() < 1e-12);
    for model in MODELS {
        let steady = |extra: &str, wn: f64| {
            let text = format!(
                "preset = \"bench\"\n{extra}[drive]\nprofile = \"constant\"\nspeed_rpm = {}\n\
                 [simulation]\nduration = 4.0\ndt = 1e-4\nsample_dt = 2e-4\n",
                wn / twin::model::RPM
            );
            let (_, out) = run_toml(&text, model);
            let n = out.signals.len();
            synchronous_amplitude(&out, 3 * n / 4..n).0
        };
        let (a_dry, a_wet) = (steady("", wn_dry), steady(BENCH_WET, wn_wet));
        let c = dry_rig.lateral_damping();
        let p = dry_rig.params();
        let predicted = |wn: f64| p.imbalance.mass * p.imbalance.radius * wn / c;
        println!(
            "{model:?}: critical {:.3} → {:.3} rpm; resonant 1X {a_dry:.4e} → {a_wet:.4e} m \
             (predicted {:.4e} → {:.4e}), ratio {:.5} (predicted {factor:.5})",
            wn_dry / twin::model::RPM,
            wn_wet / twin::model::RPM,
            predicted(wn_dry),
            predicted(wn_wet),
            a_wet / a_dry
        );
        assert!(
            (a_dry / predicted(wn_dry) - 1.0).abs() < 0.01,
            "{model:?} dry"
        );
        assert!(
            (a_wet / predicted(wn_wet) - 1.0).abs() < 0.01,
            "{model:?} wet"
        );
        assert!(
            (a_wet / a_dry / factor - 1.0).abs() < 0.01,
            "{model:?} ratio"
        );
    }
    // Run-up in water through the wet critical (0.9 → 1.1 ω_wet in 30 s): the peak within 1 %.
    let text = format!(
        "preset = \"bench\"\n{BENCH_WET}[drive]\nprofile = \"ramp\"\nfrom_rpm = {}\nto_rpm = {}\n\
         start = 0.0\nend = 30.0\n[simulation]\nduration = 30.0\ndt = 1e-4\nsample_dt = 2e-4\n",
        0.9 * wn_wet / twin::model::RPM,
        1.1 * wn_wet / twin::model::RPM
    );
    let (_, out) = run_toml(&text, ModelKind::Reference);
    let s = &out.signals;
    let (win, hop) = (1250, 250);
    let mut best = (0.0, 0.0);
    let mut k = 10_000;
    while k + win <= s.len() {
        let amp = synchronous_amplitude(&out, k..k + win).0;
        if amp > best.1 {
            best = (s.phi_rate[k..k + win].iter().sum::<f64>() / win as f64, amp);
        }
        k += hop;
    }
    println!("run-up in water: 1X peak at {:.4} ω_wet", best.0 / wn_wet);
    assert!((best.0 / wn_wet - 1.0).abs() < 0.01);
}

/// Time-domain sloshing (the paper's tank, 3 modes, eq 28) exchanges energy with the rig and
/// creates none. The shaft's lateral stiffness is lowered to 900 N/m so that the rig's lateral mode
/// (with the rigid liquid fraction m_0 on it) sits near the first sloshing mode (6.01 rad/s) and the
/// two swap energy; with damping, imbalance and the axial load off and the motor free, the total
/// energy (rig + the modes' kinetic and spring energy) stays within 1e-6 of the vibration energy
/// in the reference model (rtol 1e-10) and within 1e-3 in the multibody (symplectic Euler:
/// bounded, O(ω dt)), while the disc's own lateral energy swings by more than half.
#[test]
fn sloshing_exchanges_energy_and_creates_none() {
    let text = "preset = \"paper\"\n[shaft]\nlateral_stiffness = 900.0\n[imbalance]\nmass = 0.0\n\
                [damping]\nlateral_ratio = 0.0\nlateral_coefficient = 0.0\naxial_ratio = 0.0\n\
                torsional_ratio = 0.0\ntorsional_coefficient = 0.0\n\
                [axial_load]\nmean = 0.0\namplitude = 0.0\n\
                [fluid]\nmedium = \"water\"\nmodel = \"sloshing\"\nmodes = 3\n\
                [drive]\nprofile = \"free\"\nspeed_rpm = 0.0\n\
                [simulation]\nduration = 8.0\ndt = 1e-4\nsample_dt = 2e-4\nrtol = 1e-10\n\
                [simulation.initial]\nx = 1e-5\n";
    for model in MODELS {
        let (spec, out) = run_toml(text, model);
        let s = &out.signals;
        let k = spec.rig().lateral_stiffness(0.0);
        let mx = spec.rig().lateral_mass();
        let vibration = 0.5 * k * s.x[0].powi(2);
        let e0 = s.energy[0];
        let drift = s.energy.iter().fold(0.0f64, |m, e| m.max((e - e0).abs())) / vibration;
        let disc: Vec<f64> = (0..s.len())
            .map(|i| {
                0.5 * mx * (s.vx[i].powi(2) + s.vy[i].powi(2))
                    + 0.5 * k * (s.x[i].powi(2) + s.y[i].powi(2))
            })
            .collect();
        let lo = disc.iter().fold(f64::MAX, |a, &e| a.min(e));
        let modes = s.slosh.len() / 2;
        let q_max = s.slosh[0].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        println!(
            "{model:?}: {modes} modes, m_0 = {:.4} kg; energy drift {drift:.2e} of the vibration energy \
             {vibration:.4e} J; the disc's lateral energy falls to {:.3} of it; |q_1| ≤ {q_max:.3e} m",
            spec.rig().lateral_added_mass(),
            lo / vibration
        );
        assert_eq!(modes, 3);
        let tol = match model {
            ModelKind::Reference => 1e-6,
            ModelKind::Multibody | ModelKind::Segmented => 1e-3,
        };
        assert!(drift < tol, "{model:?}: drift {drift}");
        assert!(lo < 0.5 * vibration, "{model:?}: no exchange");
        figure(
            &format!("fluid.sloshing_energy.{}", model.name()),
            &format!(
                "three sloshing modes (eq 28) swapping energy with the rig, nothing damped: largest change of the total energy over the vibration energy, {}",
                model.name()
            ),
            format!("{drift:.1e}"),
        );
    }
}
