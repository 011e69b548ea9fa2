//! The regression shared by formulations (a) and (b): the parameter layout, its bounded solve
//! with the conditioning check, the conversion to physical parameters (delta method) and the
//! fit results.

use crate::error::join_names;
use crate::passes::SpeedSpan;
use crate::{
    solve_normal, CalibrationError, JeffcottParams, JeffcottStdErrors, LsqSolution, NeweyWest,
    NormalEquations, ProbeErrors, Result, RunoutModel,
};
use nalgebra::{DMatrix, DVector};
use rustfft::num_complex::Complex64;
use std::f64::consts::PI;

/// Diagnostics shared by the fits.
#[derive(Debug, Clone, PartialEq)]
pub struct FitDiagnostics {
    /// Regression rows used.
    pub rows: usize,
    /// Names of the fitted (free) regression parameters, in column order.
    pub free_parameters: Vec<&'static str>,
    /// `λmax/λmin` of the weighted normal matrix (unit-dependent).
    pub condition_number: f64,
    /// `λmax/λmin` after column equilibration (unit-free identifiability).
    pub scaled_condition_number: f64,
    /// Clarabel status of the (last) solve.
    pub solver_status: String,
    /// Whether the exact active-set polish was accepted.
    pub polished: bool,
    /// Active bounds at the optimum (parameter names).
    pub active_bounds: Vec<&'static str>,
    /// RMS of the weighted equation residual (row units).
    pub residual_rms: f64,
    /// How the covariance behind the standard errors was estimated.
    pub covariance: String,
    /// Wall time of the fit \[s\].
    pub elapsed_s: f64,
}

/// Result of a lateral fit (formulations a and b).
#[derive(Debug, Clone, PartialEq)]
pub struct LateralFit {
    /// Fitted (and known) rotor parameters.
    pub params: JeffcottParams,
    /// Their standard errors (0 for known ones; delta method for derived ones).
    pub std_errors: JeffcottStdErrors,
    /// Fitted probe offsets / run-out.
    pub probe: ProbeErrors,
    /// Standard errors of `probe`.
    pub probe_std_errors: ProbeErrors,
    /// Solver diagnostics.
    pub diagnostics: FitDiagnostics,
}

/// Full parameter vector layout used by (a) and (b):
/// `[m, c, k, U'_c, U'_s, (k o_x, k o_y), (A0_re, A0_im, A1_re, A1_im)]`.
pub(crate) struct Layout {
    names: Vec<&'static str>,
    pub(crate) known: Vec<Option<f64>>,
    lower: Vec<f64>,
    has_offset: bool,
    pub(crate) has_runout: bool,
}

impl Layout {
    pub(crate) fn new(
        spec: &[Option<f64>; 5],
        has_offset: bool,
        runout: RunoutModel,
    ) -> Result<Self> {
        let has_runout = runout == RunoutModel::OncePerRev;
        if has_runout && spec[3].is_some() {
            return Err(CalibrationError::Unsupported(
                "Known::Unbalance together with RunoutModel::OncePerRev (the fitted 1X term is U - R m, which a known U does not fix linearly); fix the mass, stiffness or damping instead".into(),
            ));
        }
        let mut names = vec![
            "mass",
            "damping",
            "stiffness",
            "unbalance_cos",
            "unbalance_sin",
        ];
        let mut known: Vec<Option<f64>> = spec.to_vec();
        let mut lower = vec![0.0, 0.0, 0.0, f64::NEG_INFINITY, f64::NEG_INFINITY];
        if has_offset {
            names.extend(["stiffness_x_offset_x", "stiffness_x_offset_y"]);
            known.extend([None, None]);
            lower.extend([f64::NEG_INFINITY; 2]);
        }
        if has_runout {
            names.extend(["runout_k_re", "runout_k_im", "runout_c_re", "runout_c_im"]);
            known.extend([None; 4]);
            lower.extend([f64::NEG_INFINITY; 4]);
        }
        Ok(Self {
            names,
            known,
            lower,
            has_offset,
            has_runout,
        })
    }
    pub(crate) fn len(&self) -> usize {
        self.names.len()
    }
    fn free(&self) -> Vec<usize> {
        (0..self.len())
            .filter(|&i| self.known[i].is_none())
            .collect()
    }
}

/// The Gram matrix `Σ a aᵀ` of the layout's rows over every column (the known ones too), from
/// which the normal equations of any choice of known parameters follow: rows are accumulated
/// once, block by block, whatever the record's length.
#[derive(Debug, Clone)]
pub(crate) struct LayoutGram {
    pub(crate) gram: DMatrix<f64>,
    /// Rows with non-zero weight.
    pub(crate) rows: usize,
}

impl LayoutGram {
    pub(crate) fn new(p: usize) -> Self {
        Self {
            gram: DMatrix::zeros(p, p),
            rows: 0,
        }
    }

    /// Adds the row `a` (already weighted).
    pub(crate) fn add_row(&mut self, a: &[f64]) {
        let p = a.len();
        for i in 0..p {
            if a[i] == 0.0 {
                continue;
            }
            for j in i..p {
                self.gram[(i, j)] += a[i] * a[j];
            }
        }
        self.rows += 1;
    }

    /// Adds `other`'s rows.
    pub(crate) fn add(&mut self, other: &LayoutGram) {
        self.gram += &other.gram;
        self.rows += other.rows;
    }

    /// The full symmetric matrix (rows add to the upper triangle).
    fn symmetric(&self) -> DMatrix<f64> {
        let mut g = self.gram.clone();
        for i in 0..g.nrows() {
            for j in 0..i {
                g[(i, j)] = g[(j, i)];
            }
        }
        g
    }
}

/// The bounded solve of a layout's rows (known columns moved to the right-hand side), with the
/// conditioning check; the covariance is the classical one until [`Assembled::set_robust`].
pub(crate) struct Assembled {
    pub(crate) theta: Vec<f64>,
    cov: DMatrix<f64>, // full layout size, zeros for known
    sol: LsqSolution,
    pub(crate) free: Vec<usize>,
    rows: usize,
}

impl Assembled {
    /// The score of one group of rows for the robust covariance: `Σ a_F (a·θ)` over the rows
    /// (full layout rows `a`), added to `score` (length = free parameters).
    pub(crate) fn add_score(&self, a: &[f64], score: &mut [f64]) -> f64 {
        let r: f64 = a.iter().zip(&self.theta).map(|(x, t)| x * t).sum();
        for (s, &f) in score.iter_mut().zip(&self.free) {
            *s += a[f] * r;
        }
        r
    }

    /// Replaces the covariance by the Newey–West sandwich of `nw` and the residual sum of squares
    /// by `rss`, both summed over the rows in a second pass.
    pub(crate) fn set_robust(&mut self, nw: &NeweyWest, rss: f64) -> Result<()> {
        self.sol.set_rss(rss);
        let cov_free = self.sol.sandwich(nw.omega(), nw.groups())?;
        for (j, &f) in self.free.iter().enumerate() {
            for (l, &g) in self.free.iter().enumerate() {
                self.cov[(f, g)] = cov_free[(j, l)];
            }
        }
        Ok(())
    }
}

pub(crate) fn solve_layout(
    layout: &Layout,
    rows: &LayoutGram,
    max_condition: f64,
) -> Result<Assembled> {
    let free = layout.free();
    let known: Vec<(usize, f64)> = layout
        .known
        .iter()
        .enumerate()
        .filter_map(|(i, k)| k.map(|v| (i, v)))
        .collect();
    let g = rows.symmetric();
    let nf = free.len();
    let mut ne = NormalEquations::new(nf);
    ne.rows = rows.rows;
    for (j, &f) in free.iter().enumerate() {
        for (l, &h) in free.iter().enumerate() {
            ne.gram[(j, l)] = g[(f, h)];
        }
        ne.atb[j] = -known.iter().map(|&(k, v)| g[(f, k)] * v).sum::<f64>();
    }
    ne.btb = known
        .iter()
        .map(|&(k, v)| known.iter().map(|&(m, w)| v * g[(k, m)] * w).sum::<f64>())
        .sum();
    let lower: Vec<f64> = free.iter().map(|&i| layout.lower[i]).collect();
    let names: Vec<&str> = free.iter().map(|&i| layout.names[i]).collect();
    let sol = solve_normal(&ne, Some(&lower), None, None, Some(&names))?;
    if !(sol.scaled_condition_number <= max_condition) {
        let mut involved: Vec<(f64, &str)> = sol
            .weakest_direction
            .iter()
            .zip(&names)
            .filter(|(v, _)| v.abs() > 0.2)
            .map(|(v, n)| (v.abs(), *n))
            .collect();
        involved.sort_by(|a, b| b.0.total_cmp(&a.0));
        let inv: Vec<&str> = involved.iter().map(|x| x.1).collect();
        return Err(CalibrationError::IllConditioned {
            condition: sol.scaled_condition_number,
            limit: max_condition,
            parameters: join_names(&inv),
        });
    }
    let mut theta: Vec<f64> = layout.known.iter().map(|k| k.unwrap_or(0.0)).collect();
    let mut cov = DMatrix::zeros(layout.len(), layout.len());
    for (j, &f) in free.iter().enumerate() {
        theta[f] = sol.x[j];
        for (l, &g) in free.iter().enumerate() {
            cov[(f, g)] = sol.covariance[(j, l)];
        }
    }
    if (layout.has_offset || layout.has_runout) && !(theta[2] > 0.0) {
        return Err(CalibrationError::NotIdentifiable {
            parameters: "stiffness, probe offsets and run-out".into(),
            reason: format!(
                "the fit put the stiffness on its bound (k = {}), so the fitted k*offset and k*run-out terms cannot be converted to offsets",
                theta[2]
            ),
        });
    }
    Ok(Assembled {
        theta,
        cov,
        sol,
        free,
        rows: rows.rows,
    })
}

/// [`solve_layout`] of rows held in memory, one `Vec` of row values per layout column, with
/// `weights` per row (`None` = 1), and the White covariance (Newey–West without lags) over
/// groups of `group` consecutive rows.
pub(crate) fn solve_columns(
    layout: &Layout,
    columns: &[Vec<f64>],
    weights: Option<&DVector<f64>>,
    max_condition: f64,
    group: usize,
) -> Result<Assembled> {
    let p = layout.len();
    let n = columns.first().map_or(0, Vec::len);
    let w = |r: usize| weights.map_or(1.0, |w| w[r]);
    let mut rows = LayoutGram::new(p);
    let mut a = vec![0.0; p];
    let row = |r: usize, a: &mut [f64]| {
        for (j, v) in a.iter_mut().enumerate() {
            *v = columns[j][r] * w(r);
        }
    };
    for r in 0..n {
        if w(r) != 0.0 {
            row(r, &mut a);
            rows.add_row(&a);
        }
    }
    let mut asm = solve_layout(layout, &rows, max_condition)?;
    let mut nw = NeweyWest::new(asm.free.len(), 0);
    let mut score = vec![0.0; asm.free.len()];
    let mut rss = 0.0;
    for g in 0..n / group.max(1) {
        score.iter_mut().for_each(|v| *v = 0.0);
        for r in g * group..(g + 1) * group {
            row(r, &mut a);
            let e = asm.add_score(&a, &mut score);
            rss += e * e;
        }
        nw.push(&score);
    }
    asm.set_robust(&nw, rss)?;
    Ok(asm)
}

/// Physical quantities from the layout vector:
/// `[m, c, k, |U|, β, o_x, o_y, R_c, R_s]`.
fn physical(layout: &Layout, th: &[f64]) -> [f64; 9] {
    let (m, c, k) = (th[0], th[1], th[2]);
    let up = Complex64::new(th[3], th[4]);
    let mut i = 5;
    let mut off = Complex64::new(0.0, 0.0);
    if layout.has_offset {
        off = Complex64::new(th[i], th[i + 1]) / k;
        i += 2;
    }
    let mut r = Complex64::new(0.0, 0.0);
    if layout.has_runout {
        r = Complex64::new(th[i], th[i + 1]) / k;
    }
    let u = up + r * m;
    [m, c, k, u.norm(), u.arg(), off.re, off.im, r.re, r.im]
}

/// Delta-method propagation to the physical quantities (numerical Jacobian).
pub(crate) fn to_lateral_fit(layout: &Layout, asm: &Assembled, diag: FitDiagnostics) -> LateralFit {
    let th = &asm.theta;
    let y0 = physical(layout, th);
    let n = th.len();
    let mut jac = DMatrix::zeros(9, n);
    for &j in &asm.free {
        let se = asm.cov[(j, j)].max(0.0).sqrt();
        let mut h = 1e-6 * th[j].abs().max(se).max(1e-300);
        if !h.is_finite() {
            h = 1e-6 * th[j].abs().max(1e-300);
        }
        let mut tp = th.clone();
        tp[j] += h;
        let mut tm = th.clone();
        tm[j] -= h;
        let yp = physical(layout, &tp);
        let ym = physical(layout, &tm);
        for r in 0..9 {
            let mut d = yp[r] - ym[r];
            if r == 4 {
                // phase: unwrap
                d = (d + PI).rem_euclid(2.0 * PI) - PI;
            }
            jac[(r, j)] = d / (2.0 * h);
        }
    }
    let cy = &jac * &asm.cov * jac.transpose();
    let se = |r: usize| cy[(r, r)].max(0.0).sqrt();
    let se = |r: usize| if se(r).is_nan() { f64::INFINITY } else { se(r) };
    LateralFit {
        params: JeffcottParams {
            mass: y0[0],
            damping: y0[1],
            stiffness: y0[2],
            unbalance: y0[3],
            unbalance_phase: y0[4],
        },
        std_errors: JeffcottStdErrors {
            mass: se(0),
            damping: se(1),
            stiffness: se(2),
            unbalance: se(3),
            unbalance_phase: se(4),
        },
        probe: ProbeErrors {
            offset_x: y0[5],
            offset_y: y0[6],
            runout_c: y0[7],
            runout_s: y0[8],
        },
        probe_std_errors: ProbeErrors {
            offset_x: se(5),
            offset_y: se(6),
            runout_c: se(7),
            runout_s: se(8),
        },
        diagnostics: diag,
    }
}

pub(crate) fn diagnostics(
    layout: &Layout,
    asm: &Assembled,
    covariance: String,
    elapsed_s: f64,
) -> FitDiagnostics {
    let sol = &asm.sol;
    let rows = asm.rows;
    let active_bounds = sol
        .active_constraints
        .iter()
        .filter(|&&c| c < 2 * asm.free.len())
        .map(|&c| layout.names[asm.free[c / 2]])
        .collect();
    FitDiagnostics {
        rows,
        free_parameters: asm.free.iter().map(|&i| layout.names[i]).collect(),
        condition_number: sol.condition_number,
        scaled_condition_number: sol.scaled_condition_number,
        solver_status: format!("{:?}", sol.status),
        polished: sol.polished,
        active_bounds,
        residual_rms: (sol.rss / rows.max(1) as f64).sqrt(),
        covariance,
        elapsed_s,
    }
}

/// Reject a one-speed record when the spec needs speed variation.
pub(crate) fn check_speed_span(
    spec: &[Option<f64>; 5],
    speeds: &SpeedSpan,
    threshold: f64,
) -> Result<()> {
    if speeds.n == 0 {
        return Ok(());
    }
    let (lo, hi) = (speeds.lo, speeds.hi);
    let mean = speeds.sum_abs / speeds.n as f64;
    let span = if mean > 0.0 { (hi - lo) / mean } else { 0.0 };
    if span >= threshold {
        return Ok(());
    }
    if spec[0].is_none() && spec[2].is_none() {
        return Err(CalibrationError::MassStiffnessAtOneSpeed {
            span,
            mean_speed: mean,
            threshold,
        });
    }
    if spec[3].is_none() {
        let mut p = Vec::new();
        if spec[0].is_none() {
            p.push("mass");
        }
        if spec[1].is_none() {
            p.push("damping");
        }
        if spec[2].is_none() {
            p.push("stiffness");
        }
        p.push("unbalance");
        return Err(CalibrationError::NotIdentifiable {
            parameters: join_names(&p),
            reason: format!(
                "a record at one speed ({mean:.4} rad/s, span {span:.3e} < {threshold}) only shows the complex ratio (k - m Omega^2 + i c Omega)/U; fix the unbalance (Known::Unbalance) and one of mass/stiffness, or use a run-up"
            ),
        });
    }
    Ok(())
}
