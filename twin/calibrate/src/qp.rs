//! Bounded / linearly constrained weighted linear least squares, solved with
//! [Clarabel](https://crates.io/crates/clarabel) (pinned `=0.11.1`).
//!
//! Problem:
//!
//! ```text
//!     minimise    ½ ‖W (A x − b)‖²
//!     subject to  lower ≤ x ≤ upper          (per component, ±∞ allowed)
//!                 G x ≤ h                    (optional general inequalities)
//! ```
//!
//! with `A` an `n × p` design matrix, `W = diag(w)` a non-negative diagonal
//! weight matrix (`w = 1` when omitted). Units are whatever the caller uses:
//! `x` has the units of the parameters, `b` (and the residual) the units of
//! the equation rows.
//!
//! How it is solved:
//!
//! 1. The problem is equilibrated: `x = s·D·z` with `D = diag(1/‖W A_j‖)`
//!    (unit-norm weighted columns) and `s = ‖W b‖`, so that the quadratic
//!    form handed to Clarabel, `P = (W A D)ᵀ(W A D)`, has a unit diagonal and
//!    the optimum is O(1). Bound rows with an infinite bound are not passed
//!    to Clarabel at all (Clarabel's presolve would drop them anyway); general
//!    inequality rows are normalised to unit length.
//! 2. Clarabel solves the QP (`P` upper triangle, `NonnegativeConeT`).
//!    A status other than `Solved` (or `AlmostSolved` that the polish below
//!    verifies) is returned as [`QpError::NotSolved`].
//! 3. Polish: the constraints Clarabel reports active (dual > slack) are
//!    imposed as equalities and the KKT system is solved exactly (LU). The
//!    polished point is accepted if it is primal feasible and its
//!    multipliers are non-negative (to 1e-9); it is then the exact optimum
//!    to machine precision, which iterative callers (Sanathanan–Koerner)
//!    rely on to converge below the interior-point tolerance (~1e-8).
//!
//! Statistics (assumptions stated):
//!
//! * residual `r = W (A x − b)`, `rss = ‖r‖²`;
//! * `σ² = rss / (n − p)`, degrees of freedom `n − p` with `n` the number of
//!   rows with non-zero weight and `p` the number of parameters (bounds are
//!   not counted as removing degrees of freedom);
//! * covariance `σ² (Aᵀ Wᵀ W A)⁻¹` — the unconstrained, independent-row,
//!   homoscedastic formula. For a parameter sitting on an active bound it
//!   overstates the uncertainty on the feasible side; for correlated rows
//!   (filtered signals) it understates it and callers inflate it (see
//!   `equation_error`).
//! * [`LsqSolution::robust_covariance`] gives the Newey–West sandwich
//!   alternative for correlated / heteroscedastic rows;
//! * `condition_number` is `λmax/λmin` of the weighted normal matrix
//!   `AᵀWᵀWA` itself (eigenvalues from `nalgebra::SymmetricEigen`); it mixes
//!   parameter units, so `scaled_condition_number` (same matrix after the
//!   column equilibration `D`) is the one that measures identifiability and
//!   is what callers threshold.

use crate::sums::NormalEquations;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// Errors of the least-squares wrapper. Every variant names the offending
/// field, its value and what is allowed.
#[derive(Debug, Clone, thiserror::Error)]
pub enum QpError {
    /// A vector or matrix does not have the size the design matrix implies.
    #[error("{field} has size {value}, allowed: exactly {expected}")]
    Dimension {
        /// Name of the field.
        field: &'static str,
        /// Size given.
        value: usize,
        /// Size required.
        expected: usize,
    },
    /// A NaN or infinity where a finite number is required.
    #[error("{field}[{index}] = {value} is not finite; allowed: finite values")]
    NonFinite {
        /// Name of the field.
        field: &'static str,
        /// Flat index of the entry.
        index: usize,
        /// Value found.
        value: f64,
    },
    /// A weight is negative.
    #[error("weights[{index}] = {value} is negative; allowed: [0, inf)")]
    NegativeWeight {
        /// Row index.
        index: usize,
        /// Weight found.
        value: f64,
    },
    /// `lower > upper` for a parameter.
    #[error(
        "bounds of parameter `{name}`: lower = {lower} > upper = {upper}; allowed: lower <= upper"
    )]
    InvalidBounds {
        /// Parameter name.
        name: String,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// A weighted column is identically zero: the parameter does not enter
    /// the model and cannot be identified.
    #[error("parameter `{name}` cannot be identified: its weighted regressor column is identically zero")]
    ZeroColumn {
        /// Parameter name.
        name: String,
    },
    /// Not enough rows for any degree of freedom.
    #[error("number of weighted rows = {value}; allowed: more than the {params} parameters")]
    TooFewRows {
        /// Rows with non-zero weight.
        value: usize,
        /// Number of parameters.
        params: usize,
    },
    /// Clarabel refused the problem data.
    #[error("Clarabel setup failed")]
    Setup(#[source] std::sync::Arc<clarabel::solver::SolverError>),
    /// Clarabel finished with a status other than `Solved`.
    #[error("Clarabel did not solve the problem: status {status}")]
    NotSolved {
        /// Clarabel's status, `Debug`-formatted.
        status: String,
    },
}

/// A weighted, bounded least-squares problem (borrowed data).
#[derive(Debug, Clone, Copy)]
pub struct LsqProblem<'a> {
    /// Design matrix, `n × p`.
    pub a: &'a DMatrix<f64>,
    /// Right-hand side, length `n`.
    pub b: &'a DVector<f64>,
    /// Diagonal of `W`, length `n`, entries ≥ 0. `None` = all ones.
    pub weights: Option<&'a DVector<f64>>,
    /// Lower bounds, length `p` (`f64::NEG_INFINITY` = none). `None` = none.
    pub lower: Option<&'a [f64]>,
    /// Upper bounds, length `p` (`f64::INFINITY` = none). `None` = none.
    pub upper: Option<&'a [f64]>,
    /// General inequalities `G x ≤ h`: `G` is `q × p`, `h` length `q`.
    pub inequalities: Option<(&'a DMatrix<f64>, &'a DVector<f64>)>,
    /// Parameter names (length `p`) used in error messages; `None` = `x0..`.
    pub names: Option<&'a [&'a str]>,
}

impl<'a> LsqProblem<'a> {
    /// Unweighted, unconstrained problem `min ½‖A x − b‖²`.
    pub fn new(a: &'a DMatrix<f64>, b: &'a DVector<f64>) -> Self {
        Self {
            a,
            b,
            weights: None,
            lower: None,
            upper: None,
            inequalities: None,
            names: None,
        }
    }
}

/// Solution and statistics of an [`LsqProblem`].
#[derive(Debug, Clone)]
pub struct LsqSolution {
    /// Minimiser, length `p`.
    pub x: DVector<f64>,
    /// Clarabel's final status (always `Solved`, or `AlmostSolved` verified
    /// by the exact polish).
    pub status: SolverStatus,
    /// Whether the exact active-set polish was accepted.
    pub polished: bool,
    /// Clarabel iterations.
    pub iterations: u32,
    /// Weighted residual `W (A x − b)`, length `n`.
    pub residual: DVector<f64>,
    /// `‖W (A x − b)‖²`.
    pub rss: f64,
    /// Degrees of freedom `n_eff − p` (`n_eff` = rows with non-zero weight).
    pub dof: usize,
    /// `σ² = rss / dof`.
    pub sigma2: f64,
    /// Covariance `σ² (AᵀWᵀWA)⁻¹`, `p × p` (infinite entries along
    /// numerically singular directions).
    pub covariance: DMatrix<f64>,
    /// Standard errors `sqrt(diag(covariance))`.
    pub std_errors: DVector<f64>,
    /// `(AᵀWᵀWA)⁻¹` (the "bread" of [`LsqSolution::robust_covariance`];
    /// infinite entries along numerically singular directions).
    pub normal_inverse: DMatrix<f64>,
    /// `λmax/λmin` of `AᵀWᵀWA` (unit-dependent).
    pub condition_number: f64,
    /// `λmax/λmin` of the column-equilibrated normal matrix (unit-free).
    pub scaled_condition_number: f64,
    /// Eigenvalues of the equilibrated normal matrix, ascending.
    pub scaled_eigenvalues: DVector<f64>,
    /// Unit eigenvector of the equilibrated normal matrix belonging to the
    /// smallest eigenvalue: the least identifiable parameter combination
    /// (component `j` refers to parameter `j`).
    pub weakest_direction: DVector<f64>,
    /// Indices of constraints active at the solution (bounds first, in the
    /// order lower-0, upper-0, lower-1, …, then general rows as `2p + i`).
    pub active_constraints: Vec<usize>,
}

fn check_finite(field: &'static str, v: &[f64]) -> Result<(), QpError> {
    for (i, &x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err(QpError::NonFinite {
                field,
                index: i,
                value: x,
            });
        }
    }
    Ok(())
}

fn name_of(names: Option<&[&str]>, j: usize) -> String {
    names
        .and_then(|n| n.get(j))
        .map(|s| s.to_string())
        .unwrap_or_else(|| format!("x{j}"))
}

/// Eigen-decomposition sorted ascending.
fn sorted_eigen(m: &DMatrix<f64>) -> (DVector<f64>, DMatrix<f64>) {
    let eig = SymmetricEigen::new(m.clone());
    let p = m.nrows();
    let mut idx: Vec<usize> = (0..p).collect();
    idx.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let vals = DVector::from_iterator(p, idx.iter().map(|&i| eig.eigenvalues[i]));
    let mut vecs = DMatrix::zeros(p, p);
    for (c, &i) in idx.iter().enumerate() {
        vecs.set_column(c, &eig.eigenvectors.column(i));
    }
    (vals, vecs)
}

fn cond_from(vals: &DVector<f64>) -> f64 {
    let n = vals.len();
    if n == 0 {
        return 1.0;
    }
    let lo = vals[0];
    let hi = vals[n - 1];
    if lo <= 0.0 || !lo.is_finite() {
        f64::INFINITY
    } else {
        hi / lo
    }
}

/// Solve a weighted bounded / linearly constrained least-squares problem.
///
/// See the module documentation for the method and the statistics.
pub fn solve_lsq(pb: &LsqProblem<'_>) -> Result<LsqSolution, QpError> {
    let a = pb.a;
    let (n, p) = a.shape();
    if pb.b.len() != n {
        return Err(QpError::Dimension {
            field: "b",
            value: pb.b.len(),
            expected: n,
        });
    }
    if p == 0 {
        return Err(QpError::Dimension {
            field: "a (columns)",
            value: 0,
            expected: 1,
        });
    }
    check_finite("a", a.as_slice())?;
    check_finite("b", pb.b.as_slice())?;
    let w: DVector<f64> = match pb.weights {
        Some(w) => {
            if w.len() != n {
                return Err(QpError::Dimension {
                    field: "weights",
                    value: w.len(),
                    expected: n,
                });
            }
            check_finite("weights", w.as_slice())?;
            if let Some((i, &v)) = w.iter().enumerate().find(|(_, &v)| v < 0.0) {
                return Err(QpError::NegativeWeight { index: i, value: v });
            }
            w.clone()
        }
        None => DVector::from_element(n, 1.0),
    };
    let n_eff = w.iter().filter(|&&v| v > 0.0).count();
    if n_eff <= p {
        return Err(QpError::TooFewRows {
            value: n_eff,
            params: p,
        });
    }
    let (lower, upper) = check_bounds(p, pb.lower, pb.upper, pb.inequalities, pb.names)?;

    // --- weighted design: its normal equations ----------------------------------
    let mut aw = a.clone();
    for (i, mut row) in aw.row_iter_mut().enumerate() {
        row *= w[i];
    }
    let bw = pb.b.component_mul(&w);
    let ne = NormalEquations {
        gram: aw.transpose() * &aw,
        atb: aw.transpose() * &bw,
        btb: bw.norm_squared(),
        rows: n_eff,
    };
    let mut sol = solve_core(&ne, &lower, &upper, pb.inequalities, pb.names)?;
    // The residual and its sum of squares from the rows themselves (no cancellation).
    let residual = (a * &sol.x - pb.b).component_mul(&w);
    sol.set_rss(residual.norm_squared());
    sol.residual = residual;
    Ok(sol)
}

/// Solves the bounded least-squares problem given by its normal equations (`lower`, `upper`,
/// `inequalities` and `names` as in [`LsqProblem`]). The solution is [`solve_lsq`]'s for the same
/// rows, except that [`LsqSolution::residual`] is empty and `rss` comes from the normal equations
/// (`bᵀb − 2xᵀAᵀb + xᵀAᵀAx`, which loses digits when the fit is close; [`LsqSolution::set_rss`]
/// replaces it by a sum over the rows).
pub fn solve_normal(
    ne: &NormalEquations,
    lower: Option<&[f64]>,
    upper: Option<&[f64]>,
    inequalities: Option<(&DMatrix<f64>, &DVector<f64>)>,
    names: Option<&[&str]>,
) -> Result<LsqSolution, QpError> {
    let p = ne.atb.len();
    if p == 0 {
        return Err(QpError::Dimension {
            field: "atb (parameters)",
            value: 0,
            expected: 1,
        });
    }
    if ne.gram.shape() != (p, p) {
        return Err(QpError::Dimension {
            field: "gram (rows)",
            value: ne.gram.nrows(),
            expected: p,
        });
    }
    check_finite("gram", ne.gram.as_slice())?;
    check_finite("atb", ne.atb.as_slice())?;
    check_finite("btb", &[ne.btb])?;
    if ne.rows <= p {
        return Err(QpError::TooFewRows {
            value: ne.rows,
            params: p,
        });
    }
    let (lower, upper) = check_bounds(p, lower, upper, inequalities, names)?;
    solve_core(ne, &lower, &upper, inequalities, names)
}

/// The bounds (infinite where not given), checked against `p` and each other, and the general
/// inequalities' sizes.
fn check_bounds(
    p: usize,
    lower: Option<&[f64]>,
    upper: Option<&[f64]>,
    inequalities: Option<(&DMatrix<f64>, &DVector<f64>)>,
    names: Option<&[&str]>,
) -> Result<(Vec<f64>, Vec<f64>), QpError> {
    let lower_v: Vec<f64> = match lower {
        Some(l) if l.len() != p => {
            return Err(QpError::Dimension {
                field: "lower",
                value: l.len(),
                expected: p,
            })
        }
        Some(l) => l.to_vec(),
        None => vec![f64::NEG_INFINITY; p],
    };
    let upper_v: Vec<f64> = match upper {
        Some(u) if u.len() != p => {
            return Err(QpError::Dimension {
                field: "upper",
                value: u.len(),
                expected: p,
            })
        }
        Some(u) => u.to_vec(),
        None => vec![f64::INFINITY; p],
    };
    for j in 0..p {
        if lower_v[j].is_nan() || upper_v[j].is_nan() || lower_v[j] > upper_v[j] {
            return Err(QpError::InvalidBounds {
                name: name_of(names, j),
                lower: lower_v[j],
                upper: upper_v[j],
            });
        }
    }
    if let Some((g, h)) = inequalities {
        if g.ncols() != p {
            return Err(QpError::Dimension {
                field: "inequalities G (columns)",
                value: g.ncols(),
                expected: p,
            });
        }
        if h.len() != g.nrows() {
            return Err(QpError::Dimension {
                field: "inequalities h",
                value: h.len(),
                expected: g.nrows(),
            });
        }
        check_finite("inequalities G", g.as_slice())?;
        check_finite("inequalities h", h.as_slice())?;
    }

    Ok((lower_v, upper_v))
}

/// The equilibrated QP on the normal equations, its polish and its statistics.
fn solve_core(
    ne: &NormalEquations,
    lower: &[f64],
    upper: &[f64],
    inequalities: Option<(&DMatrix<f64>, &DVector<f64>)>,
    names: Option<&[&str]>,
) -> Result<LsqSolution, QpError> {
    let p = ne.atb.len();
    // --- equilibration ---------------------------------------------------------------
    let mut d = vec![0.0; p];
    for j in 0..p {
        let nj = ne.gram[(j, j)].max(0.0).sqrt();
        if nj == 0.0 || !nj.is_finite() {
            return Err(QpError::ZeroColumn {
                name: name_of(names, j),
            });
        }
        d[j] = 1.0 / nj;
    }
    let bnorm = ne.btb.max(0.0).sqrt();
    let s = if bnorm > 0.0 && bnorm.is_finite() {
        bnorm
    } else {
        1.0
    };
    let m_scaled = DMatrix::from_fn(p, p, |i, j| d[i] * ne.gram[(i, j)] * d[j]); // unit diagonal
    let g_vec = DVector::from_fn(p, |j, _| d[j] * ne.atb[j] / s);
    // --- constraints in scaled variables: C z <= e --------------------------
    // keep track of the original constraint index for reporting
    let mut c_rows: Vec<Vec<f64>> = Vec::new();
    let mut e_vals: Vec<f64> = Vec::new();
    let mut c_ids: Vec<usize> = Vec::new();
    for j in 0..p {
        let scale = s * d[j];
        if lower[j].is_finite() {
            let mut r = vec![0.0; p];
            r[j] = -1.0;
            c_rows.push(r);
            e_vals.push(-lower[j] / scale);
            c_ids.push(2 * j);
        }
        if upper[j].is_finite() {
            let mut r = vec![0.0; p];
            r[j] = 1.0;
            c_rows.push(r);
            e_vals.push(upper[j] / scale);
            c_ids.push(2 * j + 1);
        }
    }
    if let Some((g, h)) = inequalities {
        for i in 0..g.nrows() {
            let mut r: Vec<f64> = (0..p).map(|j| g[(i, j)] * s * d[j]).collect();
            let nr = r.iter().map(|v| v * v).sum::<f64>().sqrt();
            if nr == 0.0 {
                if h[i] < 0.0 {
                    return Err(QpError::NotSolved {
                        status: format!("PrimalInfeasible (inequality row {i} is 0 <= {})", h[i]),
                    });
                }
                continue;
            }
            for v in r.iter_mut() {
                *v /= nr;
            }
            c_rows.push(r);
            e_vals.push(h[i] / (s * nr));
            c_ids.push(2 * p + i);
        }
    }
    let nc = c_rows.len();

    // --- Clarabel -------------------------------------------------------------
    let mut pi = Vec::new();
    let mut pj = Vec::new();
    let mut pv = Vec::new();
    for j in 0..p {
        for i in 0..=j {
            let v = m_scaled[(i, j)];
            if v != 0.0 {
                pi.push(i);
                pj.push(j);
                pv.push(v);
            }
        }
    }
    let p_csc = CscMatrix::new_from_triplets(p, p, pi, pj, pv);
    let mut ai = Vec::new();
    let mut aj = Vec::new();
    let mut av = Vec::new();
    for (i, r) in c_rows.iter().enumerate() {
        for (j, &v) in r.iter().enumerate() {
            if v != 0.0 {
                ai.push(i);
                aj.push(j);
                av.push(v);
            }
        }
    }
    let a_csc = CscMatrix::new_from_triplets(nc, p, ai, aj, av);
    let q: Vec<f64> = g_vec.iter().map(|v| -v).collect();
    let cones: Vec<SupportedConeT<f64>> = if nc > 0 {
        vec![SupportedConeT::NonnegativeConeT(nc)]
    } else {
        vec![]
    };
    let settings = DefaultSettings::<f64> {
        verbose: false,
        max_iter: 200,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(&p_csc, &q, &a_csc, &e_vals, &cones, settings)
        .map_err(|e| QpError::Setup(std::sync::Arc::new(e)))?;
    solver.solve();
    let status = solver.solution.status;
    let iterations = solver.solution.iterations;
    let z_ipm = DVector::from_vec(solver.solution.x.clone());
    if !matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        return Err(QpError::NotSolved {
            status: format!("{status:?}"),
        });
    }
    // duals and slacks
    let duals = solver.solution.z.clone();
    let slacks = solver.solution.s.clone();

    // --- exact polish ------------------------------------------------------------
    let active: Vec<usize> = (0..nc).filter(|&i| duals[i] > slacks[i]).collect();
    let polished_z = polish(&m_scaled, &g_vec, &c_rows, &e_vals, &active);
    let (z, polished) = match polished_z {
        Some(z) => (z, true),
        None => (z_ipm, false),
    };
    if status == SolverStatus::AlmostSolved && !polished {
        return Err(QpError::NotSolved {
            status: format!("{status:?} (reduced accuracy, polish rejected)"),
        });
    }
    let x = DVector::from_iterator(p, (0..p).map(|j| z[j] * s * d[j]));

    // --- statistics -------------------------------------------------------------------
    let rss = (ne.btb - 2.0 * x.dot(&ne.atb) + x.dot(&(&ne.gram * &x))).max(0.0);
    let residual = DVector::zeros(0);
    let dof = ne.rows - p;
    let sigma2 = rss / dof as f64;
    let (svals, svecs) = sorted_eigen(&m_scaled);
    let scaled_condition_number = cond_from(&svals);
    let weakest_direction = svecs.column(0).into_owned();
    // (AᵀW²A)⁻¹ = D M̃⁻¹ D
    let lam_max = svals[p - 1].max(0.0);
    let mut minv = DMatrix::zeros(p, p);
    let mut singular = vec![false; p];
    for k in 0..p {
        let lk = svals[k];
        if lk <= lam_max * 1e-15 || lk <= 0.0 {
            for j in 0..p {
                if svecs[(j, k)].abs() > 1e-8 {
                    singular[j] = true;
                }
            }
            continue;
        }
        let v = svecs.column(k);
        minv += (v * v.transpose()) / lk;
    }
    let mut normal_inverse = DMatrix::zeros(p, p);
    for i in 0..p {
        for j in 0..p {
            normal_inverse[(i, j)] = if singular[i] || singular[j] {
                f64::INFINITY
            } else {
                d[i] * minv[(i, j)] * d[j]
            };
        }
    }
    let covariance = &normal_inverse * sigma2;
    let std_errors = DVector::from_iterator(p, (0..p).map(|i| covariance[(i, i)].max(0.0).sqrt()));
    let (rvals, _) = sorted_eigen(&ne.gram);
    let condition_number = cond_from(&rvals);

    // active constraints at the final point (in scaled units, rows unit-norm)
    let mut active_constraints = Vec::new();
    for (i, r) in c_rows.iter().enumerate() {
        let cz: f64 = r.iter().zip(z.iter()).map(|(a, b)| a * b).sum();
        if (e_vals[i] - cz).abs() <= 1e-9 * (1.0 + e_vals[i].abs()) {
            active_constraints.push(c_ids[i]);
        }
    }

    Ok(LsqSolution {
        x,
        status,
        polished,
        iterations,
        residual,
        rss,
        dof,
        sigma2,
        covariance,
        std_errors,
        normal_inverse,
        condition_number,
        scaled_condition_number,
        scaled_eigenvalues: svals,
        weakest_direction,
        active_constraints,
    })
}
impl LsqSolution {
    /// Replaces the residual sum of squares (for example by one summed over the rows in a
    /// second pass) and with it `sigma2`, `covariance` and `std_errors`.
    pub fn set_rss(&mut self, rss: f64) {
        self.rss = rss;
        self.sigma2 = rss / self.dof as f64;
        self.covariance = &self.normal_inverse * self.sigma2;
        self.std_errors = DVector::from_iterator(
            self.x.len(),
            (0..self.x.len()).map(|i| self.covariance[(i, i)].max(0.0).sqrt()),
        );
    }

    /// The sandwich `B Ω B · G/(G − p)` with `B = (AᵀWᵀWA)⁻¹` for a score covariance `omega`
    /// (Ω, `p × p`) over `groups` groups of rows (see [`LsqSolution::robust_covariance`], whose
    /// Ω is computed from the residual in memory; [`crate::NeweyWest`] accumulates it sample by sample).
    pub fn sandwich(&self, omega: &DMatrix<f64>, groups: usize) -> Result<DMatrix<f64>, QpError> {
        let p = self.x.len();
        if omega.shape() != (p, p) {
            return Err(QpError::Dimension {
                field: "omega (rows)",
                value: omega.nrows(),
                expected: p,
            });
        }
        if groups <= p {
            return Err(QpError::TooFewRows {
                value: groups,
                params: p,
            });
        }
        let b = &self.normal_inverse;
        if b.iter().any(|v| !v.is_finite()) {
            return Ok(DMatrix::from_element(p, p, f64::INFINITY));
        }
        Ok(b * omega * b * (groups as f64 / (groups - p) as f64))
    }

    /// Heteroscedasticity- and autocorrelation-consistent (Newey–West)
    /// sandwich covariance `B Ω B · G/(G − p)`, `B = (AᵀWᵀWA)⁻¹`, for rows
    /// that are not independent (e.g. filtered time series).
    ///
    /// Rows are taken in groups of `group_rows` consecutive rows (e.g. the
    /// real and imaginary row of one sample), the per-group scores
    /// `s_g = Σ_{r∈g} (W A)_r (W(Ax−b))_r` form a series of `G` groups, and
    /// `Ω = Σ_{|l|≤L} (1 − |l|/(L+1)) Σ_g s_g s_{g+l}ᵀ` (Bartlett weights,
    /// `L = max_lag` groups; `L = 0` is White's HC estimator), computed in
    /// the frequency domain with the Fejér kernel (`p` FFTs). `pb` must be
    /// the problem this solution came from.
    pub fn robust_covariance(
        &self,
        pb: &LsqProblem<'_>,
        group_rows: usize,
        max_lag: usize,
    ) -> Result<DMatrix<f64>, QpError> {
        use rustfft::num_complex::Complex64;
        let (n, p) = pb.a.shape();
        if self.residual.len() != n || self.x.len() != p {
            return Err(QpError::Dimension {
                field: "problem rows (robust_covariance)",
                value: n,
                expected: self.residual.len(),
            });
        }
        if group_rows == 0 || n % group_rows != 0 {
            return Err(QpError::Dimension {
                field: "group_rows (must divide the row count)",
                value: group_rows,
                expected: n,
            });
        }
        let g = n / group_rows;
        if g <= p {
            return Err(QpError::TooFewRows {
                value: g,
                params: p,
            });
        }
        let w = |r: usize| pb.weights.map_or(1.0, |w| w[r]);
        // scores
        let mut scores = DMatrix::zeros(g, p);
        for r in 0..n {
            let e = self.residual[r];
            if e == 0.0 {
                continue;
            }
            let wr = w(r);
            for j in 0..p {
                scores[(r / group_rows, j)] += wr * pb.a[(r, j)] * e;
            }
        }
        let lag = max_lag.min(g - 1);
        let omega = if lag == 0 {
            scores.transpose() * &scores
        } else {
            let m = (g + lag + 1).next_power_of_two();
            let mut planner = rustfft::FftPlanner::<f64>::new();
            let fft = planner.plan_fft_forward(m);
            let mut kern = vec![Complex64::new(0.0, 0.0); m];
            for v in kern.iter_mut().take(lag + 1) {
                *v = Complex64::new(1.0, 0.0);
            }
            fft.process(&mut kern);
            let fejer: Vec<f64> = kern
                .iter()
                .map(|v| v.norm_sqr() / (lag + 1) as f64)
                .collect();
            let spectra: Vec<Vec<Complex64>> = (0..p)
                .map(|j| {
                    let mut b = vec![Complex64::new(0.0, 0.0); m];
                    for (i, v) in b.iter_mut().take(g).enumerate() {
                        *v = Complex64::new(scores[(i, j)], 0.0);
                    }
                    fft.process(&mut b);
                    b
                })
                .collect();
            let mut om = DMatrix::zeros(p, p);
            for j in 0..p {
                for k in j..p {
                    let mut acc = 0.0;
                    for f in 0..m {
                        acc += (spectra[j][f].conj() * spectra[k][f]).re * fejer[f];
                    }
                    om[(j, k)] = acc / m as f64;
                    om[(k, j)] = om[(j, k)];
                }
            }
            om
        };
        self.sandwich(&omega, g)
    }
}

/// Solve the equality-constrained QP on the active set exactly and verify
/// the KKT conditions of the full problem; `None` if it does not verify.
fn polish(
    m: &DMatrix<f64>,
    g: &DVector<f64>,
    c_rows: &[Vec<f64>],
    e: &[f64],
    active: &[usize],
) -> Option<DVector<f64>> {
    let p = m.nrows();
    let na = active.len();
    if na > p {
        return None;
    }
    let dim = p + na;
    let mut kkt = DMatrix::zeros(dim, dim);
    let mut rhs = DVector::zeros(dim);
    kkt.view_mut((0, 0), (p, p)).copy_from(m);
    for j in 0..p {
        rhs[j] = g[j];
    }
    for (r, &i) in active.iter().enumerate() {
        for j in 0..p {
            kkt[(p + r, j)] = c_rows[i][j];
            kkt[(j, p + r)] = c_rows[i][j];
        }
        rhs[p + r] = e[i];
    }
    let sol = kkt.lu().solve(&rhs)?;
    if sol.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let z = sol.rows(0, p).into_owned();
    let tol = 1e-9;
    for r in 0..na {
        if sol[p + r] < -tol {
            return None;
        }
    }
    for (i, row) in c_rows.iter().enumerate() {
        let cz: f64 = row.iter().zip(z.iter()).map(|(a, b)| a * b).sum();
        if cz > e[i] + tol * (1.0 + e[i].abs()) {
            return None;
        }
    }
    Some(z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sums::NeweyWest;

    fn design() -> (DMatrix<f64>, DVector<f64>) {
        // y = 2 + 3 t - 0.5 t² on t in [0, 1], plus deterministic "noise"
        let n = 50;
        let mut a = DMatrix::zeros(n, 3);
        let mut b = DVector::zeros(n);
        for i in 0..n {
            let t = i as f64 / (n - 1) as f64;
            a[(i, 0)] = 1.0;
            a[(i, 1)] = t;
            a[(i, 2)] = t * t;
            b[i] = 2.0 + 3.0 * t - 0.5 * t * t + 1e-3 * ((i * 7919) % 13) as f64 / 13.0 - 0.5e-3;
        }
        (a, b)
    }

    #[test]
    fn unconstrained_matches_normal_equations() {
        let (a, b) = design();
        let sol = solve_lsq(&LsqProblem::new(&a, &b)).unwrap();
        let ata = a.transpose() * &a;
        let atb = a.transpose() * &b;
        let x = ata.clone().lu().solve(&atb).unwrap();
        assert!(
            (&sol.x - &x).norm() < 1e-10 * x.norm(),
            "{} vs {}",
            sol.x,
            x
        );
        assert!(sol.polished);
        assert_eq!(sol.dof, 47);
        assert!(sol.std_errors.iter().all(|s| s.is_finite() && *s > 0.0));
        assert!(sol.condition_number > 1.0 && sol.scaled_condition_number > 1.0);
    }

    #[test]
    fn robust_covariance_matches_classical_for_iid_rows() {
        // i.i.d. pseudo-noise: the HC/HAC estimates should be close to σ²(AᵀA)⁻¹
        let n = 4000;
        let mut a = DMatrix::zeros(n, 2);
        let mut b = DVector::zeros(n);
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        for i in 0..n {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let u = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let t = i as f64 / n as f64;
            a[(i, 0)] = 1.0;
            a[(i, 1)] = t;
            b[i] = 1.0 + 2.0 * t + u;
        }
        let pb = LsqProblem::new(&a, &b);
        let sol = solve_lsq(&pb).unwrap();
        for lag in [0usize, 20] {
            let rc = sol.robust_covariance(&pb, 1, lag).unwrap();
            for j in 0..2 {
                let ratio = (rc[(j, j)] / sol.covariance[(j, j)]).sqrt();
                assert!(
                    (ratio - 1.0).abs() < 0.15,
                    "lag {lag} param {j}: ratio {ratio}"
                );
            }
        }
    }

    #[test]
    fn newey_west_stream_matches_the_fft_form() {
        // A trend with correlated (moving-average) noise, two rows per group.
        let n = 3000;
        let mut a = DMatrix::zeros(n, 3);
        let mut b = DVector::zeros(n);
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        let mut prev = 0.0;
        for i in 0..n {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let u = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let t = i as f64 / n as f64;
            a[(i, 0)] = 1.0;
            a[(i, 1)] = t;
            a[(i, 2)] = (7.0 * t).sin();
            b[i] = 1.0 + 2.0 * t + u + 0.8 * prev;
            prev = u;
        }
        let pb = LsqProblem::new(&a, &b);
        let sol = solve_lsq(&pb).unwrap();
        for (group, lag) in [(1usize, 0usize), (1, 7), (2, 40), (1, 1499)] {
            let fft = sol.robust_covariance(&pb, group, lag).unwrap();
            let mut nw = NeweyWest::new(3, lag.min(n / group - 1));
            for g in 0..n / group {
                let mut s = [0.0; 3];
                for r in g * group..(g + 1) * group {
                    for (j, v) in s.iter_mut().enumerate() {
                        *v += a[(r, j)] * sol.residual[r];
                    }
                }
                nw.push(&s);
            }
            let streamed = sol.sandwich(nw.omega(), nw.groups()).unwrap();
            let err = (&streamed - &fft).norm() / fft.norm();
            println!("group {group} lag {lag}: streamed vs FFT Newey-West {err:.1e}");
            // measured 0 (lag 0) to 2.4e-14
            assert!(
                err < 2e-13,
                "group {group} lag {lag}: relative difference {err:e}"
            );
        }
    }

    #[test]
    fn normal_equations_solve_as_the_rows_do() {
        let (a, b) = design();
        let lower = [f64::NEG_INFINITY, f64::NEG_INFINITY, 0.0];
        let mut pb = LsqProblem::new(&a, &b);
        pb.lower = Some(&lower);
        let rows = solve_lsq(&pb).unwrap();
        let mut ne = NormalEquations::new(3);
        for i in 0..a.nrows() {
            ne.add_row(&[a[(i, 0)], a[(i, 1)], a[(i, 2)]], b[i]);
        }
        let gram = solve_normal(&ne, Some(&lower), None, None, None).unwrap();
        println!(
            "x {:.1e}, rss {:.1e}",
            (&gram.x - &rows.x).norm() / rows.x.norm(),
            (gram.rss - rows.rss).abs() / rows.rss
        );
        // measured 0 (x), 2.8e-12 (rss from the normal equations)
        assert!((&gram.x - &rows.x).norm() < 1e-14 * rows.x.norm());
        assert!((gram.rss - rows.rss).abs() < 2e-11 * rows.rss);
        assert_eq!(gram.active_constraints, rows.active_constraints);
        assert_eq!(gram.dof, rows.dof);
    }

    #[test]
    fn active_bound_and_general_inequality() {
        let (a, b) = design();
        // force the curvature term to be >= 0 (true value -0.5): it must sit on the bound
        let lower = [f64::NEG_INFINITY, f64::NEG_INFINITY, 0.0];
        let mut pb = LsqProblem::new(&a, &b);
        pb.lower = Some(&lower);
        let sol = solve_lsq(&pb).unwrap();
        assert!(sol.x[2].abs() < 1e-12, "{}", sol.x);
        assert!(sol.polished);
        assert!(sol.active_constraints.contains(&4));
        // same via general inequality -x2 <= 0, plus x0 + x1 <= 4.5
        let g = DMatrix::from_row_slice(2, 3, &[0.0, 0.0, -1.0, 1.0, 1.0, 0.0]);
        let h = DVector::from_vec(vec![0.0, 4.5]);
        let mut pb2 = LsqProblem::new(&a, &b);
        pb2.inequalities = Some((&g, &h));
        let sol2 = solve_lsq(&pb2).unwrap();
        assert!(sol2.x[0] + sol2.x[1] <= 4.5 + 1e-9);
        assert!(sol2.x[2] >= -1e-12);
    }

    #[test]
    fn errors_are_typed() {
        let (a, b) = design();
        let lower = [1.0, 0.0, 0.0];
        let upper = [0.0, 1.0, 1.0];
        let mut pb = LsqProblem::new(&a, &b);
        pb.lower = Some(&lower);
        pb.upper = Some(&upper);
        assert!(matches!(solve_lsq(&pb), Err(QpError::InvalidBounds { .. })));
        let mut a0 = a.clone();
        a0.column_mut(1).fill(0.0);
        let names = ["offset", "slope", "curvature"];
        let mut pb = LsqProblem::new(&a0, &b);
        pb.names = Some(&names);
        let e = solve_lsq(&pb).unwrap_err();
        assert!(e.to_string().contains("slope"), "{e}");
        // infeasible: x0 >= 10 and x0 <= 1 through a general row
        let g = DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]);
        let h = DVector::from_vec(vec![1.0]);
        let lower = [10.0, f64::NEG_INFINITY, f64::NEG_INFINITY];
        let mut pb = LsqProblem::new(&a, &b);
        pb.lower = Some(&lower);
        pb.inequalities = Some((&g, &h));
        assert!(matches!(solve_lsq(&pb), Err(QpError::NotSolved { .. })));
    }
}
