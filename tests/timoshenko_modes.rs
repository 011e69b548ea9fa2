//! The bench rotor on bearings at both ends, as a scenario writes them: the modal models of
//! `twin_modal`, as `rig modes` builds them from the scenario, against an independent solution
//! written here, the transfer-matrix method on the exact Timoshenko beam (1e8 N/m bearings, at
//! rest); and the derived K0 against the FE shaft's static stiffness.
//!
//! The beam between the supports, planar (at rest x and y decouple), the state
//! s = [w, ψ, M, V] (deflection \[m\], section rotation \[rad\], moment [N m], shear force \[N\])
//! at frequency ω obeys, with V = κGA (w′ − ψ) and M = EI ψ′,
//!
//! ```text
//! w′ = ψ + V/(κGA),   ψ′ = M/(EI),   M′ = −V − ρI ω² ψ,   V′ = −ρA ω² w,
//! ```
//!
//! integrated along z by RK4 (4000 steps a span; 1000 give the same roots to the bisection's 1e-10). The disc at z = a is a
//! point: V jumps by −m ω² w, M by −J_d ω² ψ. The bearings: V(0) = k_b w(0) and
//! V(L) = −k_t w(L), M = 0 at both ends. The natural frequencies are the roots of the 2×2
//! determinant of the top's conditions on the two starting states (w₀ = 1, ψ₀ = 1); scanned
//! and bisected. κ is Cowper's 6(1 + ν)/(7 + 6ν); the Euler–Bernoulli beam drops V/(κGA).

use rig_tests::figures::figure;
use twin::{ModelKind, RunSpec, Scenario};
use twin_modal::{modes, BeamTheory, FeBeam, Segmented, ShaftSpec, DEFAULT_SEGMENTS};

/// The bench with a 1e8 N/m bearing at each end, as a scenario sets it.
fn bench_on_bearings() -> ShaftSpec {
    let text =
        "preset = \"bench\"\n[shaft]\nbearing_stiffness = 1e8\ntop_bearing_stiffness = 1e8\n";
    let scenario = Scenario::from_toml(text, "test scenario", "test").expect("scenario parses");
    let spec = RunSpec::new(&scenario, Some(ModelKind::Multibody)).expect("scenario validates");
    twin::model::shaft_spec(spec.rig())
}

/// The beam's sections and supports at frequency `omega` [rad/s].
struct Beam {
    ei: f64,
    /// κGA [N]; infinite for Euler–Bernoulli.
    kga: f64,
    rho_a: f64,
    rho_i: f64,
    length: f64,
    disc_at: f64,
    disc_mass: f64,
    disc_inertia: f64,
    k_bottom: f64,
    k_top: f64,
}

impl Beam {
    fn new(spec: &ShaftSpec, shear: bool) -> Self {
        let d = spec.diameter;
        let area = std::f64::consts::PI * d * d / 4.0;
        let second = std::f64::consts::PI * d.powi(4) / 64.0;
        let nu = spec.youngs_modulus / (2.0 * spec.shear_modulus) - 1.0;
        let kappa = 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu);
        let [bottom, top] = spec.bearings.map(|b| b.expect("sprung").kxx);
        Beam {
            ei: spec.youngs_modulus * second,
            kga: if shear {
                kappa * spec.shear_modulus * area
            } else {
                f64::INFINITY
            },
            rho_a: spec.density * area,
            rho_i: spec.density * second,
            length: spec.length,
            disc_at: spec.disc.station,
            disc_mass: spec.disc.mass,
            disc_inertia: spec.disc.diametral_inertia,
            k_bottom: bottom,
            k_top: top,
        }
    }

    fn derivative(&self, w2: f64, s: [f64; 4]) -> [f64; 4] {
        let [w, psi, m, v] = s;
        [
            psi + v / self.kga,
            m / self.ei,
            -v - self.rho_i * w2 * psi,
            -self.rho_a * w2 * w,
        ]
    }

    /// `s` carried over `span` \[m\] by RK4.
    fn carry(&self, w2: f64, mut s: [f64; 4], span: f64) -> [f64; 4] {
        const STEPS: usize = 4000;
        let h = span / STEPS as f64;
        let add = |a: [f64; 4], b: [f64; 4], c: f64| [0, 1, 2, 3].map(|i| a[i] + c * b[i]);
        for _ in 0..STEPS {
            let k1 = self.derivative(w2, s);
            let k2 = self.derivative(w2, add(s, k1, 0.5 * h));
            let k3 = self.derivative(w2, add(s, k2, 0.5 * h));
            let k4 = self.derivative(w2, add(s, k3, h));
            s = [0, 1, 2, 3].map(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        }
        s
    }

    /// The top's two conditions, M(L) and V(L) + k_t w(L), from a bottom state.
    fn top_conditions(&self, w2: f64, start: [f64; 4]) -> [f64; 2] {
        let mut s = self.carry(w2, start, self.disc_at);
        s[3] -= self.disc_mass * w2 * s[0];
        s[2] -= self.disc_inertia * w2 * s[1];
        let s = self.carry(w2, s, self.length - self.disc_at);
        [s[2], s[3] + self.k_top * s[0]]
    }

    /// The frequency determinant at `f` \[Hz\].
    fn determinant(&self, f: f64) -> f64 {
        let w2 = (2.0 * std::f64::consts::PI * f).powi(2);
        let a = self.top_conditions(w2, [1.0, 0.0, 0.0, self.k_bottom]);
        let b = self.top_conditions(w2, [0.0, 1.0, 0.0, 0.0]);
        a[0] * b[1] - a[1] * b[0]
    }

    /// The first `n` natural frequencies \[Hz\]: sign changes on a 0.5 Hz scan, bisected.
    fn frequencies(&self, n: usize) -> Vec<f64> {
        let mut out = Vec::new();
        let (mut f, mut d) = (0.5, self.determinant(0.5));
        while out.len() < n {
            let g = f + 0.5;
            let e = self.determinant(g);
            if d.signum() != e.signum() {
                let (mut lo, mut hi, mut dlo) = (f, g, d);
                while hi - lo > 1e-10 * hi {
                    let mid = 0.5 * (lo + hi);
                    let dm = self.determinant(mid);
                    if dm.signum() == dlo.signum() {
                        (lo, dlo) = (mid, dm);
                    } else {
                        hi = mid;
                    }
                }
                out.push(0.5 * (lo + hi));
            }
            (f, d) = (g, e);
        }
        out
    }
}

/// The first three frequencies at rest \[Hz\] of a linear rotor (each a degenerate x/y pair).
fn rest_frequencies(rotor: &dyn twin_modal::LinearRotor) -> [f64; 3] {
    let m = modes(rotor, 0.0).expect("modes");
    [0, 1, 2].map(|i| 0.5 * (m[2 * i].frequency_hz + m[2 * i + 1].frequency_hz))
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b) / b
}

#[test]
fn the_modal_models_match_the_exact_timoshenko_beam_on_two_bearings() {
    let spec = bench_on_bearings();
    let exact = Beam::new(&spec, true).frequencies(3);
    let exact_eb = Beam::new(&spec, false).frequencies(3);
    let fe = rest_frequencies(&FeBeam::new(&spec, 64).expect("FE"));
    let fe_eb = rest_frequencies(
        &FeBeam::new(&spec.with_beam(BeamTheory::EulerBernoulli), 64).expect("FE"),
    );
    let fe_err = [0, 1, 2].map(|i| relative(fe[i], exact[i]));
    let fe_eb_err = [0, 1, 2].map(|i| relative(fe_eb[i], exact_eb[i]));
    eprintln!("exact Timoshenko {exact:?} Hz, exact Euler–Bernoulli {exact_eb:?} Hz");
    eprintln!("FE 64 el.: {fe:?} Hz, errors {fe_err:?}; Euler–Bernoulli FE {fe_eb_err:?}");
    for i in 0..3 {
        // Measured: 9.1e-10 / 4.2e-7 / 2.4e-6 (Timoshenko), 4.1e-11 / 2.7e-8 / 1.6e-7
        // (Euler–Bernoulli).
        assert!(
            fe_err[i].abs() < 2.5e-5,
            "FE mode {}: {:e}",
            i + 1,
            fe_err[i]
        );
        assert!(
            fe_eb_err[i].abs() < 2e-6,
            "EB FE mode {}: {:e}",
            i + 1,
            fe_eb_err[i]
        );
    }
    // Shear's share, exact.
    let shear = [0, 1, 2].map(|i| relative(exact[i], exact_eb[i]));
    eprintln!("shear lowers modes 1–3 by {shear:?}");

    // The shear-corrected chain at N = 21 and at 3N: its error falls as 1/N² (odd N), so its
    // own convergence error at 21 is (f₂₁ − f₆₃)·9/8 (Richardson), against which the exact
    // Timoshenko beam is the check; and the Euler–Bernoulli chain against the exact
    // Euler–Bernoulli beam alike.
    let chain = |spec: &ShaftSpec, n| rest_frequencies(&Segmented::new(spec, n).expect("chain"));
    let spec_eb = spec.with_beam(BeamTheory::EulerBernoulli);
    let mut rows = Vec::new();
    for (beam, reference) in [(&spec, &exact), (&spec_eb, &exact_eb)] {
        let (c21, c63) = (
            chain(beam, DEFAULT_SEGMENTS),
            chain(beam, 3 * DEFAULT_SEGMENTS),
        );
        for i in 0..3 {
            let own = (c21[i] - c63[i]) * 9.0 / 8.0 / reference[i];
            let err = relative(c21[i], reference[i]);
            let limit = (c63[i] - (c21[i] - c63[i]) / 8.0 - reference[i]) / reference[i];
            eprintln!(
                "{:?} chain mode {}: {:.3} Hz, {:+.3e} from the exact beam, its own convergence \
                 error {:+.3e}, extrapolated to N → ∞ {:+.2e}",
                beam.beam,
                i + 1,
                c21[i],
                err,
                own,
                limit,
            );
            // The chain's error is its convergence error: what is left after extrapolating to
            // an infinite chain is 3.1e-3 / 1.2e-2 / 1.2e-2 of it with shear (measured; the
            // terms `ShearCompliance` leaves out), 1.7e-4 / 1.1e-3 / 4.8e-4 without.
            let (bound, timoshenko) = match beam.beam {
                BeamTheory::Timoshenko => (2.5e-2, true),
                BeamTheory::EulerBernoulli => (1e-2, false),
            };
            assert!(
                (err - own).abs() < bound * own.abs(),
                "{:?} chain mode {}",
                beam.beam,
                i + 1
            );
            // And with shear that residual is a small part of what shear does: 0.9 / 1.3 /
            // 2.2 % of it (measured).
            assert!(
                !timoshenko || limit.abs() < 5e-2 * shear[i].abs(),
                "chain mode {}: {limit:e} after extrapolation, shear {:e}",
                i + 1,
                shear[i]
            );
            if timoshenko {
                rows.push(format!(
                    "{:.3} Hz: FE {:+.1e}, chain {:+.3} % (its convergence {:+.3} %)",
                    exact[i],
                    fe_err[i],
                    100.0 * err,
                    100.0 * own
                ));
            }
        }
    }
    figure(
        "modal.timoshenko.two_bearings",
        "bench rotor on 1e8 N/m bearings at both ends, modes 1–3 at rest: the exact Timoshenko \
         beam (transfer matrices), the Timoshenko FE (64 el.) and the shear-corrected chain \
         (N = 21) relative to it",
        rows.join("; "),
    );
}

/// The derived K0 with both bearings in series, one of them different along x and y, against
/// the Euler–Bernoulli FE's static stiffness at the disc (cubic elements are exact in statics):
/// the lumped K0 is the mean of the FE's x and y compliances (measured 7.8e-12 relative, the FE solve's round-off).
#[test]
fn the_derived_k0_is_the_fe_shafts_static_stiffness_on_its_bearings() {
    let text = "preset = \"bench\"\n[disc]\nheight = 0.2\n\
                [shaft]\nbearing_stiffness = 2e5\nbearing_stiffness_y = 8e5\n\
                top_bearing_stiffness = 5e5\n";
    let scenario = Scenario::from_toml(text, "test scenario", "test").expect("scenario parses");
    let spec = RunSpec::new(&scenario, Some(ModelKind::Multibody)).expect("scenario validates");
    let k0 = spec.rig().params().shaft.lateral_stiffness;
    let fe = FeBeam::new(&twin::model::shaft_spec(spec.rig()), 28).expect("FE");
    let rotor: &dyn twin_modal::LinearRotor = &fe;
    let (k, map) = (&rotor.matrices().stiffness, rotor.lateral_map());
    assert!((map.z[map.disc] - 0.2).abs() < 1e-12, "the disc on a node");
    let cx = {
        let e = map.x.row(map.disc).transpose();
        e.dot(&k.clone().lu().solve(&e).expect("K regular"))
    };
    let cy = {
        let e = map.y.row(map.disc).transpose();
        e.dot(&k.clone().lu().solve(&e).expect("K regular"))
    };
    let mean = 2.0 / (cx + cy);
    let err = (k0 - mean) / mean;
    eprintln!(
        "K0 {k0} N/m; FE static x {} / y {} N/m, their mean compliance {mean} N/m: {err:e}",
        1.0 / cx,
        1.0 / cy
    );
    assert!(err.abs() < 7.8e-11, "{err:e}");
    // The stiffer y bearing shows: y is 4.8 % stiffer than x.
    assert!(1.0 / cy > 1.04 / cx, "the stiffer y bearing shows");
}
