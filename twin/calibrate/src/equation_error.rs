//! Formulation (a): time-domain equation-error fit of the lateral equations.
//!
//! With `Z_m = X + iY` the probe signal and `E = e^{iφ}`, the equation of
//! motion rewritten in the measured signal (module docs of
//! [`crate`]) is linear in the parameters
//!
//! ```text
//! m Z̈_m + c Ż_m + k Z_m − (k o) + U' Ë − A₀ E − A₁ Ė = 0
//! ```
//!
//! `θ = [m, c, k, U'_c, U'_s, k o_x, k o_y, (A₀, A₁)]`; real and imaginary
//! parts give two rows per sample. Known parameters move to the right-hand
//! side; `m, c, k ≥ 0` are QP bounds (Clarabel, [`crate::qp`]).
//!
//! # Derivatives
//!
//! Spectral differentiation ([`crate::spectral_derivatives`]):
//! FFT of the mirror-extended record, multiplication by `i2πf` with a
//! zero-phase raised-cosine low-pass, inverse FFT. The *same* filter is
//! applied to every column (`Z_m`, `Ż_m`, `Z̈_m`, `E`, `Ė`, `Ë`, and the
//! constant), so the filtered equation holds exactly: the low-pass removes
//! noise without biasing the fit, and the cut-off may sit just above the
//! highest 1X frequency ([`LowPass::for_max_speed`]: flat to 1.15×, zero
//! from 1.6× the top 1X frequency). For noisy records a tighter
//! pass band lowers the errors-in-variables bias (noise in `Z_m` correlates
//! with noise in `Z̈_m`); the rows lost at each end are
//! [`LowPass::edge_samples`] (`4/(stop − pass)` s). Tuning at 10 dB (bench
//! run-up, 8 seeds): band 1.15–1.6× gave worst errors k 0.11 %, c 1.2 %,
//! U 0.9 %; 2–3× biased k by +1.3 % (errors-in-variables); 0.9–1.2×
//! (below the top 1X, still unbiased thanks to the common filter) was no
//! better than the default.
//!
//! A Savitzky–Golay differentiator was not used: its polynomial passband
//! droops at the second derivative (≈1 % at 27 Hz for a 41-sample quartic
//! window at 2 kHz), which biases `k` relative to `m` by the same amount;
//! the spectral one is exact in the pass band.
//!
//! # Standard errors
//!
//! The filtered residual is band-limited to `stop_hz`, so adjacent rows are
//! correlated and its spectrum is far from flat (it is dominated by `m n̈`
//! near the stop band, while the regressors live in the 1X band), so the
//! i.i.d. formula `σ²(AᵀA)⁻¹` is wrong in both directions. The reported
//! standard errors use the Newey–West sandwich
//! ([`crate::qp::LsqSolution::robust_covariance`]) over the
//! per-sample scores with a Bartlett window of [`LowPass::edge_samples`]
//! lags.

use super::{
    check_speed_span, diagnostics, solve_layout, spectral_derivatives, to_lateral_fit,
    CalibrationError, FitSpec, LateralFit, Layout, LowPass, Result, RunoutModel,
};
use crate::layout::LayoutGram;
use crate::passes::{
    for_each_block, Block, InMemory, RecordPasses, SpeedSpan, DEFAULT_BLOCK_SAMPLES,
};
use crate::NeweyWest;
use rustfft::num_complex::Complex64;
use std::time::Instant;
use twin_signal::probes::ProbeRecord;

/// Samples left out around contact: those within `guard_s` of any sample whose distance from the
/// record's mean position exceeds `radius` (as [`crate::contact_fit::contact_free_mask`] marks
/// them, found block by block).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactExclusion {
    /// Radius about the record's mean `x + iy` above which a sample counts as in contact \[m\].
    pub radius: f64,
    /// Guard band on each side of a sample in contact \[s\].
    pub guard_s: f64,
}

/// Options of [`fit_equation_error`].
#[derive(Debug, Clone, PartialEq)]
pub struct EquationErrorOptions {
    /// Low-pass of the spectral differentiator; `None` =
    /// [`LowPass::for_max_speed`] of the record's highest speed.
    pub lowpass: Option<LowPass>,
    /// Samples dropped at each end; `None` = [`LowPass::edge_samples`].
    pub edge_samples: Option<usize>,
    /// Probe run-out model.
    pub runout: RunoutModel,
    /// Samples to use (`true` = use); `None` = all. Rows near excluded
    /// samples are *not* excluded automatically: mark a guard band
    /// (e.g. [`crate::contact_fit::contact_free_mask`]).
    pub mask: Option<Vec<bool>>,
    /// Samples to leave out around contact episodes, found as the record is read (the bounded
    /// alternative to a `mask`; both may be given).
    pub exclude_contact: Option<ContactExclusion>,
    /// Samples per block of the spectral differentiator; `None` =
    /// [`DEFAULT_BLOCK_SAMPLES`] or ten margins (the edge and the contact guard), whichever is
    /// more. A record no longer than a block is differentiated whole.
    pub block_samples: Option<usize>,
    /// Relative speed span `(max − min)/mean` below which the record counts
    /// as one-speed (default 0.05).
    pub single_speed_span: f64,
    /// Largest accepted scaled condition number (default 1e8; well-posed fits of the bench rotor are 3 to 1e4).
    pub max_condition: f64,
}

impl Default for EquationErrorOptions {
    fn default() -> Self {
        Self {
            lowpass: None,
            edge_samples: None,
            runout: RunoutModel::None,
            mask: None,
            exclude_contact: None,
            block_samples: None,
            single_speed_span: 0.05,
            max_condition: 1e8,
        }
    }
}

/// Fit the lateral parameters by equation error (formulation a).
///
/// Returns the parameters with standard errors, the probe offsets (and
/// run-out with [`RunoutModel::OncePerRev`]) and diagnostics. Errors:
/// [`CalibrationError::ScaleNotIdentifiable`] when nothing fixes the scale,
/// [`CalibrationError::MassStiffnessAtOneSpeed`] /
/// [`CalibrationError::NotIdentifiable`] on a one-speed record,
/// [`CalibrationError::IllConditioned`] above `max_condition`, range errors
/// for bad options.
pub fn fit_equation_error(
    rec: &ProbeRecord,
    spec: &FitSpec,
    opts: &EquationErrorOptions,
) -> Result<LateralFit> {
    fit_equation_error_passes(&InMemory::new(rec)?, spec, opts)
}

/// [`fit_equation_error`] over a record read in passes ([`RecordPasses`]: a
/// [`crate::ProbeFile`] streams its CSV): two passes, the first accumulating the normal
/// equations block by block, the second the residual's Newey–West scores; memory bounded by the
/// block, whatever the record's length.
pub fn fit_equation_error_passes(
    rec: &dyn RecordPasses,
    spec: &FitSpec,
    opts: &EquationErrorOptions,
) -> Result<LateralFit> {
    let start = Instant::now();
    let known = spec.resolve()?;
    if !(opts.single_speed_span.is_finite() && opts.single_speed_span >= 0.0) {
        return Err(super::out_of_range(
            "EquationErrorOptions::single_speed_span",
            opts.single_speed_span,
            "[0, inf)",
        ));
    }
    if !(opts.max_condition > 1.0) {
        return Err(super::out_of_range(
            "EquationErrorOptions::max_condition",
            opts.max_condition,
            "(1, inf]",
        ));
    }
    let info = *rec.info();
    let (n, dt) = (info.samples, info.dt);
    if let Some(m) = &opts.mask {
        if m.len() != n {
            return Err(CalibrationError::Length {
                field: "EquationErrorOptions::mask",
                value: m.len(),
                allowed: format!("{n} (the record length)"),
            });
        }
    }
    let guard = match opts.exclude_contact {
        Some(c) => {
            if !(c.radius.is_finite() && c.radius > 0.0) {
                return Err(super::out_of_range(
                    "ContactExclusion::radius",
                    c.radius,
                    "(0, inf) m",
                ));
            }
            if !(c.guard_s.is_finite() && c.guard_s >= 0.0) {
                return Err(super::out_of_range(
                    "ContactExclusion::guard_s",
                    c.guard_s,
                    "[0, inf) s",
                ));
            }
            (c.guard_s / dt).ceil() as usize
        }
        None => 0,
    };
    let max_speed = info.max_abs_speed();
    if max_speed <= 0.0 {
        return Err(super::out_of_range(
            "record max |speed|",
            max_speed,
            "(0, inf) rad/s (the rotor must turn)",
        ));
    }
    let lp = opts
        .lowpass
        .unwrap_or_else(|| LowPass::for_max_speed(max_speed));
    let edge = opts.edge_samples.unwrap_or_else(|| lp.edge_samples(dt));
    let layout = Layout::new(&known, true, opts.runout)?;
    let p = layout.len();
    let margin = edge.max(guard);
    let block = opts
        .block_samples
        .unwrap_or(DEFAULT_BLOCK_SAMPLES.max(10 * margin));
    let rows_of = |b: &Block<'_>| -> Vec<usize> {
        let over: Option<Vec<usize>> = opts.exclude_contact.map(|c| {
            // running count of the block's samples in contact
            let mut count = Vec::with_capacity(b.z.len() + 1);
            count.push(0usize);
            for z in b.z {
                let last = count[count.len() - 1];
                count.push(last + usize::from((z - info.mean_z).norm() > c.radius));
            }
            count
        });
        b.rows
            .clone()
            .filter(|&i| opts.mask.as_ref().is_none_or(|m| m[b.start + i]))
            .filter(|&i| {
                over.as_ref().is_none_or(|c| {
                    let (lo, hi) = (i.saturating_sub(guard), (i + guard + 1).min(b.z.len()));
                    c[hi] == c[lo]
                })
            })
            .collect()
    };
    // Pass 1: the normal equations.
    let mut total = LayoutGram::new(p);
    let mut span = SpeedSpan::default();
    let (mut re, mut im) = (vec![0.0; p], vec![0.0; p]);
    for_each_block(rec, block, margin, edge, &mut |b| {
        let rows = rows_of(b);
        if rows.is_empty() {
            return Ok(());
        }
        let d = BlockDerivatives::of(b, dt, &lp)?;
        let mut g = LayoutGram::new(p);
        for i in rows {
            span.push(b.speed[i]);
            d.rows(&layout, i, &mut re, &mut im);
            g.add_row(&re);
            g.add_row(&im);
        }
        total.add(&g);
        Ok(())
    })?;
    let used = total.rows / 2;
    if used < 4 * p {
        return Err(CalibrationError::RecordTooShort {
            used,
            edge: margin,
            required: 4 * p,
        });
    }
    check_speed_span(&known, &span, opts.single_speed_span)?;
    let mut asm = solve_layout(&layout, &total, opts.max_condition)?;
    // Pass 2: the residual's scores, for the Newey–West covariance.
    let lag = lp.edge_samples(dt);
    let mut nw = NeweyWest::new(asm.free.len(), lag.min(used - 1));
    let mut rss = 0.0;
    let mut score = vec![0.0; asm.free.len()];
    for_each_block(rec, block, margin, edge, &mut |b| {
        let rows = rows_of(b);
        if rows.is_empty() {
            return Ok(());
        }
        let d = BlockDerivatives::of(b, dt, &lp)?;
        for i in rows {
            d.rows(&layout, i, &mut re, &mut im);
            score.iter_mut().for_each(|v| *v = 0.0);
            let r_re = asm.add_score(&re, &mut score);
            let r_im = asm.add_score(&im, &mut score);
            rss += r_re * r_re + r_im * r_im;
            nw.push(&score);
        }
        Ok(())
    })?;
    asm.set_robust(&nw, rss)?;
    let diag = diagnostics(
        &layout,
        &asm,
        format!("Newey-West HAC, Bartlett, {lag} lags (samples), 2 rows per sample"),
        0.0,
    );
    let mut fit = to_lateral_fit(&layout, &asm, diag);
    fit.diagnostics.elapsed_s = start.elapsed().as_secs_f64();
    Ok(fit)
}

/// The filtered signal, the filtered `e^{iφ}` and their first two derivatives over one block.
struct BlockDerivatives {
    z: [Vec<Complex64>; 3],
    e: [Vec<Complex64>; 3],
}

impl BlockDerivatives {
    fn of(b: &Block<'_>, dt: f64, lp: &LowPass) -> Result<Self> {
        Ok(Self {
            z: spectral_derivatives(b.z, dt, lp)?,
            e: spectral_derivatives(b.e, dt, lp)?,
        })
    }

    /// The real and the imaginary row of sample `i` over the layout's columns: a complex
    /// parameter `p = a + ib` times a coefficient `v` gives `a v_r − b v_i` (real row) and
    /// `a v_i + b v_r` (imaginary row).
    fn rows(&self, layout: &Layout, i: usize, re: &mut [f64], im: &mut [f64]) {
        let [z0, z1, z2] = [self.z[0][i], self.z[1][i], self.z[2][i]];
        let [e0, e1, e2] = [self.e[0][i], self.e[1][i], self.e[2][i]];
        let mut put = |j: usize, r: f64, m: f64| {
            re[j] = r;
            im[j] = m;
        };
        put(0, z2.re, z2.im);
        put(1, z1.re, z1.im);
        put(2, z0.re, z0.im);
        // + U' Ë
        put(3, e2.re, e2.im);
        put(4, -e2.im, e2.re);
        // − (k o)
        put(5, -1.0, 0.0);
        put(6, 0.0, -1.0);
        if layout.has_runout {
            // − A0 E − A1 Ė
            put(7, -e0.re, -e0.im);
            put(8, e0.im, -e0.re);
            put(9, -e1.re, -e1.im);
            put(10, e1.im, -e1.re);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::testkit::*;
    use super::super::*;
    use super::*;

    fn run(rec: &ProbeRecord, opts: &EquationErrorOptions, label: &str) -> LateralFit {
        let p = bench_params();
        let fit = fit_equation_error(rec, &FitSpec::mass_known(p.mass), opts).unwrap();
        let f = &fit.params;
        println!(
            "[a] {label}: k {:+.3} % (±{:.3}), c {:+.3} % (±{:.3}), U {:+.3} % (±{:.3}), beta {:+.4} rad, offsets ({:.2}, {:.2}) um, cond {:.3e} scaled {:.3e}, {:.1} ms",
            pct(f.stiffness, p.stiffness),
            100.0 * fit.std_errors.stiffness / p.stiffness,
            pct(f.damping, p.damping),
            100.0 * fit.std_errors.damping / p.damping,
            pct(f.unbalance, p.unbalance),
            100.0 * fit.std_errors.unbalance / p.unbalance,
            f.unbalance_phase - p.unbalance_phase,
            fit.probe.offset_x * 1e6,
            fit.probe.offset_y * 1e6,
            fit.diagnostics.condition_number,
            fit.diagnostics.scaled_condition_number,
            fit.diagnostics.elapsed_s * 1e3
        );
        fit
    }

    fn probe() -> ProbeErrors {
        ProbeErrors {
            offset_x: 80e-6,
            offset_y: -45e-6,
            ..Default::default()
        }
    }

    #[test]
    fn runup_30db_and_10db() {
        let p = bench_params();
        let clean = runup(&p, 1600.0, 8.0, None, probe());
        for (snr, tol, seed) in [(30.0, 2.0, 11u64), (10.0, 5.0, 12u64)] {
            let rec = add_noise(&clean, snr, seed);
            let fit = run(&rec, &EquationErrorOptions::default(), &format!("{snr} dB"));
            let f = fit.params;
            assert!(pct(f.stiffness, p.stiffness).abs() < tol);
            assert!(pct(f.damping, p.damping).abs() < tol);
            assert!(pct(f.unbalance, p.unbalance).abs() < tol);
            // timing is asserted in optimised builds only
            assert!(cfg!(debug_assertions) || fit.diagnostics.elapsed_s < 1.0);
            // rerun the model with the fitted parameters
            let prof = SpeedProfile::from_record(&rec);
            let opts = SimulationOptions {
                dt: rec.dt,
                samples: rec.len(),
                substeps: 10,
                initial: [0.0; 4],
                casing: None,
                probe: fit.probe,
            };
            let sim = simulate(&f, &prof, &opts).unwrap();
            let rr_clean = relative_rms(&sim, &clean).unwrap();
            let rr_noisy = relative_rms(&sim, &rec).unwrap();
            println!(
                "[a] {snr} dB rerun: relative RMS vs clean {:.4}, vs noisy record {:.4}",
                rr_clean, rr_noisy
            );
            assert!(rr_clean < 0.05);
        }
    }

    #[test]
    fn blocks_and_the_file_agree_with_the_whole_record() {
        let p = bench_params();
        let rec = add_noise(&runup(&p, 1600.0, 8.0, None, probe()), 30.0, 11);
        let spec = FitSpec::mass_known(p.mass);
        let whole = fit_equation_error(&rec, &spec, &EquationErrorOptions::default()).unwrap();
        // Blocks of 2680 samples (4 edges + 16) over 16 000: 8 blocks.
        let blocks = EquationErrorOptions {
            block_samples: Some(1),
            ..Default::default()
        };
        let cut = fit_equation_error(&rec, &spec, &blocks).unwrap();
        let (a, b) = (&whole.params, &cut.params);
        let (sa, sb) = (&whole.std_errors, &cut.std_errors);
        let dev = [
            (a.stiffness - b.stiffness) / sa.stiffness,
            (a.damping - b.damping) / sa.damping,
            (a.unbalance - b.unbalance) / sa.unbalance,
        ];
        let se = [
            sb.stiffness / sa.stiffness - 1.0,
            sb.damping / sa.damping - 1.0,
            sb.unbalance / sa.unbalance - 1.0,
        ];
        println!("[a] 8 blocks vs whole: estimates differ by {dev:?} standard errors, standard errors by {se:?} relative; {} vs {} rows", cut.diagnostics.rows, whole.diagnostics.rows);
        assert_eq!(cut.diagnostics.rows, whole.diagnostics.rows);
        // measured 0.022, 0.013, 0.012 standard errors; standard errors within 0.0075 relative
        assert!(dev.iter().all(|d| d.abs() < 0.1), "{dev:?}");
        assert!(se.iter().all(|d| d.abs() < 0.05), "{se:?}");
        // Noise-free, each block's filtered equation holds as the whole record's does.
        let clean = runup(&p, 1600.0, 8.0, None, probe());
        let exact = fit_equation_error(&clean, &spec, &blocks).unwrap().params;
        let err = [
            pct(exact.stiffness, p.stiffness),
            pct(exact.damping, p.damping),
            pct(exact.unbalance, p.unbalance),
        ];
        println!("[a] noise-free in 8 blocks: k, c, U off by {err:?} %");
        // measured 1.4e-3 % at most
        assert!(err.iter().all(|e| e.abs() < 0.015), "{err:?}");

        // The same record as a CSV file, read in two passes: the in-memory fit to rounding.
        let path = std::env::temp_dir().join(format!("calibrate-ee-{}.csv", std::process::id()));
        let mut text = String::from("time,x,y,speed_rad_s\n");
        let speed = rec.speed_rad_s.as_deref().unwrap();
        for i in 0..rec.len() {
            text.push_str(&format!(
                "{},{},{},{}\n",
                rec.time[i], rec.x[i], rec.y[i], speed[i]
            ));
        }
        std::fs::write(&path, text).unwrap();
        let file = crate::ProbeFile::open(&path, Default::default()).unwrap();
        let from_file = fit_equation_error_passes(&file, &spec, &EquationErrorOptions::default());
        std::fs::remove_file(&path).unwrap();
        let from_file = from_file.unwrap();
        let rel = (from_file.params.stiffness / a.stiffness - 1.0)
            .abs()
            .max((from_file.params.damping / a.damping - 1.0).abs())
            .max((from_file.std_errors.damping / sa.damping - 1.0).abs());
        println!("[a] from the CSV file vs in memory: {rel:.1e} relative");
        // measured 0 (the file's times are the record's to the last digit)
        assert!(rel < 1e-12, "{rel:e}");
    }

    #[test]
    fn noise_free_is_exact() {
        let p = bench_params();
        let rec = runup(&p, 1600.0, 8.0, None, probe());
        let fit = run(&rec, &EquationErrorOptions::default(), "noise-free");
        assert!(pct(fit.params.stiffness, p.stiffness).abs() < 0.05);
        assert!(pct(fit.params.damping, p.damping).abs() < 0.2);
        assert!(pct(fit.params.unbalance, p.unbalance).abs() < 0.05);
        assert!((fit.probe.offset_x - 80e-6).abs() < 1e-7);
    }

    #[test]
    fn runout_model() {
        let p = bench_params();
        let pr = ProbeErrors {
            runout_c: 12e-6,
            runout_s: -7e-6,
            ..probe()
        };
        let rec = add_noise(&runup(&p, 1600.0, 8.0, None, pr), 30.0, 21);
        let opts = EquationErrorOptions {
            runout: RunoutModel::OncePerRev,
            ..Default::default()
        };
        let fit = run(&rec, &opts, "30 dB + 14 um run-out, modelled");
        println!(
            "[a] run-out fitted ({:.2}, {:.2}) um, true (12, -7)",
            fit.probe.runout_c * 1e6,
            fit.probe.runout_s * 1e6
        );
        assert!(pct(fit.params.stiffness, p.stiffness).abs() < 2.0);
        assert!(pct(fit.params.damping, p.damping).abs() < 2.0);
        assert!(pct(fit.params.unbalance, p.unbalance).abs() < 2.0);
        let _ = run(
            &rec,
            &EquationErrorOptions::default(),
            "30 dB + 14 um run-out, NOT modelled",
        );
    }

    #[test]
    fn other_known_parameters() {
        let p = bench_params();
        let rec = add_noise(&runup(&p, 1600.0, 8.0, None, probe()), 30.0, 13);
        let o = EquationErrorOptions::default();
        let spec = FitSpec::free().with(Known::Unbalance {
            magnitude: p.unbalance,
            phase: p.unbalance_phase,
        });
        let f = fit_equation_error(&rec, &spec, &o).unwrap();
        println!(
            "[a] 30 dB, U known: m {:+.3} %, k {:+.3} %, c {:+.3} %",
            pct(f.params.mass, p.mass),
            pct(f.params.stiffness, p.stiffness),
            pct(f.params.damping, p.damping)
        );
        assert!(pct(f.params.mass, p.mass).abs() < 2.0);
        assert!(pct(f.params.stiffness, p.stiffness).abs() < 2.0);
        assert!(pct(f.params.damping, p.damping).abs() < 2.0);
        let f = fit_equation_error(
            &rec,
            &FitSpec::free().with(Known::Stiffness(p.stiffness)),
            &o,
        )
        .unwrap();
        println!(
            "[a] 30 dB, k known: m {:+.3} %, c {:+.3} %, U {:+.3} %",
            pct(f.params.mass, p.mass),
            pct(f.params.damping, p.damping),
            pct(f.params.unbalance, p.unbalance)
        );
        assert!(pct(f.params.mass, p.mass).abs() < 2.0);
        assert!(pct(f.params.damping, p.damping).abs() < 2.0);
        assert!(pct(f.params.unbalance, p.unbalance).abs() < 2.0);
        // a known unbalance cannot be combined with the run-out model
        let o2 = EquationErrorOptions {
            runout: RunoutModel::OncePerRev,
            ..Default::default()
        };
        assert!(matches!(
            fit_equation_error(&rec, &spec, &o2),
            Err(CalibrationError::Unsupported(_))
        ));
        // duplicate known
        let dup = FitSpec::mass_known(1.0).with(Known::Mass(2.0));
        assert!(matches!(
            fit_equation_error(&rec, &dup, &o),
            Err(CalibrationError::DuplicateKnown("mass"))
        ));
    }

    #[test]
    fn ill_posed_requests() {
        let p = bench_params();
        let rec = runup(&p, 1600.0, 8.0, None, probe());
        // nothing fixed
        let e = fit_equation_error(&rec, &FitSpec::free(), &EquationErrorOptions::default())
            .unwrap_err();
        println!("[a] free spec: {e}");
        assert!(matches!(e, CalibrationError::ScaleNotIdentifiable { .. }));
        assert!(e.to_string().contains("mass") && e.to_string().contains("stiffness"));
        // one speed, 1200 rpm steady
        let w = 1200.0 * RPM;
        // start on the steady-state orbit so that no transient is present
        let zs = p.unbalance_vector() * w * w
            / Complex64::new(p.stiffness - p.mass * w * w, p.damping * w);
        let vs = zs * Complex64::new(0.0, w);
        let opts = SimulationOptions {
            dt: 1.0 / FS,
            samples: 10000,
            substeps: 10,
            initial: [zs.re, zs.im, vs.re, vs.im],
            casing: None,
            probe: probe(),
        };
        let clean_steady = simulate(&p, &SpeedProfile::Constant(w), &opts).unwrap();
        let steady = add_noise(&clean_steady, 30.0, 5);
        let spec = FitSpec::free().with(Known::Unbalance {
            magnitude: p.unbalance,
            phase: p.unbalance_phase,
        });
        let e = fit_equation_error(&steady, &spec, &EquationErrorOptions::default()).unwrap_err();
        println!("[a] one speed, mass+stiffness free: {e}");
        assert!(matches!(
            e,
            CalibrationError::MassStiffnessAtOneSpeed { .. }
        ));
        assert!(e
            .to_string()
            .contains("mass and stiffness cannot both be identified from a record at one speed"));
        let e = fit_equation_error(
            &steady,
            &FitSpec::mass_known(p.mass),
            &EquationErrorOptions::default(),
        )
        .unwrap_err();
        println!("[a] one speed, mass known, unbalance free: {e}");
        assert!(matches!(e, CalibrationError::NotIdentifiable { .. }));
        // with the unbalance and the mass known it is fine
        let fit = fit_equation_error(
            &steady,
            &spec.with(Known::Mass(p.mass)),
            &EquationErrorOptions::default(),
        )
        .unwrap();
        println!(
            "[a] one speed, U and m known: k {:+.3} %, c {:+.3} %",
            pct(fit.params.stiffness, p.stiffness),
            pct(fit.params.damping, p.damping)
        );
        // with the span check disabled, the conditioning check catches it (noise-free)
        let o = EquationErrorOptions {
            single_speed_span: 0.0,
            ..Default::default()
        };
        let r = fit_equation_error(
            &clean_steady,
            &FitSpec::free().with(Known::Unbalance {
                magnitude: p.unbalance,
                phase: p.unbalance_phase,
            }),
            &o,
        );
        println!(
            "[a] one speed, span check off, noise-free: {:?}",
            r.as_ref().map(|f| f.diagnostics.scaled_condition_number)
        );
        assert!(matches!(r, Err(CalibrationError::IllConditioned { .. })));
    }
}
