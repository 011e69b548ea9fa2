//! Formulation (b): 1X complex response over a run-up, fitted by
//! Sanathanan–Koerner (SK) iterations.
//!
//! # 1X extraction ([`extract_1x`])
//!
//! The record is cut into consecutive, non-overlapping windows of
//! `revolutions_per_bin` revolutions (by the integrated tachometer angle φ)
//! starting where the speed first exceeds `min_speed`. In each window a
//! complex least-squares fit
//!
//! ```text
//! X + iY ≈ (a₀ + a₁ τ + a₂ τ² + a₃ τ³) e^{iφ} + o,   τ = (t − t_c)/h ∈ [−1, 1]
//! ```
//!
//! (polynomial order `envelope_order`, default 3) gives the 1X amplitude at
//! the window centre `Z = a₀` \[m\], the envelope rates `Ż_env = a₁/h`,
//! `Z̈_env = 2a₂/h²` (used by the sweep correction), and the window's offset
//! `o`; the speed is fitted linearly in the window (`Ω`, `Ω̇` at the
//! centre). The bin weight is `1/SE(a₀)` for unit noise.
//!
//! Window choice (bench rotor, run-up 0→1600 rpm in 8 s, m known): the
//! window must be short against the envelope's time scale `1/(ζω_n)`
//! (0.25 s) for the polynomial to hold, and long for noise. Noise-free,
//! the cubic envelope is unbiased to < 0.02 % up to 6 revolutions (the
//! quadratic one biases `c` by +1.8 % at 4 revolutions); at 10 dB the
//! scatter of `c` over 8 seeds was worst 1.9 % at 8 revolutions/cubic
//! against 5–8 % at 3–4 revolutions; 16 revolutions breaks the cubic
//! (+10 %). Default: 8 revolutions (0.36 s at the critical), cubic.
//!
//! # Model and SK iteration ([`fit_frequency`])
//!
//! Quasi-steady (`sweep_correction = false`) — exactly the steady-state Jeffcott model
//!
//! ```text
//! Z(Ω) = U Ω² / (k − mΩ² + i c Ω),           U = m_u e·e^{iβ}
//! ```
//!
//! A run-up through a lightly damped critical is not quasi-steady: with
//! `Z(t) = A(t) e^{iφ}` the envelope obeys exactly
//!
//! ```text
//! m Ä + (2imΩ + c) Ȧ + (k − mΩ² + icΩ + imΩ̇) A = U (Ω² − iΩ̇)
//! ```
//!
//! and for the bench rotor run up 0→1600 rpm in 8 s (`Ω̇/ω_n² ≈ ζ²`) the
//! quasi-steady model is biased by several per cent. `sweep_correction =
//! true` (default) uses this envelope equation with the measured `Ȧ`, `Ä`;
//! it is still linear in `(m, c, k, U)`.
//!
//! Each SK iteration minimises `Σ_j |w_j e_j(θ)|²` with `e_j` the complex
//! equation error above (`D_j Z_j − N_j`), `w_j = (1/SE_j) / |D_j(θ_prev)|`
//! (`D_j = k − mΩ_j² + icΩ_j (+ imΩ̇_j)`; 1 in the first iteration, i.e.
//! Levy's fit), as a bounded QP (`m, c, k ≥ 0`). The iteration stops when
//! the relative change of each of `k, m, c, |U|` is below `tolerance`
//! (default 1e-10; the QP's exact polish makes this reachable); the
//! nuisance parameters follow from them. Run-out
//! ([`RunoutModel::OncePerRev`]) adds `R k + iΩ R c` to the numerator,
//! linearised as in the module docs of [`crate`]; after the first
//! iteration `A₁ = R c` is tied to `A₀ = R k` through the previous iterate's
//! `c/k`, which removes the two redundant unknowns. Offsets are the
//! weighted mean of the window offsets (SE from their scatter).

use super::{
    check_speed_span, diagnostics, solve_columns, to_lateral_fit, CalibrationError, FitSpec,
    LateralFit, Layout, Result, RunoutModel,
};
use crate::passes::{InMemory, RecordPasses};
use nalgebra::DVector;
use rustfft::num_complex::Complex64;
use std::f64::consts::PI;
use std::time::Instant;
use twin_signal::probes::ProbeRecord;

/// Options of [`extract_1x`] and [`fit_frequency`].
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyFitOptions {
    /// Revolutions per window (> 0, default 8).
    pub revolutions_per_bin: f64,
    /// Lowest speed used \[rad/s\]; `None` = 10 % of the record's top speed.
    pub min_speed: Option<f64>,
    /// Envelope polynomial order in a window, 0..=3 (default 3).
    pub envelope_order: usize,
    /// Use the exact envelope equation instead of the quasi-steady model
    /// (default true; needs `envelope_order >= 1`).
    pub sweep_correction: bool,
    /// Probe run-out model.
    pub runout: RunoutModel,
    /// SK relative change tolerance (default 1e-10).
    pub tolerance: f64,
    /// SK iteration limit (default 200).
    pub max_iterations: usize,
    /// Relative bin-speed span below which the record counts as one-speed
    /// (default 0.05).
    pub single_speed_span: f64,
    /// Largest accepted scaled condition number (default 1e8; well-posed fits of the bench rotor are 3 to 1e4).
    pub max_condition: f64,
}

impl Default for FrequencyFitOptions {
    fn default() -> Self {
        Self {
            revolutions_per_bin: 8.0,
            min_speed: None,
            envelope_order: 3,
            sweep_correction: true,
            runout: RunoutModel::None,
            tolerance: 1e-10,
            max_iterations: 200,
            single_speed_span: 0.05,
            max_condition: 1e8,
        }
    }
}

/// One speed bin of the 1X response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OneXBin {
    /// Window centre time \[s\].
    pub t_center: f64,
    /// Speed at the centre \[rad/s\].
    pub speed: f64,
    /// Speed rate \[rad/s²\].
    pub accel: f64,
    /// Complex 1X amplitude at the centre \[m\] (forward, `Z e^{iφ}`).
    pub z: Complex64,
    /// Envelope rate \[m/s\].
    pub dz: Complex64,
    /// Envelope second derivative \[m/s²\].
    pub ddz: Complex64,
    /// Window offset \[m\].
    pub offset: Complex64,
    /// Samples in the window.
    pub samples: usize,
    /// `SE(z)` for unit sample noise (relative precision of the bin).
    pub unit_se: f64,
    /// RMS of the window fit residual \[m\].
    pub residual_rms: f64,
}

/// Result of [`fit_frequency`].
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyFit {
    /// Parameters, standard errors, offsets, diagnostics.
    pub fit: LateralFit,
    /// The 1X bins used.
    pub bins: Vec<OneXBin>,
    /// SK iterations run.
    pub iterations: usize,
    /// Relative change of the last iteration.
    pub last_change: f64,
    /// Wall time of the 1X extraction \[s\] (included in `fit.diagnostics.elapsed_s`).
    pub extraction_s: f64,
}

/// Solve a small complex linear system by Gaussian elimination with partial
/// pivoting; `None` if singular.
fn complex_solve(mut a: Vec<Vec<Complex64>>, mut b: Vec<Complex64>) -> Option<Vec<Complex64>> {
    let n = b.len();
    for col in 0..n {
        let piv = (col..n).max_by(|&i, &j| a[i][col].norm().total_cmp(&a[j][col].norm()))?;
        if a[piv][col].norm() == 0.0 || !a[piv][col].norm().is_finite() {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        for r in col + 1..n {
            let f = a[r][col] / a[col][col];
            for c in col..n {
                let v = a[col][c];
                a[r][c] -= f * v;
            }
            let v = b[col];
            b[r] -= f * v;
        }
    }
    let mut x = vec![Complex64::new(0.0, 0.0); n];
    for r in (0..n).rev() {
        let mut s = b[r];
        for c in r + 1..n {
            s -= a[r][c] * x[c];
        }
        x[r] = s / a[r][r];
    }
    Some(x)
}

fn validate(opts: &FrequencyFitOptions) -> Result<()> {
    if !(opts.revolutions_per_bin.is_finite() && opts.revolutions_per_bin > 0.0) {
        return Err(super::out_of_range(
            "FrequencyFitOptions::revolutions_per_bin",
            opts.revolutions_per_bin,
            "(0, inf) revolutions",
        ));
    }
    if opts.envelope_order > 3 {
        return Err(super::out_of_range(
            "FrequencyFitOptions::envelope_order",
            opts.envelope_order as f64,
            "0, 1, 2 or 3",
        ));
    }
    if opts.sweep_correction && opts.envelope_order == 0 {
        return Err(super::out_of_range(
            "FrequencyFitOptions::envelope_order",
            0.0,
            "1 or 2 when sweep_correction is on",
        ));
    }
    if !(opts.tolerance > 0.0 && opts.tolerance < 1.0) {
        return Err(super::out_of_range(
            "FrequencyFitOptions::tolerance",
            opts.tolerance,
            "(0, 1)",
        ));
    }
    if opts.max_iterations == 0 {
        return Err(super::out_of_range(
            "FrequencyFitOptions::max_iterations",
            0.0,
            "[1, inf)",
        ));
    }
    if let Some(s) = opts.min_speed {
        if !(s.is_finite() && s > 0.0) {
            return Err(super::out_of_range(
                "FrequencyFitOptions::min_speed",
                s,
                "(0, inf) rad/s",
            ));
        }
    }
    if !(opts.single_speed_span.is_finite() && opts.single_speed_span >= 0.0) {
        return Err(super::out_of_range(
            "FrequencyFitOptions::single_speed_span",
            opts.single_speed_span,
            "[0, inf)",
        ));
    }
    if !(opts.max_condition > 1.0) {
        return Err(super::out_of_range(
            "FrequencyFitOptions::max_condition",
            opts.max_condition,
            "(1, inf]",
        ));
    }
    Ok(())
}

/// Extract the 1X complex response per speed bin (see module docs).
/// Positive (counter-clockwise) speed is assumed.
pub fn extract_1x(rec: &ProbeRecord, opts: &FrequencyFitOptions) -> Result<Vec<OneXBin>> {
    extract_1x_passes(&InMemory::new(rec)?, opts)
}

/// [`extract_1x`] in one pass over a record read in passes (a [`crate::ProbeFile`] streams its
/// CSV), holding one window (`revolutions_per_bin` revolutions at the lowest speed used) and the
/// bins (one per window, about 150 bytes each: 1.1 MB for an hour at 1600 rpm).
pub fn extract_1x_passes(
    rec: &dyn RecordPasses,
    opts: &FrequencyFitOptions,
) -> Result<Vec<OneXBin>> {
    validate(opts)?;
    let info = *rec.info();
    let dt = info.dt;
    let max_speed = info.speed_range[1];
    if max_speed <= 0.0 {
        return Err(super::out_of_range(
            "record max speed",
            max_speed,
            "(0, inf) rad/s (forward rotation)",
        ));
    }
    let min_speed = opts.min_speed.unwrap_or(0.1 * max_speed);
    if min_speed > max_speed {
        return Err(super::out_of_range(
            "FrequencyFitOptions::min_speed",
            min_speed,
            &format!("(0, {max_speed}] rad/s (the record's top speed)"),
        ));
    }
    let nb = opts.envelope_order + 2; // envelope coefficients + offset
    let span = 2.0 * PI * opts.revolutions_per_bin;
    let mut bins = Vec::new();
    // The current window from its first sample i0: (index, φ, z, speed).
    let mut window: Vec<(usize, f64, Complex64, f64)> = Vec::new();
    let (mut phase, mut prev) = (0.0f64, 0.0f64);
    rec.pass(&mut |i, x, y, s| {
        if i > 0 {
            phase += 0.5 * (prev + s) * dt;
        }
        prev = s;
        let sample = (i, phase, Complex64::new(x, y), s);
        match window.first() {
            None if s >= min_speed => window.push(sample),
            None => {}
            Some(&(_, phi0, _, _)) if phase - phi0 < span => window.push(sample),
            Some(_) => {
                if let Some(bin) = window_bin(&window, nb, min_speed, dt, info.t0, opts)? {
                    bins.push(bin);
                }
                window.clear();
                window.push(sample);
            }
        }
        Ok(())
    })?;
    Ok(bins)
}

/// The 1X bin of one window (`None` when the speed dips below `min_speed` in it).
fn window_bin(
    window: &[(usize, f64, Complex64, f64)],
    nb: usize,
    min_speed: f64,
    dt: f64,
    t0: f64,
    opts: &FrequencyFitOptions,
) -> Result<Option<OneXBin>> {
    let w = window.len();
    if w < 4 * nb {
        return Err(CalibrationError::TooFewSamples {
            field: "samples per 1X window (raise revolutions_per_bin)",
            value: w,
            required: 4 * nb,
        });
    }
    if window.iter().any(|s| s.3 < min_speed) {
        // a dip below min_speed (run-down / stop): skip the window
        return Ok(None);
    }
    let time = |i: usize| i as f64 * dt;
    let (first, last) = (window[0].0, window[w - 1].0);
    let tc = 0.5 * (time(first) + time(last));
    let h = 0.5 * (time(last) - time(first));
    let mut g = vec![vec![Complex64::new(0.0, 0.0); nb]; nb];
    let mut rhs = vec![Complex64::new(0.0, 0.0); nb];
    let mut basis = vec![Complex64::new(0.0, 0.0); nb];
    let (mut s0, mut s1, mut s2, mut sw, mut swt) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(i, phi, z, sp) in window {
        let tau = (time(i) - tc) / h;
        let e = Complex64::from_polar(1.0, phi);
        let mut tp = 1.0;
        for bj in basis.iter_mut().take(nb - 1) {
            *bj = e * tp;
            tp *= tau;
        }
        basis[nb - 1] = Complex64::new(1.0, 0.0);
        for r in 0..nb {
            let cr = basis[r].conj();
            for c in 0..nb {
                g[r][c] += cr * basis[c];
            }
            rhs[r] += cr * z;
        }
        s0 += 1.0;
        s1 += tau;
        s2 += tau * tau;
        sw += sp;
        swt += sp * tau;
    }
    let singular = || CalibrationError::NotIdentifiable {
        parameters: "1X amplitude and offset".into(),
        reason: format!("singular window fit at t = {:.4} s", t0 + tc),
    };
    let coef = complex_solve(g.clone(), rhs).ok_or_else(singular)?;
    let mut e0 = vec![Complex64::new(0.0, 0.0); nb];
    e0[0] = Complex64::new(1.0, 0.0);
    let ginv0 = complex_solve(g, e0).ok_or_else(singular)?;
    let unit_se = ginv0[0].re.max(0.0).sqrt();
    // residual
    let mut rss = 0.0;
    for &(i, phi, z, _) in window {
        let tau = (time(i) - tc) / h;
        let e = Complex64::from_polar(1.0, phi);
        let mut env = Complex64::new(0.0, 0.0);
        let mut tp = 1.0;
        for cj in coef.iter().take(nb - 1) {
            env += cj * tp;
            tp *= tau;
        }
        rss += (z - env * e - coef[nb - 1]).norm_sqr();
    }
    // speed: linear fit in tau
    let det = s0 * s2 - s1 * s1;
    let (w_c, w_dot) = if det.abs() > 0.0 {
        ((sw * s2 - swt * s1) / det, (s0 * swt - s1 * sw) / det / h)
    } else {
        (sw / s0, 0.0)
    };
    let dz = if opts.envelope_order >= 1 {
        coef[1] / h
    } else {
        Complex64::new(0.0, 0.0)
    };
    let ddz = if opts.envelope_order >= 2 {
        coef[2] * (2.0 / (h * h))
    } else {
        Complex64::new(0.0, 0.0)
    };
    Ok(Some(OneXBin {
        t_center: t0 + tc,
        speed: w_c,
        accel: w_dot,
        z: coef[0],
        dz,
        ddz,
        offset: coef[nb - 1],
        samples: w,
        unit_se,
        residual_rms: (rss / w as f64).sqrt(),
    }))
}

/// Fit `(m, c, k, U, β)` (one or more known) to the 1X response of a run-up
/// (formulation b). Errors as for
/// [`crate::equation_error::fit_equation_error`], plus
/// [`CalibrationError::NotConverged`] when SK does not reach `tolerance`.
pub fn fit_frequency(
    rec: &ProbeRecord,
    spec: &FitSpec,
    opts: &FrequencyFitOptions,
) -> Result<FrequencyFit> {
    let start = Instant::now();
    spec.resolve()?;
    let bins = extract_1x(rec, opts)?;
    let extraction_s = start.elapsed().as_secs_f64();
    let mut out = fit_frequency_bins(&bins, spec, opts)?;
    out.extraction_s = extraction_s;
    out.fit.diagnostics.elapsed_s = start.elapsed().as_secs_f64();
    Ok(out)
}

/// SK fit on already extracted bins (see [`fit_frequency`]).
pub fn fit_frequency_bins(
    bins: &[OneXBin],
    spec: &FitSpec,
    opts: &FrequencyFitOptions,
) -> Result<FrequencyFit> {
    let start = Instant::now();
    validate(opts)?;
    let known = spec.resolve()?;
    let layout = Layout::new(&known, false, opts.runout)?;
    if 2 * bins.len() < 2 * layout.len() + 2 {
        return Err(CalibrationError::TooFewSamples {
            field: "1X bins",
            value: bins.len(),
            required: layout.len() + 1,
        });
    }
    let mut speeds = crate::passes::SpeedSpan::default();
    bins.iter().for_each(|b| speeds.push(b.speed));
    check_speed_span(&known, &speeds, opts.single_speed_span)?;

    // complex columns per bin (equation error e_j = Σ θ_p col_p)
    let sc = opts.sweep_correction;
    let nb = bins.len();
    let mut ccols: Vec<Vec<Complex64>> = vec![Vec::with_capacity(nb); layout.len()];
    let i = Complex64::new(0.0, 1.0);
    for b in bins {
        let (w, wd) = (b.speed, b.accel);
        let (a, ad, add) = (b.z, b.dz, b.ddz);
        if sc {
            ccols[0].push(add + i * 2.0 * w * ad + Complex64::new(-w * w, wd) * a);
            ccols[1].push(ad + i * w * a);
            ccols[3].push(-Complex64::new(w * w, -wd));
            ccols[4].push(-i * Complex64::new(w * w, -wd));
        } else {
            ccols[0].push(-w * w * a);
            ccols[1].push(i * w * a);
            ccols[3].push(Complex64::new(-w * w, 0.0));
            ccols[4].push(Complex64::new(0.0, -w * w));
        }
        ccols[2].push(a);
        if layout.has_runout {
            ccols[5].push(Complex64::new(-1.0, 0.0));
            ccols[6].push(Complex64::new(0.0, -1.0));
            ccols[7].push(-i * w);
            ccols[8].push(Complex64::new(w, 0.0));
        }
    }
    // real rows: e = Σ θ col → re/im
    let to_real = |cc: &[Vec<Complex64>]| -> Vec<Vec<f64>> {
        cc.iter()
            .map(|c| c.iter().flat_map(|v| [v.re, v.im]).collect())
            .collect()
    };
    let mut cols = to_real(&ccols);
    // After the first iteration the run-out numerator R (k + icΩ) is tied
    // to the previous iterate's c/k: A₀ (1 + iΩ c/k), A₁ dropped.
    let mut tied = Layout::new(&known, false, opts.runout)?;
    if tied.has_runout {
        tied.known[7] = Some(0.0);
        tied.known[8] = Some(0.0);
    }
    let base_w: Vec<f64> = bins
        .iter()
        .map(|b| {
            if b.unit_se > 0.0 {
                1.0 / b.unit_se
            } else {
                0.0
            }
        })
        .collect();
    let denom = |th: &[f64], b: &OneXBin| -> f64 {
        let (m, c, k) = (th[0], th[1], th[2]);
        let d = Complex64::new(
            k - m * b.speed * b.speed,
            c * b.speed + if sc { m * b.accel } else { 0.0 },
        );
        d.norm()
    };
    let mut weights = DVector::zeros(2 * nb);
    let mut prev: Option<Vec<f64>> = None;
    let mut last_change = f64::INFINITY;
    let mut iterations = 0;
    let mut asm_final = None;
    for it in 0..opts.max_iterations {
        iterations = it + 1;
        for (j, b) in bins.iter().enumerate() {
            let wj = match &prev {
                None => base_w[j],
                Some(th) => {
                    let d = denom(th, b);
                    if d > 0.0 && d.is_finite() {
                        base_w[j] / d
                    } else {
                        0.0
                    }
                }
            };
            weights[2 * j] = wj;
            weights[2 * j + 1] = wj;
        }
        let wmax = weights.iter().fold(0.0f64, |a, &b| a.max(b));
        if wmax > 0.0 {
            weights /= wmax;
        }
        let lay = match &prev {
            Some(th) if layout.has_runout => {
                let rho = if th[2] > 0.0 { th[1] / th[2] } else { 0.0 };
                for (j, b) in bins.iter().enumerate() {
                    let f = Complex64::new(1.0, b.speed * rho);
                    let c0 = -f;
                    let c1 = -i * f;
                    cols[5][2 * j] = c0.re;
                    cols[5][2 * j + 1] = c0.im;
                    cols[6][2 * j] = c1.re;
                    cols[6][2 * j + 1] = c1.im;
                }
                &tied
            }
            _ => &layout,
        };
        let asm = solve_columns(lay, &cols, Some(&weights), opts.max_condition, 2)?;
        let th = asm.theta.clone();
        if let Some(p) = &prev {
            let rel = |a: f64, b: f64| {
                let s = a.abs().max(b.abs());
                if s > 0.0 {
                    (a - b).abs() / s
                } else {
                    0.0
                }
            };
            let u_new = th[3].hypot(th[4]);
            let du = (th[3] - p[3]).hypot(th[4] - p[4]);
            last_change = rel(th[0], p[0])
                .max(rel(th[1], p[1]))
                .max(rel(th[2], p[2]))
                .max(if u_new > 0.0 { du / u_new } else { 0.0 });
        }
        prev = Some(th);
        asm_final = Some(asm);
        if last_change < opts.tolerance {
            break;
        }
    }
    let asm = match asm_final {
        Some(a) => a,
        None => {
            return Err(CalibrationError::NotConverged {
                what: "Sanathanan-Koerner iteration",
                iterations,
                last_change,
                tolerance: opts.tolerance,
            })
        }
    };
    if !(last_change < opts.tolerance) {
        return Err(CalibrationError::NotConverged {
            what: "Sanathanan-Koerner iteration",
            iterations,
            last_change,
            tolerance: opts.tolerance,
        });
    }
    let lay = if layout.has_runout && iterations > 1 {
        &tied
    } else {
        &layout
    };
    let diag = diagnostics(
        lay,
        &asm,
        "White HC sandwich over bins (2 rows per bin) at the SK fixed point".into(),
        0.0,
    );
    let mut fit = to_lateral_fit(lay, &asm, diag);
    // offsets: weighted mean of the window offsets
    let (mut sw, mut so) = (0.0, Complex64::new(0.0, 0.0));
    for (b, w) in bins.iter().zip(&base_w) {
        let w2 = w * w;
        sw += w2;
        so += b.offset * w2;
    }
    if sw > 0.0 {
        let mean = so / sw;
        let var_x = bins
            .iter()
            .map(|b| (b.offset.re - mean.re).powi(2))
            .sum::<f64>()
            / (nb.max(2) - 1) as f64;
        let var_y = bins
            .iter()
            .map(|b| (b.offset.im - mean.im).powi(2))
            .sum::<f64>()
            / (nb.max(2) - 1) as f64;
        fit.probe.offset_x = mean.re;
        fit.probe.offset_y = mean.im;
        fit.probe_std_errors.offset_x = (var_x / nb as f64).sqrt();
        fit.probe_std_errors.offset_y = (var_y / nb as f64).sqrt();
    }
    fit.diagnostics.elapsed_s = start.elapsed().as_secs_f64();
    Ok(FrequencyFit {
        fit,
        bins: bins.to_vec(),
        iterations,
        last_change,
        extraction_s: 0.0,
    })
}

#[cfg(test)]
mod tests {
    use super::super::testkit::*;
    use super::super::*;
    use super::*;

    fn probe() -> ProbeErrors {
        ProbeErrors {
            offset_x: 80e-6,
            offset_y: -45e-6,
            ..Default::default()
        }
    }

    fn report(fit: &FrequencyFit, label: &str) {
        let p = bench_params();
        let f = &fit.fit;
        println!(
            "[b] {label}: k {:+.4} % (±{:.4}), c {:+.3} % (±{:.3}), U {:+.3} % (±{:.3}), beta {:+.5} rad, offsets ({:.2}, {:.2}) um, {} bins, {} SK it (last change {:.1e}), cond {:.3e} scaled {:.3e}, {:.1} ms (extract {:.1} ms)",
            pct(f.params.stiffness, p.stiffness),
            100.0 * f.std_errors.stiffness / p.stiffness,
            pct(f.params.damping, p.damping),
            100.0 * f.std_errors.damping / p.damping,
            pct(f.params.unbalance, p.unbalance),
            100.0 * f.std_errors.unbalance / p.unbalance,
            f.params.unbalance_phase - p.unbalance_phase,
            f.probe.offset_x * 1e6,
            f.probe.offset_y * 1e6,
            fit.bins.len(),
            fit.iterations,
            fit.last_change,
            f.diagnostics.condition_number,
            f.diagnostics.scaled_condition_number,
            f.diagnostics.elapsed_s * 1e3,
            fit.extraction_s * 1e3
        );
    }

    #[test]
    fn runup_30db_and_10db() {
        let p = bench_params();
        let clean = runup(&p, 1600.0, 8.0, None, probe());
        let spec = FitSpec::mass_known(p.mass);
        let qs = FrequencyFitOptions {
            sweep_correction: false,
            ..Default::default()
        };
        let fit = fit_frequency(&clean, &spec, &qs).unwrap();
        report(&fit, "noise-free, quasi-steady model (no sweep correction)");
        // the quasi-steady model is visibly biased on this run-up
        assert!(pct(fit.fit.params.damping, p.damping).abs() > 5.0);
        let fit = fit_frequency(&clean, &spec, &FrequencyFitOptions::default()).unwrap();
        report(&fit, "noise-free, sweep-corrected");
        for (snr, tol, seed) in [(30.0, 2.0, 31u64), (10.0, 5.0, 32u64)] {
            let rec = add_noise(&clean, snr, seed);
            let fit = fit_frequency(&rec, &spec, &FrequencyFitOptions::default()).unwrap();
            report(&fit, &format!("{snr} dB"));
            let f = fit.fit.params;
            assert!(pct(f.stiffness, p.stiffness).abs() < tol);
            assert!(pct(f.damping, p.damping).abs() < tol);
            assert!(pct(f.unbalance, p.unbalance).abs() < tol);
            assert!(fit.last_change < 1e-10);
            assert!(cfg!(debug_assertions) || fit.fit.diagnostics.elapsed_s < 1.0);
            let prof = SpeedProfile::from_record(&rec);
            let opts = SimulationOptions {
                dt: rec.dt,
                samples: rec.len(),
                substeps: 10,
                initial: [0.0; 4],
                casing: None,
                probe: fit.fit.probe,
            };
            let sim = simulate(&f, &prof, &opts).unwrap();
            let rr_clean = relative_rms(&sim, &clean).unwrap();
            let rr_noisy = relative_rms(&sim, &rec).unwrap();
            println!(
                "[b] {snr} dB rerun: relative RMS vs clean {:.4}, vs noisy record {:.4}",
                rr_clean, rr_noisy
            );
            assert!(rr_clean < 0.05);
        }
    }

    #[test]
    fn other_known_parameters() {
        let p = bench_params();
        let rec = add_noise(&runup(&p, 1600.0, 8.0, None, probe()), 30.0, 33);
        let o = FrequencyFitOptions::default();
        let spec = FitSpec::free().with(Known::Unbalance {
            magnitude: p.unbalance,
            phase: p.unbalance_phase,
        });
        let f = fit_frequency(&rec, &spec, &o).unwrap().fit;
        println!(
            "[b] 30 dB, U known: m {:+.3} %, k {:+.3} %, c {:+.3} %",
            pct(f.params.mass, p.mass),
            pct(f.params.stiffness, p.stiffness),
            pct(f.params.damping, p.damping)
        );
        assert!(pct(f.params.mass, p.mass).abs() < 2.0);
        assert!(pct(f.params.stiffness, p.stiffness).abs() < 2.0);
        assert!(pct(f.params.damping, p.damping).abs() < 2.0);
        let f = fit_frequency(
            &rec,
            &FitSpec::free().with(Known::Stiffness(p.stiffness)),
            &o,
        )
        .unwrap()
        .fit;
        println!(
            "[b] 30 dB, k known: m {:+.3} %, c {:+.3} %, U {:+.3} %",
            pct(f.params.mass, p.mass),
            pct(f.params.damping, p.damping),
            pct(f.params.unbalance, p.unbalance)
        );
        assert!(pct(f.params.mass, p.mass).abs() < 2.0);
        assert!(pct(f.params.damping, p.damping).abs() < 2.0);
        assert!(pct(f.params.unbalance, p.unbalance).abs() < 2.0);
    }

    #[test]
    fn runout_and_ill_posed() {
        let p = bench_params();
        let pr = ProbeErrors {
            runout_c: 12e-6,
            runout_s: -7e-6,
            ..probe()
        };
        let rec = add_noise(&runup(&p, 1600.0, 8.0, None, pr), 30.0, 41);
        let spec = FitSpec::mass_known(p.mass);
        let opts = FrequencyFitOptions {
            runout: RunoutModel::OncePerRev,
            ..Default::default()
        };
        let fit = fit_frequency(&rec, &spec, &opts).unwrap();
        report(&fit, "30 dB + run-out, modelled");
        println!(
            "[b] run-out fitted ({:.2}, {:.2}) um, true (12, -7)",
            fit.fit.probe.runout_c * 1e6,
            fit.fit.probe.runout_s * 1e6
        );
        assert!(pct(fit.fit.params.stiffness, p.stiffness).abs() < 2.0);
        assert!(pct(fit.fit.params.damping, p.damping).abs() < 2.0);
        assert!(pct(fit.fit.params.unbalance, p.unbalance).abs() < 2.0);
        let fit = fit_frequency(&rec, &spec, &FrequencyFitOptions::default()).unwrap();
        report(&fit, "30 dB + run-out, NOT modelled");

        let e = fit_frequency(&rec, &FitSpec::free(), &FrequencyFitOptions::default()).unwrap_err();
        assert!(matches!(e, CalibrationError::ScaleNotIdentifiable { .. }));
        let w = 1200.0 * RPM;
        let opts = SimulationOptions {
            dt: 1.0 / FS,
            samples: 16000,
            substeps: 10,
            initial: [0.0; 4],
            casing: None,
            probe: probe(),
        };
        let steady = add_noise(
            &simulate(&p, &SpeedProfile::Constant(w), &opts).unwrap(),
            30.0,
            3,
        );
        let spec = FitSpec::free().with(Known::Unbalance {
            magnitude: p.unbalance,
            phase: p.unbalance_phase,
        });
        let e = fit_frequency(&steady, &spec, &FrequencyFitOptions::default()).unwrap_err();
        println!("[b] one speed: {e}");
        assert!(matches!(
            e,
            CalibrationError::MassStiffnessAtOneSpeed { .. }
        ));
    }
}
