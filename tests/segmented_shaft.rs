//! The segmented shaft in the time domain (`simulation.model = "segmented"`) against independent
//! models: the modal analysis of the same chain and the Timoshenko FE beam (`twin_modal`),
//! the lumped rig, and beam statics.

use rig_tests::figures::figure;
use rig_tests::*;
use std::f64::consts::PI;
use std::sync::OnceLock;
use twin::ModelKind;
use twin_modal::{modes, FeBeam, Segmented, DEFAULT_SEGMENTS};

/// Hann-windowed DTFT magnitude of `v` (sampled at `dt`) at `f` \[Hz\], by direct summation.
fn dtft(v: &[f64], dt: f64, f: f64) -> f64 {
    let n = v.len();
    let mean = v.iter().sum::<f64>() / n as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (k, x) in v.iter().enumerate() {
        let w = 0.5 - 0.5 * (2.0 * PI * k as f64 / (n - 1) as f64).cos();
        let (s, c) = (2.0 * PI * f * k as f64 * dt).sin_cos();
        re += w * (x - mean) * c;
        im -= w * (x - mean) * s;
    }
    re.hypot(im)
}

/// The peak of the windowed spectrum within `band` \[Hz\]: a 400-point scan, then golden-section
/// refinement to 1e-4 Hz.
fn peak(v: &[f64], dt: f64, band: (f64, f64)) -> f64 {
    let (lo, hi) = band;
    let step = (hi - lo) / 400.0;
    let mut best = (lo, 0.0);
    for i in 0..=400 {
        let f = lo + i as f64 * step;
        let a = dtft(v, dt, f);
        if a > best.1 {
            best = (f, a);
        }
    }
    let (mut a, mut b) = (best.0 - step, best.0 + step);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    while b - a > 1e-4 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if dtft(v, dt, c) > dtft(v, dt, d) {
            b = d;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}

/// The first three frequencies at rest \[Hz\] (each a degenerate x/y pair) of a linear rotor.
fn rest_frequencies(rotor: &dyn twin_modal::LinearRotor) -> [f64; 3] {
    let m = modes(rotor, 0.0).unwrap();
    [0, 1, 2].map(|i| 0.5 * (m[2 * i].frequency_hz + m[2 * i + 1].frequency_hz))
}

/// The hammer-tap run of the bench's segmented shaft (see `hammer_tap_spectrum_shows_the_modal_frequencies`),
/// run once for the tests that read it.
fn tap_run() -> &'static (twin::RunSpec, twin::sim::RunOutput) {
    static RUN: OnceLock<(twin::RunSpec, twin::sim::RunOutput)> = OnceLock::new();
    RUN.get_or_init(|| {
        let text = "preset = \"bench\"\n[imbalance]\nmass = 0.0\n[damping]\nlateral_ratio = 0.0\n\
                    [casing]\nclearance = 0.03\n[rub_screw]\nclearance = 0.02\n\
                    [hammer]\nstation = \"rub_screw\"\nimpulse = 0.002\n\
                    [drive]\nprofile = \"constant\"\nspeed_rpm = 0.0\n\
                    [simulation]\nmodel = \"segmented\"\nduration = 0.5\ndt = 1.25e-5\nsample_dt = 1e-4\n";
        run_toml(text, ModelKind::Segmented)
    })
}

/// A hammer tap at the rub screw's station (240 mm: off the midspan, so that the disc-rocking
/// mode, antisymmetric, is excited too) on the bench's segmented shaft at rest, undamped, the
/// casing and the screw out of reach; 0.5 s sampled at 10 kHz. The node at a quarter of the span
/// moves in all three modes. The peaks of its spectrum sit on the modal analysis of the same chain
/// within 0.2 % (the shaft hangs from the motor: its weight's tension stiffens the first mode by
/// about 0.1 %, which the linear chain leaves out; the bottom bearing's 5e7 N/m is in all three)
/// and on the Timoshenko FE reference within 1 % (measured 6.0e-3, the chain's own error on
/// the third mode at N = 21).
#[test]
fn hammer_tap_spectrum_shows_the_modal_frequencies() {
    let (spec, out) = tap_run();
    let nodes = &out.signals.shaft_nodes;
    assert_eq!(nodes.len(), out.signals.len());
    assert_eq!(nodes[0].len(), DEFAULT_SEGMENTS + 1);
    let quarter = DEFAULT_SEGMENTS / 4;
    let x: Vec<f64> = nodes.iter().map(|n| n[quarter][0]).collect();
    let shaft = twin::model::shaft_spec(spec.rig());
    let chain = rest_frequencies(&Segmented::new(&shaft, DEFAULT_SEGMENTS).unwrap());
    let fe = rest_frequencies(&FeBeam::new(&shaft, 32).unwrap());
    let (mut worst_chain, mut worst_fe) = (0.0f64, 0.0f64);
    for i in 0..3 {
        let f = peak(&x, 1e-4, (0.9 * chain[i], 1.1 * chain[i]));
        let (to_chain, to_fe) = (f / chain[i] - 1.0, f / fe[i] - 1.0);
        println!(
            "mode {}: tap {f:.3} Hz, chain N = {DEFAULT_SEGMENTS} {:.3} Hz ({:+.3} %), FE {:.3} Hz ({:+.3} %)",
            i + 1,
            chain[i],
            100.0 * to_chain,
            fe[i],
            100.0 * to_fe
        );
        assert!(to_chain.abs() < 2e-3, "mode {}", i + 1);
        assert!(to_fe.abs() < 1e-2, "mode {}", i + 1);
        worst_chain = worst_chain.max(to_chain.abs());
        worst_fe = worst_fe.max(to_fe.abs());
    }
    figure(
        "segmented.tap.modal_chain",
        "segmented shaft, hammer tap: the first three bending peaks against the modal analysis of the same chain, largest relative error",
        format!("{worst_chain:.1e}"),
    );
    figure(
        "segmented.tap.fe_beam",
        "segmented shaft, hammer tap: the first three bending peaks against the Timoshenko FE beam (32 elements), largest relative error",
        format!("{worst_fe:.1e}"),
    );
    println!(
        "{} steps in {:.2} s wall: {:.1} µs per step, real-time factor {:.3}",
        out.steps,
        out.wall_s,
        1e6 * out.wall_s / out.steps as f64,
        out.real_time_factor()
    );
}

/// A top bearing (`shaft.top_bearing_stiffness`, the top joint's lateral spring) that differs
/// along x and y: the tap (at 0.7 rad, both planes) rings each plane at the modal analysis of the
/// same chain on the same bearings, in both solvers. Soft (2e5 N/m in x, 6e5 N/m in y, against the
/// shaft's 2.7e4 N/m at the disc): mode 1 moves by −1.76 % (x) and −0.59 % (y) from the pinned
/// top's 22.198 Hz, mode 3 by −18.5 % and −6.4 %. Measured: within 0.12 % of the chain (the weight's
/// tension, as for the pinned top), the two solvers within 1.4e-7 of each other.
#[test]
fn a_top_bearing_rings_at_the_modal_frequencies_of_its_chain() {
    let text = "preset = \"bench\"\n[imbalance]\nmass = 0.0\n[damping]\nlateral_ratio = 0.0\n\
                [shaft]\ntop_bearing_stiffness = 2e5\ntop_bearing_stiffness_y = 6e5\n\
                [casing]\nclearance = 0.03\n[rub_screw]\nclearance = 0.02\n\
                [hammer]\nstation = \"rub_screw\"\nimpulse = 0.002\nangle = 0.7\n\
                [drive]\nprofile = \"constant\"\nspeed_rpm = 0.0\n\
                [simulation]\nmodel = \"segmented\"\nduration = 0.5\ndt = 1.25e-5\nsample_dt = 1e-4\n";
    let mut worst = 0.0f64;
    let mut peaks = Vec::new();
    for solver in ["articulated", "rapier"] {
        let text = format!("{text}segmented_solver = \"{solver}\"\n");
        let (spec, out) = run_toml(&text, ModelKind::Segmented);
        let shaft = twin::model::shaft_spec(spec.rig());
        let chain = modes(&Segmented::new(&shaft, DEFAULT_SEGMENTS).unwrap(), 0.0).unwrap();
        let quarter = DEFAULT_SEGMENTS / 4;
        let nodes = &out.signals.shaft_nodes;
        for (axis, name) in [(0, "x"), (1, "y")] {
            let v: Vec<f64> = nodes.iter().map(|n| n[quarter][axis]).collect();
            // The chain's planar modes in this plane, lowest three.
            let plane: Vec<f64> = chain
                .iter()
                .filter(|m| {
                    let (x, y) = (m.x[m.disc].norm(), m.y[m.disc].norm());
                    let (x, y) = (x.max(m.x[1].norm()), y.max(m.y[1].norm()));
                    if axis == 0 {
                        x > y
                    } else {
                        y > x
                    }
                })
                .take(3)
                .map(|m| m.frequency_hz)
                .collect();
            for (i, f_chain) in plane.iter().enumerate() {
                let f = peak(&v, 1e-4, (0.95 * f_chain, 1.05 * f_chain));
                let err = f / f_chain - 1.0;
                println!(
                    "{solver} {name} mode {}: tap {f:.3} Hz, chain {f_chain:.3} Hz ({:+.3} %)",
                    i + 1,
                    100.0 * err
                );
                worst = worst.max(err.abs());
                peaks.push(f);
            }
        }
    }
    assert!(worst < 2e-3, "{worst}");
    let (articulated, rapier) = peaks.split_at(peaks.len() / 2);
    let apart = articulated
        .iter()
        .zip(rapier)
        .map(|(a, r)| (a / r - 1.0).abs())
        .fold(0.0, f64::max);
    println!("the solvers' peaks apart by {apart:.2e} at most");
    figure(
        "segmented.top_bearing.tap",
        "segmented shaft on a soft anisotropic top bearing (2e5 / 6e5 N/m), hammer tap: modes 1–3 of each plane against the chain's modal analysis (largest relative error), and the articulated against the rapier solver",
        format!("{worst:.1e}; solvers {apart:.1e} apart"),
    );
    assert!(apart < 5e-6, "{apart}");
}

/// A damped top bearing: the tap's modes 1 and 2 decay at the rate of the chain's damped modal
/// analysis, σ = ζω (its complex eigenvalues, `twin_modal::Mode::damping_ratio`). The rate is
/// read off the Hann-windowed amplitude at the mode's frequency in two windows Δ apart (for one
/// decaying mode their ratio is e^{−σΔ} exactly), the shaft otherwise undamped, 0.6 s.
/// Measured: +0.86 % (mode 1, ζ = 6.0e-4) and +0.33 % (mode 2, ζ = 0.026).
#[test]
fn a_damped_top_bearing_decays_the_modes_as_the_damped_modal_analysis() {
    let text = "preset = \"bench\"\n[imbalance]\nmass = 0.0\n[damping]\nlateral_ratio = 0.0\n\
                [shaft]\nmaterial_damping = 0.0\ntop_bearing_stiffness = 2e5\ntop_bearing_damping = 50.0\n\
                [casing]\nclearance = 0.03\n[rub_screw]\nclearance = 0.02\n\
                [hammer]\nstation = \"rub_screw\"\nimpulse = 0.002\n\
                [drive]\nprofile = \"constant\"\nspeed_rpm = 0.0\n\
                [simulation]\nmodel = \"segmented\"\nduration = 0.6\ndt = 1.25e-5\nsample_dt = 1e-4\n";
    let (spec, out) = run_toml(text, ModelKind::Segmented);
    let shaft = twin::model::shaft_spec(spec.rig());
    let chain = modes(&Segmented::new(&shaft, DEFAULT_SEGMENTS).unwrap(), 0.0).unwrap();
    let quarter = DEFAULT_SEGMENTS / 4;
    let x: Vec<f64> = out
        .signals
        .shaft_nodes
        .iter()
        .map(|n| n[quarter][0])
        .collect();
    let dt = 1e-4;
    // The tap ends at 0.1 ms; windows (length, offset Δ) sized to each mode's decay.
    let windows = [(0.25, 0.3), (0.08, 0.03)];
    let mut worst = 0.0f64;
    for (i, (length, delta)) in windows.into_iter().enumerate() {
        let m = &chain[2 * i];
        let sigma = m.damping_ratio * m.omega / (1.0 - m.damping_ratio.powi(2)).sqrt();
        let f = peak(&x, dt, (0.97 * m.frequency_hz, 1.03 * m.frequency_hz));
        let n = (length / dt) as usize;
        let (a0, a1) = (10, 10 + (delta / dt) as usize);
        let amp = |from: usize| dtft(&x[from..from + n], dt, f);
        let measured = (amp(a0) / amp(a1)).ln() / (((a1 - a0) as f64) * dt);
        let err = measured / sigma - 1.0;
        println!(
            "mode {}: {f:.3} Hz, decay rate {measured:.4} /s, damped modal analysis {:.3} Hz, \
             ζ = {:.5}, σ = {sigma:.4} /s ({:+.2} %)",
            i + 1,
            m.frequency_hz,
            m.damping_ratio,
            100.0 * err
        );
        worst = worst.max(err.abs());
    }
    figure(
        "segmented.top_bearing.decay",
        "segmented shaft on a damped top bearing (2e5 N/m, 50 N s/m), hammer tap: the decay rates of modes 1 and 2 against the chain's damped modal analysis, largest relative error",
        format!("{worst:.1e}"),
    );
    assert!(worst < 0.05, "{worst}");
}

/// Lumped and segmented agree on the first mode when the lumped rig is the Rayleigh model of the
/// same shaft: K0 = 48EI/L³ and M = m_disc + 17/35 m_shaft (the lumped multibody's free vibration,
/// by zero crossings) against the tap's first peak at the disc, within 0.5 % (Rayleigh's estimate
/// is 0.01 % above the exact beam; the tap carries the weight's tension).
#[test]
fn lumped_and_segmented_agree_on_the_first_mode() {
    let (spec, out) = tap_run();
    let shaft = twin::model::shaft_spec(spec.rig());
    let ei = shaft.bending_stiffness();
    let l = shaft.length;
    let k0 = 48.0 * ei / l.powi(3);
    let m = shaft.disc.mass + 17.0 / 35.0 * shaft.shaft_mass();
    let text = format!(
        "preset = \"bench\"\n[shaft]\nlateral_stiffness = {k0}\n[disc]\nmass = {m}\n\
         [imbalance]\nmass = 0.0\n[damping]\nlateral_ratio = 0.0\n[casing]\nclearance = 0.03\n\
         [rub_screw]\nclearance = 0.02\n[drive]\nprofile = \"constant\"\nspeed_rpm = 0.0\n\
         [simulation]\nduration = 1.0\ndt = 1e-5\nsample_dt = 1e-4\n[simulation.initial]\nx = 1e-5\n"
    );
    let (_, lumped) = run_toml(&text, ModelKind::Multibody);
    let f_lumped = zero_crossing_frequency(&lumped.signals.time, &lumped.signals.x, 0.0);
    let f_rayleigh = (k0 / m).sqrt() / (2.0 * PI);
    let f_tap = peak(&out.signals.x, 1e-4, (20.0, 25.0));
    println!(
        "first mode: lumped (K0 = 48EI/L³ = {k0:.1} N/m, M = {m:.4} kg) {f_lumped:.3} Hz \
         (closed form {f_rayleigh:.3} Hz), segmented tap {f_tap:.3} Hz ({:+.3} %)",
        100.0 * (f_tap / f_lumped - 1.0)
    );
    assert!((f_lumped / f_rayleigh - 1.0).abs() < 1e-4);
    assert!((f_tap / f_lumped - 1.0).abs() < 5e-3);
}

/// The rub screw acts where it is on the segmented shaft: turned in by 0.1 mm with a 0.1 mm
/// preload (p0 = 0.2 mm at rest) it deflects the node at its height (240 mm, a joint at N = 21)
/// to δ = K_s p0/(K_s + k_a), k_a = 3EIL/(a²b²) the pinned beam's stiffness under a load at a
/// (b = L − a). Damped (ζ = 0.3, mass-proportional), friction off, no spin: after 0.3 s within 0.5 %
/// (the chain's statics at a joint, the bearing's compliance and the weight's tension).
#[test]
fn rub_screw_presses_the_segmented_shaft_at_its_height() {
    let (c, preload) = (-1.0e-4, 1.0e-4);
    let text = format!(
        "preset = \"bench\"\n[imbalance]\nmass = 0.0\n[damping]\nlateral_ratio = 0.3\n\
         [casing]\nclearance = 0.03\n[rub_screw]\nclearance = {c}\npreload = {preload}\n\
         [rub_screw.contact]\nfriction = 0.0\n[drive]\nprofile = \"constant\"\nspeed_rpm = 0.0\n\
         [simulation]\nmodel = \"segmented\"\nduration = 0.3\ndt = 1.25e-5\nsample_dt = 1e-3\n"
    );
    let (spec, out) = run_toml(&text, ModelKind::Segmented);
    let p = spec.rig().params();
    let shaft = twin::model::shaft_spec(spec.rig());
    let (a, l) = (p.rub_screw.height, shaft.length);
    let b = l - a;
    let k_a = 3.0 * shaft.bending_stiffness() * l / (a * a * b * b);
    let ks = p.rub_screw.contact.stiffness;
    let p0 = preload - c;
    let expected = -ks * p0 / (ks + k_a);
    let nodes = out.signals.shaft_nodes.last().unwrap();
    let node = nodes
        .iter()
        .min_by(|u, v| (u[2] - a).abs().total_cmp(&(v[2] - a).abs()))
        .unwrap();
    let force = *out.signals.rub_screw.normal_force.last().unwrap();
    println!(
        "screw station: x = {:.6e} m at z = {:.4} m (beam: {expected:.6e} m, {:+.3} %), F_N = {force:.3} N \
         (K_s(p0 + δ) = {:.3} N)",
        node[0],
        node[2],
        100.0 * (node[0] / expected - 1.0),
        ks * (p0 + expected)
    );
    assert!((node[0] / expected - 1.0).abs() < 5e-3);
    assert!(node[1].abs() < 1e-3 * expected.abs());
    // The recording's `/signals/shaft/rub_screw` station: the same beam deflection. The screw's
    // height is a joint of the N = 21 chain, which the weight has lowered by 15 µm: measured
    // 8.0e-6 from the joint's
    let station = twin::signals::shaft_station_xy(nodes, a);
    assert!((station[0] / expected - 1.0).abs() < 5e-3, "{station:?}");
    assert!(
        (station[0] / node[0] - 1.0).abs() < 8e-5,
        "{station:?} {node:?}"
    );
}

/// The liquid on the segmented shaft, by strip theory where it is wet: the bench's tank deepened
/// to 0.5 m and filled to 0.35 m, so that the disc and most of the shaft are submerged. The first
/// mode's wet/dry ratio against the lumped rig's √(m/(m + m_a)) (its strips weighted by the static
/// shape squared, 0.935088 for this tank) within 0.5 %: the segmented shaft weights them by its
/// true mode shape.
#[test]
fn submerged_shaft_carries_the_added_mass_where_it_is_wet() {
    let (_, dry) = tap_run();
    let text = "preset = \"bench\"\n[imbalance]\nmass = 0.0\n[damping]\nlateral_ratio = 0.0\n\
                [casing]\nclearance = 0.03\n[rub_screw]\nclearance = 0.02\n\
                [tank]\nheight = 0.5\n[fluid]\nmedium = \"water\"\nmodel = \"confined\"\nlevel = 0.35\n\
                [hammer]\nstation = \"rub_screw\"\nimpulse = 0.002\n\
                [drive]\nprofile = \"constant\"\nspeed_rpm = 0.0\n\
                [simulation]\nmodel = \"segmented\"\nduration = 0.5\ndt = 1.25e-5\nsample_dt = 1e-4\n";
    let (spec, wet) = run_toml(text, ModelKind::Segmented);
    let f_dry = peak(&dry.signals.x, 1e-4, (20.0, 25.0));
    let f_wet = peak(&wet.signals.x, 1e-4, (18.0, 24.0));
    let m = spec.rig().moving_mass();
    let lumped = (m / (m + spec.rig().lateral_added_mass())).sqrt();
    println!(
        "first mode dry {f_dry:.3} Hz, wet {f_wet:.3} Hz: ratio {:.6} (lumped strip theory {lumped:.6}, m_a = {:.4} kg)",
        f_wet / f_dry,
        spec.rig().lateral_added_mass()
    );
    assert!((f_wet / f_dry / lumped - 1.0).abs() < 5e-3);
    assert!(f_wet < f_dry);
}

/// Hann-windowed DTFT magnitude of the complex whirl x + iy at `f` \[Hz\] (f > 0 forward, f < 0
/// backward).
fn dtft_whirl(x: &[f64], y: &[f64], dt: f64, f: f64) -> f64 {
    let n = x.len();
    let (mx, my) = (
        x.iter().sum::<f64>() / n as f64,
        y.iter().sum::<f64>() / n as f64,
    );
    let (mut re, mut im) = (0.0, 0.0);
    for k in 0..n {
        let w = 0.5 - 0.5 * (2.0 * PI * k as f64 / (n - 1) as f64).cos();
        let (a, b) = (x[k] - mx, y[k] - my);
        let (s, c) = (2.0 * PI * f * k as f64 * dt).sin_cos();
        // (a + ib)(c − is)
        re += w * (a * c + b * s);
        im += w * (b * c - a * s);
    }
    re.hypot(im)
}

/// The strongest line of the whirl x + iy within [lo, hi] \[Hz\] (negative: backward): a 200-point
/// scan of |DTFT|, then golden-section refinement to 1e-4 Hz.
fn whirl_peak(x: &[f64], y: &[f64], dt: f64, lo: f64, hi: f64) -> f64 {
    let g = |f: f64| dtft_whirl(x, y, dt, f);
    let step = (hi - lo) / 200.0;
    let mut best = (lo, 0.0);
    for i in 0..=200 {
        let f = lo + i as f64 * step;
        let v = g(f);
        if v > best.1 {
            best = (f, v);
        }
    }
    let (mut a, mut b) = (best.0 - step, best.0 + step);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    while b - a > 1e-4 {
        let (c, d) = (b - r * (b - a), a + r * (b - a));
        if g(c) > g(d) {
            b = d;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}

/// The gyroscopic split in the time domain: the same tap with the shaft spinning at 1600 rpm.
/// In the full spectrum of a quarter-span node's whirl x + iy the disc-rocking pair appears as a
/// backward line below and a forward line above its 207 Hz at rest, where the modal analysis of
/// the same chain at that speed puts them (within 0.2 %).
#[test]
fn spinning_tap_splits_the_disc_rocking_pair() {
    let text = "preset = \"bench\"\n[imbalance]\nmass = 0.0\n[damping]\nlateral_ratio = 0.0\n\
                [casing]\nclearance = 0.03\n[rub_screw]\nclearance = 0.02\n\
                [hammer]\nstation = \"rub_screw\"\nimpulse = 0.002\n\
                [drive]\nprofile = \"constant\"\nspeed_rpm = 1600.0\n\
                [simulation]\nmodel = \"segmented\"\nduration = 0.4\ndt = 1.25e-5\nsample_dt = 1e-4\n";
    let (spec, out) = run_toml(text, ModelKind::Segmented);
    let quarter = DEFAULT_SEGMENTS / 4;
    let nodes = &out.signals.shaft_nodes;
    let x: Vec<f64> = nodes.iter().map(|n| n[quarter][0]).collect();
    let y: Vec<f64> = nodes.iter().map(|n| n[quarter][1]).collect();
    let shaft = twin::model::shaft_spec(spec.rig());
    let chain = Segmented::new(&shaft, DEFAULT_SEGMENTS).unwrap();
    let omega = 1600.0 * 2.0 * PI / 60.0;
    let m = modes(&chain, omega).unwrap();
    let (backward, forward) = (m[2].frequency_hz, m[3].frequency_hz);
    let find = |lo: f64, hi: f64| whirl_peak(&x, &y, 1e-4, lo, hi);
    // Backward whirl is at negative frequencies of x + iy.
    let f_back = -find(-1.05 * backward, -0.95 * backward);
    let f_fwd = find(0.95 * forward, 1.05 * forward);
    println!(
        "1600 rpm: backward {f_back:.3} Hz (chain {backward:.3}, {:+.3} %), forward {f_fwd:.3} Hz \
         (chain {forward:.3}, {:+.3} %); {:.1} µs per step",
        100.0 * (f_back / backward - 1.0),
        100.0 * (f_fwd / forward - 1.0),
        1e6 * out.wall_s / out.steps as f64
    );
    assert!(f_back < 207.0 && f_fwd > 207.1);
    assert!((f_back / backward - 1.0).abs() < 2e-3);
    assert!((f_fwd / forward - 1.0).abs() < 2e-3);
}

/// The scenario text with the segmented shaft's solver chosen.
fn with_solver(text: &str, solver: &str) -> String {
    text.replace(
        "[simulation]\n",
        &format!("[simulation]\nsegmented_solver = \"{solver}\"\n"),
    )
}

/// Max |a − b| over max |b|.
fn peak_difference(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// The two solvers of the segmented shaft (`simulation.segmented_solver`): Featherstone's
/// articulated-body algorithm (the default) and rapier3d's multibody, two independent
/// implementations of the same tree and the same step scheme. On the same runs, every sample's
/// state within a small fraction of its peak:
/// - spinning at 1200 rpm with its imbalance, tapped, no contact: the lateral orbit within 1 % of
///   its peak, the spin within 1e-5. Both are first-order (symplectic Euler) discretisations of
///   the same equations, with different terms explicit (rapier's gyroscopic and bending torques
///   in the upper segment's frame, the articulated solver's in joint coordinates): the difference
///   is O(dt) and halves with the step (measured 2.6e-3 at 1.25e-5 s, 6.4e-4 at a quarter of it);
/// - the same with the rub screw 50 µm from the shaft, touched six times after the tap: as many
///   touches in both, the orbit within 5 % and the contact force within 30 % of their peaks (a
///   contact's onset a step earlier or later shifts its force pulse);
/// - a torque-driven start from rest (the motor's characteristic, the bit off bottom): the motor
///   and disc speeds to 1e-3 of their peaks (measured 6.0e-9 and 5.2e-4). Both carry a damper
///   max(c, hk) on the torsion and axial springs (`segmented::step_damping`): the articulated
///   solver explicit springs on it, rapier's the engine's implicit joint springs (a damper hk of
///   their own) and the rest as joint damping. With the rig's dampers added to the engine's
///   springs' hk instead, the motor speeds differed by 3.1e-3.
///
/// Both solvers' first sample (t = 0) carries the starting velocities: their energies agree to
/// 1e-9.
#[test]
fn articulated_and_rapier_solvers_agree() {
    let spin = "preset = \"bench\"\n\
                [hammer]\nstation = \"rub_screw\"\nimpulse = 0.002\ntime = 0.01\n\
                [drive]\nprofile = \"constant\"\nspeed_rpm = 1200.0\n\
                [simulation]\nmodel = \"segmented\"\nduration = 0.06\ndt = 1.25e-5\nsample_dt = 1e-4\n";
    let rub = spin.replace("[hammer]", "[rub_screw]\nclearance = 5e-5\n[hammer]");
    let torque = "preset = \"bench\"\n\
                  [drive]\nprofile = \"torque\"\nspeed_rpm = 0.0\nstall_torque = 2.0\nno_load_rpm = 1500.0\n\
                  [simulation]\nmodel = \"segmented\"\nduration = 0.06\ndt = 1.25e-5\nsample_dt = 1e-4\n";
    let run = |text: &str| {
        let (_, a) = run_toml(&with_solver(text, "articulated"), ModelKind::Segmented);
        let (_, r) = run_toml(&with_solver(text, "rapier"), ModelKind::Segmented);
        (a.signals, r.signals)
    };
    let (a, r) = run(spin);
    let (dx, dy, dphi) = (
        peak_difference(&a.x, &r.x),
        peak_difference(&a.y, &r.y),
        peak_difference(&a.phi_rate, &r.phi_rate),
    );
    let (a2, r2) = run(&spin.replace("dt = 1.25e-5", "dt = 6.25e-6"));
    let dx2 = peak_difference(&a2.x, &r2.x);
    println!(
        "spinning tap: x {dx:.2e}, y {dy:.2e}, φ̇ {dphi:.2e} of their peaks; x {dx2:.2e} at half \
         the step (ratio {:.2})",
        dx / dx2
    );
    assert!(dx < 1e-2 && dy < 1e-2 && dphi < 1e-5);
    let de0 = (a.energy[0] / r.energy[0] - 1.0).abs();
    assert!(
        de0 < 1e-9,
        "energy at t = 0: {} / {}",
        a.energy[0],
        r.energy[0]
    );
    assert!((1.5..3.0).contains(&(dx / dx2)), "first-order convergence");
    assert!(a.rub_screw.normal_force.iter().all(|f| *f == 0.0));
    let (a, r) = run(&rub);
    let touches = |f: &[f64]| f.windows(2).filter(|w| w[0] == 0.0 && w[1] > 0.0).count();
    let (dx, dy, df) = (
        peak_difference(&a.x, &r.x),
        peak_difference(&a.y, &r.y),
        peak_difference(&a.rub_screw.normal_force, &r.rub_screw.normal_force),
    );
    println!(
        "rub screw at 50 µm: {} / {} touches; x {dx:.2e}, y {dy:.2e}, F_N {df:.2e} of their peaks",
        touches(&a.rub_screw.normal_force),
        touches(&r.rub_screw.normal_force)
    );
    assert_eq!(
        touches(&a.rub_screw.normal_force),
        touches(&r.rub_screw.normal_force)
    );
    assert!(touches(&a.rub_screw.normal_force) >= 5);
    assert!(dx < 0.05 && dy < 0.05 && df < 0.3);
    let (a, r) = run(torque);
    let (dm, dd, dz) = (
        peak_difference(&a.theta_rate, &r.theta_rate),
        peak_difference(&a.phi_rate, &r.phi_rate),
        peak_difference(&a.z, &r.z),
    );
    println!(
        "torque start: θ̇ {dm:.2e}, φ̇ {dd:.2e}, Z {dz:.2e} of their peaks (θ̇ at the end {:.3} / {:.3} rad/s)",
        a.theta_rate.last().unwrap(),
        r.theta_rate.last().unwrap()
    );
    assert!(dm < 1e-3 && dd < 1e-3 && dz < 1e-3);
    assert!(*a.theta_rate.last().unwrap() > 10.0);
}

/// The disc's torsion mode on the segmented shaft, the motor held: the disc's twist rings at
/// √(k/J) with k = GJ/(L − a) the shaft above the disc and J = J_p plus the shaft's polar inertia
/// (below the disc rigidly, above it a third: Rayleigh), within 0.1 % (the chain's top joint
/// carries 2GJ/ℓ, the half segment up to the motor; `ShaftLayout::joint_torsion`). Both solvers.
/// With the rig's torsion damping off, the step's torsion damper hk (`segmented::step_damping`:
/// what an implicit spring carries) damps it by ζ ≈ ω dt/2: the amplitude after 0.1 s within 2 %
/// of exp(−ζ ω t).
#[test]
fn disc_twist_rings_at_the_torsion_mode() {
    let text = "preset = \"bench\"\n[imbalance]\nmass = 0.0\n[damping]\nlateral_ratio = 0.0\ntorsional_ratio = 0.0\n\
                [drive]\nprofile = \"constant\"\nspeed_rpm = 0.0\n\
                [simulation]\nmodel = \"segmented\"\nduration = 0.1\ndt = 1.25e-5\nsample_dt = 1e-4\n\
                [simulation.initial]\npsi = 0.001\n";
    for solver in ["articulated", "rapier"] {
        let (spec, out) = run_toml(&with_solver(text, solver), ModelKind::Segmented);
        let s = &out.signals;
        let psi: Vec<f64> = s.phi.iter().zip(&s.theta).map(|(p, t)| p - t).collect();
        let f = zero_crossing_frequency(&s.time, &psi, 0.0);
        let shaft = twin::model::shaft_spec(spec.rig());
        let a = spec.rig().params().disc.height;
        let gj = shaft.shear_modulus * PI * shaft.diameter.powi(4) / 32.0;
        let k = gj / (shaft.length - a);
        let polar_per_length = shaft.shaft_mass() / shaft.length * shaft.diameter.powi(2) / 8.0;
        let j = shaft.disc.polar_inertia + polar_per_length * (a + (shaft.length - a) / 3.0);
        let omega = (k / j).sqrt();
        let f_rayleigh = omega / (2.0 * PI);
        let amplitude =
            |r: std::ops::Range<usize>| psi[r].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let (start, end) = (amplitude(0..120), amplitude(psi.len() - 120..psi.len()));
        let t_mid = s.time[psi.len() - 60];
        let expected = (-0.5 * omega * 1.25e-5 * omega * t_mid).exp();
        println!(
            "{solver}: torsion {f:.4} Hz, Rayleigh {f_rayleigh:.4} Hz ({:+.3} %); amplitude ratio \
             {:.4} (implicit Euler {expected:.4})",
            100.0 * (f / f_rayleigh - 1.0),
            end / start
        );
        assert!((f / f_rayleigh - 1.0).abs() < 1e-3);
        assert!((end / start / expected - 1.0).abs() < 0.02);
    }
}

/// Torsional stick–slip of the segmented shaft's bit, resolved with an exact stop (the
/// articulated solver's `hold_spin`), against the closed form of `drive_bit.rs` (physics-notes
/// §3): the disc moved down onto the bottom segment (its centre at 18 mm), so the bit carries it
/// and the shaft is a torsion spring from the motor, K = GJ/(L − ℓ/2) (the chain's: the top joint's
/// half segment and 20 whole ones), J the disc's and the bottom segment's polar inertia with a
/// third of the rest of the shaft's (Rayleigh). The top at Ω0 = 1 rad/s, the shaft starting at
/// rest (ψ̇ = −Ω0) and lifted to its axial equilibrium on the rock, the bit pressed 0.2 mm
/// into the rock (W from the rock, axially damped to a constant), friction dropping at once from
/// static to kinetic, no torsional damping. At the default step (1.25e-5 s, sampled at every
/// step: 0.25 % of a stick) period and peak bit speed within 0.5 % (measured −0.12 %, −0.26 %),
/// the stick time within 1.5 % (−1.0 %: the stop lands on a step, and the step's torsion damper
/// hk, with no rig damping, damps the torsion by ζ = ω dt/2 = 0.26 %; at half the step the three
/// errors are −0.06, −0.11 and
/// −0.4 %). While stuck the bit's speed is zero to rounding.
#[test]
fn segmented_bit_stick_slip_matches_the_closed_form() {
    let omega0 = 1.0;
    // The shaft lifted to its equilibrium on the rock: k_r (p − z) = K_ZZ z for p = 0.2 mm.
    let bench = twin::presets::bench();
    let (k_r, k_zz) = (bench.bit.rock_stiffness, bench.shaft.axial_stiffness);
    let z0 = k_r * 2e-4 / (k_r + k_zz);
    let text = format!(
        "preset = \"bench\"\n[disc]\nheight = 0.018\n[imbalance]\nmass = 0.0\n\
         [damping]\naxial_ratio = 1.0\ntorsional_ratio = 0.0\n\
         [bit]\nweight_model = \"rock\"\ndecay = 1e6\n[rock]\ngap = -2e-4\n\
         [drive]\nprofile = \"constant\"\nspeed_rpm = {}\n\
         [simulation]\nmodel = \"segmented\"\nduration = 0.3\ndt = 1.25e-5\nsample_dt = 1.25e-5\n\
         [simulation.initial]\npsi_rate = {}\nz = {}\n",
        omega0 * 30.0 / PI,
        -omega0,
        z0
    );
    let (spec, out) = run_toml(&text, ModelKind::Segmented);
    let s = &out.signals;
    let p = spec.rig().params();
    let shaft = twin::model::shaft_spec(spec.rig());
    let chain = Segmented::new(&shaft, DEFAULT_SEGMENTS).unwrap();
    let seg = chain.segment_inertia();
    assert_eq!(
        chain.disc_segment().0,
        0,
        "the disc sits on the bottom segment"
    );
    let gj = shaft.shear_modulus * PI * shaft.diameter.powi(4) / 32.0;
    let k = gj / (shaft.length - 0.5 * seg.length);
    let j =
        shaft.disc.polar_inertia + seg.polar_inertia * (1.0 + (DEFAULT_SEGMENTS - 1) as f64 / 3.0);
    let wn = (k / j).sqrt();
    // W settles on the rock within 0.05 s; from there it is constant.
    let settled = s.time.partition_point(|&t| t < 0.05);
    let wob = &s.drive.weight_on_bit[settled..];
    let w = wob.iter().sum::<f64>() / wob.len() as f64;
    let spread = wob.iter().fold(0.0f64, |m, v| m.max((v - w).abs())) / w;
    let wr = w * p.bit.radius;
    let (ts, tc) = (p.bit.static_friction * wr, p.bit.kinetic_friction * wr);
    let a = (ts - tc) * wn / (k * omega0);
    let period = (2.0 * a + 2.0 * PI - 2.0 * a.atan()) / wn;
    let stick = 2.0 * (ts - tc) / (k * omega0);
    let peak = omega0 * (1.0 + (1.0 + a * a).sqrt());

    let sticks: Vec<(f64, f64)> = runs(&s.time, &s.drive.stuck)
        .into_iter()
        .filter(|r| r.0 > 0.05)
        .collect();
    assert!(sticks.len() >= 6, "{} sticks", sticks.len());
    let periods: Vec<f64> = sticks.windows(2).map(|w| w[1].0 - w[0].0).collect();
    let mean_period = periods.iter().sum::<f64>() / periods.len() as f64;
    let mean_stick = sticks.iter().map(|r| r.1).sum::<f64>() / sticks.len() as f64;
    let first = s.time.partition_point(|&t| t < sticks[0].0);
    let max_speed = s.phi_rate[first..].iter().fold(0.0f64, |m, &v| m.max(v));
    let creep = (1..s.len())
        .filter(|&i| s.drive.stuck[i] && s.drive.stuck[i - 1])
        .fold(0.0f64, |m, i| m.max(s.phi_rate[i].abs()));
    println!(
        "segmented stick–slip (W = {w:.3} N, spread {spread:.1e}; K = {k:.3} N m/rad, J = {j:.4e} kg m²): \
         period {mean_period:.5} s (closed form {period:.5}), stick {mean_stick:.5} s ({stick:.5}), \
         peak {max_speed:.4} rad/s ({peak:.4}), creep {creep:.2e} rad/s"
    );
    assert!(spread < 1e-3, "constant W");
    assert!((mean_period / period - 1.0).abs() < 5e-3, "period");
    assert!((mean_stick / stick - 1.0).abs() < 1.5e-2, "stick time");
    assert!((max_speed / peak - 1.0).abs() < 5e-3, "peak speed");
    assert!(creep < 1e-9, "creep {creep}");
}

/// Far above the first critical speed, at 10 000 rpm, with the rig's damping: the tap rings down
/// (the orbit's last 50 ms below half its peak: measured 0.37) and the disc-rocking pair sits
/// where the modal analysis of the chain puts it at that speed, split to 161.6 / 253.8 Hz, within
/// 0.5 % (measured +0.048 / +0.027 %). The velocity-product (gyroscopic) terms are taken at the
/// step's midpoint; explicit, this run diverged in 0.18 s (the explicit error grows the whirl at
/// about h g²/2, g = J_p Ω/J_d = 1600 rad/s for the disc), and linearly implicit the step's own
/// numerical damping took the orbit below a fifth of its peak.
#[test]
fn tap_far_above_the_critical_speed_rings_down_at_the_split_frequencies() {
    let text = "preset = \"bench\"\n[imbalance]\nmass = 0.0\n\
                [casing]\nclearance = 0.03\n[rub_screw]\nclearance = 0.02\n\
                [hammer]\nstation = \"rub_screw\"\nimpulse = 0.002\ntime = 0.005\n\
                [drive]\nprofile = \"constant\"\nspeed_rpm = 10000.0\n\
                [simulation]\nmodel = \"segmented\"\nduration = 0.3\ndt = 1.25e-5\nsample_dt = 1e-4\n";
    let (spec, out) = run_toml(text, ModelKind::Segmented);
    let s = &out.signals;
    let radius: Vec<f64> = s.x.iter().zip(&s.y).map(|(x, y)| x.hypot(*y)).collect();
    let peak_r = radius.iter().fold(0.0f64, |m, v| m.max(*v));
    let tail = s.time.partition_point(|&t| t < 0.25);
    let end_r = radius[tail..].iter().fold(0.0f64, |m, v| m.max(*v));
    let quarter = DEFAULT_SEGMENTS / 4;
    let x: Vec<f64> = s.shaft_nodes.iter().map(|n| n[quarter][0]).collect();
    let y: Vec<f64> = s.shaft_nodes.iter().map(|n| n[quarter][1]).collect();
    let shaft = twin::model::shaft_spec(spec.rig());
    let chain = Segmented::new(&shaft, DEFAULT_SEGMENTS).unwrap();
    let m = modes(&chain, 10000.0 * 2.0 * PI / 60.0).unwrap();
    let (backward, forward) = (m[2].frequency_hz, m[3].frequency_hz);
    let f_back = -whirl_peak(&x, &y, 1e-4, -1.05 * backward, -0.95 * backward);
    let f_fwd = whirl_peak(&x, &y, 1e-4, 0.95 * forward, 1.05 * forward);
    println!(
        "10 000 rpm: orbit peak {peak_r:.3e} m, last 50 ms {end_r:.3e} m; backward {f_back:.3} Hz \
         (chain {backward:.3}, {:+.3} %), forward {f_fwd:.3} Hz (chain {forward:.3}, {:+.3} %)",
        100.0 * (f_back / backward - 1.0),
        100.0 * (f_fwd / forward - 1.0)
    );
    assert!(end_r < 0.5 * peak_r, "rings down");
    assert!((f_back / backward - 1.0).abs() < 5e-3);
    assert!((f_fwd / forward - 1.0).abs() < 5e-3);
}
