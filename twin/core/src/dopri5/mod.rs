//! Adaptive Dormand–Prince 5(4) explicit Runge–Kutta integrator with dense output.
//!
//! This is a self-contained reference implementation of the method of
//! J. R. Dormand & P. J. Prince, "A family of embedded Runge–Kutta formulae",
//! *J. Comput. Appl. Math.* 6 (1980), 19–26, in the form used by the code
//! `DOPRI5` of E. Hairer, S. P. Nørsett & G. Wanner, *Solving Ordinary
//! Differential Equations I: Nonstiff Problems*, 2nd ed., Springer 1993,
//! §II.4 (practical error estimation and step-size control, including the
//! initial step-size heuristic `hinit`), §II.5 (the Dormand–Prince 5(4) pair,
//! Table 5.2) and §II.6 (continuous extensions / dense output).
//!
//! Properties:
//! * 7 stages, FSAL ("first same as last"): each attempted step costs exactly 6
//!   right-hand-side evaluations; the last stage of an accepted step is the
//!   first stage of the next one.
//! * Local extrapolation: the 5th-order solution is propagated, the embedded
//!   4th-order solution only serves the error estimate.
//! * Error norm: RMS of `err_i / (atol + rtol * max(|y_i|, |y_new_i|))`, as in
//!   `dopri5.f`.
//! * Step-size control: the PI ("Lund-stabilised") controller of `dopri5.f`
//!   with `beta = 0.04` by default (`beta = 0` gives the classical
//!   I-controller); after a rejection the step is not allowed to grow.
//! * Dense output: the 4th-order continuous extension with the coefficients of
//!   Hairer's `dopri5.f` (`contd5`), which costs no extra evaluations.
//! * No allocation after [`Dopri5::new`]; state length is a runtime value.
//!
//! Not included: Hairer's stiffness detection, backward (t_end < t0)
//! integration, vector-valued tolerances.

use std::ops::ControlFlow;

mod options;

pub use options::{Dopri5Error, Dopri5Options, Dopri5Stats};

// ---------------------------------------------------------------------------
// Butcher tableau (Dormand & Prince 1980; Hairer–Nørsett–Wanner Table II.5.2).
// ---------------------------------------------------------------------------
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;

const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// 5th-order weights (= last row of A, FSAL).
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;

// Error coefficients e_i = b_i - b̂_i (as in dopri5.f).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

// Dense-output coefficients of dopri5.f (Hairer–Nørsett–Wanner §II.6).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Unit roundoff used by the step-size underflow test (`uround` in dopri5.f).
pub(crate) const UROUND: f64 = f64::EPSILON;

/// Right-hand side of an explicit first-order ODE system `y' = f(t, y)`.
///
/// `rhs` takes `&mut self` so that implementations may keep scratch buffers;
/// implementations should not allocate in `rhs` if allocation-free stepping is
/// wanted.
pub trait OdeSystem {
    /// Length of the state vector `y`.
    fn dim(&self) -> usize;
    /// Evaluate `dydt = f(t, y)`. Both slices have length [`OdeSystem::dim`];
    /// every element of `dydt` must be written.
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]);
}

/// Dormand–Prince 5(4) integrator with all work buffers allocated once.
///
/// Typical use: [`Dopri5::integrate_sampled`]; or, for custom control flow,
/// [`Dopri5::init`] followed by repeated [`Dopri5::step`] and
/// [`Dopri5::dense`] queries within `[t_prev(), t()]`.
#[derive(Debug, Clone)]
pub struct Dopri5 {
    n: usize,
    opts: Dopri5Options,
    t: f64,
    t_prev: f64,
    /// Next trial step size.
    h: f64,
    /// Length of the last accepted step.
    h_last: f64,
    facold: f64,
    reject: bool,
    initialized: bool,
    has_step: bool,
    stats: Dopri5Stats,
    y: Vec<f64>,
    y_new: Vec<f64>,
    ys: Vec<f64>,
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    k5: Vec<f64>,
    k6: Vec<f64>,
    k7: Vec<f64>,
    /// Dense-output coefficients, 5 blocks of length n (`rcont1..5`).
    cont: Vec<f64>,
    /// Sample buffer for `integrate_sampled`.
    out: Vec<f64>,
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Evaluate the continuous extension (contd5 of dopri5.f) at `t`.
fn eval_dense(cont: &[f64], n: usize, t_prev: f64, h: f64, t: f64, out: &mut [f64]) {
    let theta = (t - t_prev) / h;
    let theta1 = 1.0 - theta;
    let (c0, rest) = cont.split_at(n);
    let (c1, rest) = rest.split_at(n);
    let (c2, rest) = rest.split_at(n);
    let (c3, c4) = rest.split_at(n);
    for (i, o) in out.iter_mut().enumerate().take(n) {
        *o = c0[i] + theta * (c1[i] + theta1 * (c2[i] + theta * (c3[i] + theta1 * c4[i])));
    }
}

impl Dopri5 {
    /// Create an integrator for states of length `dim`, allocating all buffers.
    /// Options are validated by [`Dopri5::init`].
    pub fn new(dim: usize, options: Dopri5Options) -> Self {
        let z = || vec![0.0; dim];
        Self {
            n: dim,
            opts: options,
            t: 0.0,
            t_prev: 0.0,
            h: 0.0,
            h_last: 0.0,
            facold: 1e-4,
            reject: false,
            initialized: false,
            has_step: false,
            stats: Dopri5Stats::default(),
            y: z(),
            y_new: z(),
            ys: z(),
            k1: z(),
            k2: z(),
            k3: z(),
            k4: z(),
            k5: z(),
            k6: z(),
            k7: z(),
            cont: vec![0.0; dim.saturating_mul(5)],
            out: z(),
        }
    }

    /// State dimension given to [`Dopri5::new`].
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The options in use.
    pub fn options(&self) -> &Dopri5Options {
        &self.opts
    }

    /// Current time (end of the last accepted step, or `t0` after `init`).
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Current state at [`Dopri5::t`].
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// Derivative `f(t, y)` at the current state (the FSAL stage).
    pub fn dydt(&self) -> &[f64] {
        &self.k1
    }

    /// Step size that the next call of [`Dopri5::step`] will try first
    /// (before clamping to `h_max` and to the step limit).
    pub fn h(&self) -> f64 {
        self.h
    }

    /// Start time of the last accepted step (equals `t()` before any step).
    pub fn t_prev(&self) -> f64 {
        self.t_prev
    }

    /// Length of the last accepted step (0 before any step).
    pub fn h_last(&self) -> f64 {
        self.h_last
    }

    /// Counters since the last [`Dopri5::init`].
    pub fn stats(&self) -> Dopri5Stats {
        self.stats
    }

    /// Start a new integration at `(t0, y0)`: validates the options and
    /// inputs, evaluates `f(t0, y0)` and selects the initial step size
    /// (`h_init`, `fixed_step`, or Hairer's `hinit`). Resets the statistics.
    pub fn init<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
    ) -> Result<(), Dopri5Error> {
        self.initialized = false;
        self.has_step = false;
        self.opts.validate()?;
        if self.n == 0 {
            return Err(Dopri5Error::InvalidInput {
                what: "dimension must be positive",
                value: 0.0,
            });
        }
        if sys.dim() != self.n {
            return Err(Dopri5Error::InvalidInput {
                what: "system dimension does not match solver dimension",
                value: sys.dim() as f64,
            });
        }
        if y0.len() != self.n {
            return Err(Dopri5Error::InvalidInput {
                what: "y0 length does not match solver dimension",
                value: y0.len() as f64,
            });
        }
        if !t0.is_finite() {
            return Err(Dopri5Error::InvalidInput {
                what: "t0 must be finite",
                value: t0,
            });
        }
        if !all_finite(y0) {
            return Err(Dopri5Error::NonFinite { t: t0 });
        }
        self.stats = Dopri5Stats::default();
        self.y.copy_from_slice(y0);
        self.t = t0;
        self.t_prev = t0;
        self.h_last = 0.0;
        self.facold = 1e-4;
        self.reject = false;
        sys.rhs(t0, &self.y, &mut self.k1);
        self.stats.rhs_evals += 1;
        if !all_finite(&self.k1) {
            return Err(Dopri5Error::NonFinite { t: t0 });
        }
        self.h = match (self.opts.fixed_step, self.opts.h_init) {
            (Some(h), _) => h,
            (None, Some(h)) => h.min(self.opts.h_max),
            (None, None) => self.hinit(sys, t0),
        };
        self.initialized = true;
        Ok(())
    }

    /// Initial step size heuristic `hinit` of dopri5.f (HNW I, §II.4),
    /// with order 5. Uses `ys` and `k2` as scratch; one rhs evaluation.
    fn hinit<S: OdeSystem>(&mut self, sys: &mut S, t0: f64) -> f64 {
        let n = self.n;
        let (atol, rtol, hmax) = (self.opts.atol, self.opts.rtol, self.opts.h_max);
        let fallback = 1e-6_f64.min(hmax);
        let y = &self.y[..n];
        let f0 = &self.k1[..n];
        let mut dnf = 0.0;
        let mut dny = 0.0;
        for i in 0..n {
            let sk = atol + rtol * y[i].abs();
            dnf += (f0[i] / sk).powi(2);
            dny += (y[i] / sk).powi(2);
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(hmax);
        if !(h.is_finite() && h > 0.0) {
            h = fallback;
        }
        // Explicit Euler step and finite-difference estimate of y''.
        {
            let ys = &mut self.ys[..n];
            for i in 0..n {
                ys[i] = y[i] + h * f0[i];
            }
        }
        sys.rhs(t0 + h, &self.ys, &mut self.k2);
        self.stats.rhs_evals += 1;
        let y = &self.y[..n];
        let f0 = &self.k1[..n];
        let f1 = &self.k2[..n];
        let mut der2 = 0.0;
        for i in 0..n {
            let sk = atol + rtol * y[i].abs();
            der2 += ((f1[i] - f0[i]) / sk).powi(2);
        }
        let der2 = der2.sqrt() / h;
        if !der2.is_finite() {
            // Euler probe produced a non-finite derivative: start small and
            // let the controller sort it out.
            return (0.01 * h).max(f64::MIN_POSITIVE);
        }
        // h^5 * max(||f0||, ||y''||) = 0.01
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 {
            1e-6_f64.max(h * 1e-3)
        } else {
            (0.01 / der12).powf(0.2)
        };
        let h = (100.0 * h).min(h1).min(hmax);
        if h.is_finite() && h > 0.0 {
            h
        } else {
            fallback
        }
    }

    /// Advance by exactly one accepted step (retrying rejected attempts),
    /// never past `t_limit` (which must exceed [`Dopri5::t`]; it may be
    /// `f64::INFINITY` if `h_max` is finite or the step stays finite).
    ///
    /// If `t + 1.01 h >= t_limit` the step is shortened to end exactly at
    /// `t_limit` (dopri5.f convention), so `t() == t_limit` afterwards.
    /// On success, [`Dopri5::dense`] interpolates on `[t_prev(), t()]`.
    /// On error the last accepted state (and its dense output) is kept.
    pub fn step<S: OdeSystem>(&mut self, sys: &mut S, t_limit: f64) -> Result<(), Dopri5Error> {
        if !self.initialized {
            return Err(Dopri5Error::InvalidInput {
                what: "step called before init",
                value: f64::NAN,
            });
        }
        if sys.dim() != self.n {
            return Err(Dopri5Error::InvalidInput {
                what: "system dimension does not match solver dimension",
                value: sys.dim() as f64,
            });
        }
        if t_limit.is_nan() || t_limit <= self.t {
            return Err(Dopri5Error::InvalidInput {
                what: "t_limit must be greater than the current time",
                value: t_limit,
            });
        }
        let n = self.n;
        let o = self.opts;
        let expo1 = 0.2 - o.beta * 0.75;
        loop {
            let attempts = self.stats.accepted + self.stats.rejected;
            if attempts >= o.max_steps {
                return Err(Dopri5Error::TooManySteps {
                    t: self.t,
                    steps: attempts,
                });
            }
            let mut h = match o.fixed_step {
                Some(hf) => hf,
                None => {
                    let h = self.h;
                    if h.is_nan() || 0.1 * h.abs() <= self.t.abs() * UROUND {
                        return Err(Dopri5Error::StepSizeUnderflow { t: self.t, h });
                    }
                    h.min(o.h_max)
                }
            };
            let t = self.t;
            let mut last = false;
            if t + 1.01 * h >= t_limit {
                h = t_limit - t;
                last = true;
            }
            if !last && t + h <= t {
                // No progress possible (fixed step below the resolution of t).
                return Err(Dopri5Error::StepSizeUnderflow { t, h });
            }
            if !h.is_finite() {
                return Err(Dopri5Error::InvalidInput {
                    what: "step size is not finite (use a finite h_max or t_limit)",
                    value: h,
                });
            }

            // ---- stages 2..7 ----
            {
                let (y, k1, ys) = (&self.y[..n], &self.k1[..n], &mut self.ys[..n]);
                for i in 0..n {
                    ys[i] = y[i] + h * (A21 * k1[i]);
                }
            }
            sys.rhs(t + C2 * h, &self.ys, &mut self.k2);
            {
                let (y, k1, k2) = (&self.y[..n], &self.k1[..n], &self.k2[..n]);
                let ys = &mut self.ys[..n];
                for i in 0..n {
                    ys[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
                }
            }
            sys.rhs(t + C3 * h, &self.ys, &mut self.k3);
            {
                let (y, k1, k2, k3) = (&self.y[..n], &self.k1[..n], &self.k2[..n], &self.k3[..n]);
                let ys = &mut self.ys[..n];
                for i in 0..n {
                    ys[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
                }
            }
            sys.rhs(t + C4 * h, &self.ys, &mut self.k4);
            {
                let (y, k1, k2, k3, k4) = (
                    &self.y[..n],
                    &self.k1[..n],
                    &self.k2[..n],
                    &self.k3[..n],
                    &self.k4[..n],
                );
                let ys = &mut self.ys[..n];
                for i in 0..n {
                    ys[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
                }
            }
            sys.rhs(t + C5 * h, &self.ys, &mut self.k5);
            {
                let (y, k1, k2, k3, k4, k5) = (
                    &self.y[..n],
                    &self.k1[..n],
                    &self.k2[..n],
                    &self.k3[..n],
                    &self.k4[..n],
                    &self.k5[..n],
                );
                let ys = &mut self.ys[..n];
                for i in 0..n {
                    ys[i] = y[i]
                        + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
                }
            }
            let t_new = if last { t_limit } else { t + h };
            sys.rhs(t + h, &self.ys, &mut self.k6);
            {
                let (y, k1, k3, k4, k5, k6) = (
                    &self.y[..n],
                    &self.k1[..n],
                    &self.k3[..n],
                    &self.k4[..n],
                    &self.k5[..n],
                    &self.k6[..n],
                );
                let yn = &mut self.y_new[..n];
                for i in 0..n {
                    yn[i] = y[i]
                        + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
                }
            }
            sys.rhs(t_new, &self.y_new, &mut self.k7);
            self.stats.rhs_evals += 6;

            if o.fixed_step.is_some() {
                if !(all_finite(&self.y_new) && all_finite(&self.k7)) {
                    return Err(Dopri5Error::NonFinite { t: t_new });
                }
                self.accept(h, t_new);
                return Ok(());
            }

            // ---- error estimate (RMS norm, dopri5.f) ----
            let err = {
                let (y, yn) = (&self.y[..n], &self.y_new[..n]);
                let (k1, k3, k4, k5, k6, k7) = (
                    &self.k1[..n],
                    &self.k3[..n],
                    &self.k4[..n],
                    &self.k5[..n],
                    &self.k6[..n],
                    &self.k7[..n],
                );
                let mut acc = 0.0;
                for i in 0..n {
                    let e = h
                        * (E1 * k1[i]
                            + E3 * k3[i]
                            + E4 * k4[i]
                            + E5 * k5[i]
                            + E6 * k6[i]
                            + E7 * k7[i]);
                    let sk = o.atol + o.rtol * y[i].abs().max(yn[i].abs());
                    acc += (e / sk) * (e / sk);
                }
                (acc / n as f64).sqrt()
            };

            if !err.is_finite() {
                // Overflow/NaN inside the step: shrink as much as allowed.
                self.h = h * o.fac_min;
                self.reject = true;
                self.stats.rejected += 1;
                continue;
            }

            // ---- PI step-size control (dopri5.f) ----
            let fac11 = err.powf(expo1);
            let fac = fac11 / self.facold.powf(o.beta);
            let fac = (fac / o.safety).min(1.0 / o.fac_min).max(1.0 / o.fac_max);
            let mut h_new = h / fac;
            if err <= 1.0 {
                if !(all_finite(&self.y_new) && all_finite(&self.k7)) {
                    return Err(Dopri5Error::NonFinite { t: t_new });
                }
                self.facold = err.max(1e-4);
                h_new = h_new.min(o.h_max);
                if self.reject {
                    h_new = h_new.min(h);
                }
                self.reject = false;
                self.accept(h, t_new);
                self.h = h_new;
                return Ok(());
            }
            self.h = h / (1.0 / o.fac_min).min(fac11 / o.safety);
            self.reject = true;
            self.stats.rejected += 1;
        }
    }

    /// Bookkeeping of an accepted step of length `h` ending at `t_new`:
    /// dense-output coefficients, FSAL swap, time update.
    fn accept(&mut self, h: f64, t_new: f64) {
        let n = self.n;
        {
            let (y, yn) = (&self.y[..n], &self.y_new[..n]);
            let (k1, k3, k4, k5, k6, k7) = (
                &self.k1[..n],
                &self.k3[..n],
                &self.k4[..n],
                &self.k5[..n],
                &self.k6[..n],
                &self.k7[..n],
            );
            let (c0, rest) = self.cont.split_at_mut(n);
            let (c1, rest) = rest.split_at_mut(n);
            let (c2, rest) = rest.split_at_mut(n);
            let (c3, c4) = rest.split_at_mut(n);
            for i in 0..n {
                let ydiff = yn[i] - y[i];
                let bspl = h * k1[i] - ydiff;
                c0[i] = y[i];
                c1[i] = ydiff;
                c2[i] = bspl;
                c3[i] = ydiff - h * k7[i] - bspl;
                c4[i] = h
                    * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
            }
        }
        std::mem::swap(&mut self.y, &mut self.y_new);
        std::mem::swap(&mut self.k1, &mut self.k7);
        self.t_prev = self.t;
        self.t = t_new;
        self.h_last = h;
        self.has_step = true;
        self.stats.accepted += 1;
    }

    /// Dense (4th-order continuous) output at time `t` within the last
    /// accepted step `[t_prev(), t()]` (a few ulps of slack are tolerated).
    /// Writes `out` (length `dim`); no rhs evaluations.
    pub fn dense(&self, t: f64, out: &mut [f64]) -> Result<(), Dopri5Error> {
        if !self.has_step {
            return Err(Dopri5Error::InvalidInput {
                what: "dense output requested before any accepted step",
                value: t,
            });
        }
        if out.len() != self.n {
            return Err(Dopri5Error::InvalidInput {
                what: "dense output buffer length does not match dimension",
                value: out.len() as f64,
            });
        }
        let slack = 8.0 * UROUND * self.t_prev.abs().max(self.t.abs());
        if !(t >= self.t_prev - slack && t <= self.t + slack) {
            return Err(Dopri5Error::InvalidInput {
                what: "dense output time outside the last accepted step",
                value: t,
            });
        }
        eval_dense(&self.cont, self.n, self.t_prev, self.h_last, t, out);
        Ok(())
    }

    /// Integrate from `(t0, y0)` to `t_end` and report the solution on the
    /// grid `t_k = t0 + k * dt_out`, `k = 0 ..= K`,
    /// `K = floor((t_end - t0) / dt_out + 1e-9)`, via dense output.
    ///
    /// `t_k` is computed from the integer `k` (no accumulated drift); the last
    /// sample is snapped to `t_end` when it lies within
    /// `1e-9 * dt_out` (+ a few ulps of `t`) of it, and no sample time exceeds
    /// `t_end`. Sample 0 is `y0` itself; samples that coincide with a step end
    /// are the step values. `on_sample(k, t_k, y_k)` returning
    /// `ControlFlow::Break(())` stops early with `Ok`. Otherwise integration
    /// continues to exactly `t_end`, so [`Dopri5::y`] is the state at `t_end`
    /// afterwards. Returns the statistics; on error the solver keeps the last
    /// accepted state.
    pub fn integrate_sampled<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
        t_end: f64,
        dt_out: f64,
        mut on_sample: impl FnMut(usize, f64, &[f64]) -> ControlFlow<()>,
    ) -> Result<Dopri5Stats, Dopri5Error> {
        if !t0.is_finite() {
            return Err(Dopri5Error::InvalidInput {
                what: "t0 must be finite",
                value: t0,
            });
        }
        if !t_end.is_finite() {
            return Err(Dopri5Error::InvalidInput {
                what: "t_end must be finite",
                value: t_end,
            });
        }
        if t_end < t0 {
            return Err(Dopri5Error::InvalidInput {
                what: "t_end must not be less than t0",
                value: t_end,
            });
        }
        if !(dt_out.is_finite() && dt_out > 0.0) {
            return Err(Dopri5Error::InvalidInput {
                what: "dt_out must be finite and > 0",
                value: dt_out,
            });
        }
        let ratio = (t_end - t0) / dt_out + 1e-9;
        // Keep k exactly representable in f64 and in usize.
        if !(ratio < 9.0e15 && ratio < usize::MAX as f64) {
            return Err(Dopri5Error::InvalidInput {
                what: "too many output samples",
                value: ratio,
            });
        }
        let k_last = ratio.floor() as usize;
        let snap = 1e-9 * dt_out + 4.0 * UROUND * t0.abs().max(t_end.abs());
        let sample_time = |k: usize| -> f64 {
            let tk = t0 + (k as f64) * dt_out;
            if k == k_last && (tk - t_end).abs() <= snap {
                t_end
            } else {
                tk.min(t_end)
            }
        };

        self.init(sys, t0, y0)?;
        if on_sample(0, t0, &self.y).is_break() {
            return Ok(self.stats);
        }
        let mut k = 1usize;
        while k <= k_last {
            let tk = sample_time(k);
            while self.t < tk {
                self.step(sys, t_end)?;
            }
            // Emit every sample inside the last accepted step.
            while k <= k_last {
                let tk = sample_time(k);
                if tk > self.t {
                    break;
                }
                let flow = if tk == self.t {
                    on_sample(k, tk, &self.y)
                } else {
                    eval_dense(
                        &self.cont,
                        self.n,
                        self.t_prev,
                        self.h_last,
                        tk,
                        &mut self.out,
                    );
                    on_sample(k, tk, &self.out)
                };
                if flow.is_break() {
                    return Ok(self.stats);
                }
                k += 1;
            }
        }
        while self.t < t_end {
            self.step(sys, t_end)?;
        }
        Ok(self.stats)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    /// x'' = -w^2 x as y = [x, v].
    struct Harmonic {
        w: f64,
        calls: u64,
    }
    impl OdeSystem for Harmonic {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
            self.calls += 1;
            dydt[0] = y[1];
            dydt[1] = -self.w * self.w * y[0];
        }
    }
    fn harmonic_exact(w: f64, t: f64) -> [f64; 2] {
        [(w * t).cos(), -w * (w * t).sin()]
    }

    /// Scalar y' = f(t, y) from a closure.
    struct Scalar<F: FnMut(f64, f64) -> f64>(F);
    impl<F: FnMut(f64, f64) -> f64> OdeSystem for Scalar<F> {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
            dydt[0] = (self.0)(t, y[0]);
        }
    }

    /// y' = A y, A = [[a, -b], [b, a]] (eigenvalues a ± ib).
    struct Spiral {
        a: f64,
        b: f64,
    }
    impl OdeSystem for Spiral {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
            dydt[0] = self.a * y[0] - self.b * y[1];
            dydt[1] = self.b * y[0] + self.a * y[1];
        }
    }

    fn opts(rtol: f64, atol: f64) -> Dopri5Options {
        Dopri5Options {
            rtol,
            atol,
            ..Default::default()
        }
    }

    /// Run the 22 Hz oscillator (x(0) = 1, v(0) = 0) over 1 s sampled at
    /// 10 kHz. Returns (max error relative to amplitude, max relative energy
    /// drift, samples, last sample time, stats).
    fn run_22hz(o: Dopri5Options) -> (f64, f64, usize, f64, Dopri5Stats) {
        let w = 2.0 * PI * 22.0;
        let mut sys = Harmonic { w, calls: 0 };
        let mut s = Dopri5::new(2, o);
        let e0 = 0.5 * w * w;
        let mut max_err: f64 = 0.0;
        let mut max_drift: f64 = 0.0;
        let mut count = 0usize;
        let mut last_t = f64::NAN;
        let stats = s
            .integrate_sampled(&mut sys, 0.0, &[1.0, 0.0], 1.0, 1e-4, |k, t, y| {
                assert_eq!(k, count);
                count += 1;
                last_t = t;
                let ex = harmonic_exact(w, t);
                max_err = max_err
                    .max((y[0] - ex[0]).abs())
                    .max((y[1] - ex[1]).abs() / w);
                let e = 0.5 * y[1] * y[1] + 0.5 * w * w * y[0] * y[0];
                max_drift = max_drift.max((e / e0 - 1.0).abs());
                ControlFlow::Continue(())
            })
            .expect("integration failed");
        assert_eq!(s.t(), 1.0);
        (max_err, max_drift, count, last_t, stats)
    }

    /// 22 Hz oscillator, 1 s (22 periods), 10 kHz samples, rtol 1e-10.
    /// Error is measured relative to the amplitude of each component
    /// (1 for x, w for v). Bound 1e-8 = 100 x rtol: the global error of a
    /// tolerance-proportional method after ~5e3 steps.
    /// Energy: DOPRI5 is not symplectic; its amplitude error shows up twice
    /// in E ~ A^2, so at rtol 1e-10 the drift is ~2.5e-9. The requested
    /// `drift < 1e-9` is therefore asserted at rtol 1e-11 (and `< 5e-9` at
    /// rtol 1e-10).
    #[test]
    fn harmonic_oscillator_22hz_sampled() {
        let (err, drift, count, last_t, st) = run_22hz(opts(1e-10, 1e-12));
        eprintln!("22 Hz rtol 1e-10: max rel err {err:.3e}, energy drift {drift:.3e}, {st:?}");
        assert_eq!(count, 10_001);
        assert_eq!(last_t, 1.0);
        assert!(err < 1e-8, "max_err = {err:e}");
        assert!(drift < 5e-9, "energy drift = {drift:e}");
        let (err, drift, _, _, st) = run_22hz(opts(1e-11, 1e-13));
        eprintln!("22 Hz rtol 1e-11: max rel err {err:.3e}, energy drift {drift:.3e}, {st:?}");
        assert!(err < 1e-9, "max_err = {err:e}");
        assert!(drift < 1e-9, "energy drift = {drift:e}");
    }

    /// Dense output inside steps vs step ends, adaptive, harmonic oscillator
    /// at rtol 1e-8.
    /// (a) Against the analytic solution: the interior error must be of the
    ///     same order as the step-end error (ratio < 3; both are dominated by
    ///     the accumulated global error).
    /// (b) Against the exact flow from the step's own start value (isolates
    ///     the interpolation error from the global error): the interpolant is
    ///     4th order, local error O(h^5), the same order as the controlled
    ///     embedded error estimate, so it must stay within a small multiple
    ///     of the tolerance (bound 10 * rtol relative to amplitude).
    #[test]
    fn dense_output_between_steps_same_order_as_step_ends() {
        let w = 2.0 * PI * 22.0;
        let rtol = 1e-8;
        let mut sys = Harmonic { w, calls: 0 };
        let mut s = Dopri5::new(2, opts(rtol, 1e-12));
        s.init(&mut sys, 0.0, &[1.0, 0.0]).unwrap();
        let mut buf = [0.0; 2];
        let (mut end_err, mut mid_err): (f64, f64) = (0.0, 0.0);
        let (mut end_loc, mut mid_loc): (f64, f64) = (0.0, 0.0);
        let rel = |y: &[f64], ex: [f64; 2]| (y[0] - ex[0]).abs().max((y[1] - ex[1]).abs() / w);
        // Exact flow of x'' = -w^2 x over tau from (x0, v0).
        let flow = |x0: f64, v0: f64, tau: f64| {
            let (sn, cs) = (w * tau).sin_cos();
            [x0 * cs + v0 / w * sn, -x0 * w * sn + v0 * cs]
        };
        let mut y_prev = [1.0, 0.0];
        while s.t() < 0.25 {
            s.step(&mut sys, 0.25).unwrap();
            end_err = end_err.max(rel(s.y(), harmonic_exact(w, s.t())));
            end_loc = end_loc.max(rel(s.y(), flow(y_prev[0], y_prev[1], s.h_last())));
            for th in [0.1, 0.3, 0.5, 0.7, 0.9] {
                let tq = s.t_prev() + th * s.h_last();
                s.dense(tq, &mut buf).unwrap();
                mid_err = mid_err.max(rel(&buf, harmonic_exact(w, tq)));
                mid_loc = mid_loc.max(rel(&buf, flow(y_prev[0], y_prev[1], tq - s.t_prev())));
            }
            y_prev.copy_from_slice(s.y());
        }
        eprintln!(
            "dense vs analytic: step ends {end_err:.3e}, interior {mid_err:.3e}; \
             local (vs exact flow): step ends {end_loc:.3e}, interior {mid_loc:.3e}"
        );
        assert!(end_err < 100.0 * rtol);
        assert!(
            mid_err < 3.0 * end_err,
            "interior {mid_err:e} vs ends {end_err:e}"
        );
        assert!(mid_loc < 10.0 * rtol, "local interior {mid_loc:e}");
    }

    /// Local accuracy of the continuous extension from exact initial data:
    /// one fixed step, interpolation error at theta = 0.5 must be O(h^5)
    /// (4th-order interpolant), i.e. a ratio ~32 when halving h; and the
    /// interpolant reproduces both step ends to rounding.
    #[test]
    fn dense_output_local_order_and_endpoints() {
        // Nonlinear, non-autonomous: y' = -2 t y^2, y = 1/(1+t^2), from t0 = 1
        // (at t0 = 0 the h^5 term vanishes by symmetry and the ratio is 64).
        let t0 = 1.0;
        let exact = |t: f64| 1.0 / (1.0 + t * t);
        let mut errs = Vec::new();
        for h in [0.1, 0.05, 0.025] {
            let mut sys = Scalar(|t: f64, y: f64| -2.0 * t * y * y);
            let o = Dopri5Options {
                fixed_step: Some(h),
                ..Default::default()
            };
            let mut s = Dopri5::new(1, o);
            s.init(&mut sys, t0, &[exact(t0)]).unwrap();
            s.step(&mut sys, t0 + h).unwrap();
            let mut out = [0.0];
            s.dense(s.t_prev(), &mut out).unwrap();
            assert_eq!(out[0], exact(t0));
            s.dense(s.t(), &mut out).unwrap();
            assert_relative_eq!(out[0], s.y()[0], max_relative = 4.0 * f64::EPSILON);
            s.dense(t0 + 0.5 * h, &mut out).unwrap();
            errs.push((out[0] - exact(t0 + 0.5 * h)).abs());
        }
        let r1 = errs[0] / errs[1];
        let r2 = errs[1] / errs[2];
        eprintln!("dense local errors {errs:?}, ratios {r1:.2} {r2:.2}");
        for r in [r1, r2] {
            assert!((20.0..=45.0).contains(&r), "ratio {r}");
        }
    }

    /// Fixed-step convergence: global error ~ C h^5, halving h must reduce it
    /// by 2^5 = 32 (accepted window 20..45), on a nonlinear non-autonomous
    /// problem and on the harmonic oscillator.
    #[test]
    fn fixed_step_global_order_five() {
        let run_scalar = |h: f64| {
            let mut sys = Scalar(|t: f64, y: f64| -2.0 * t * y * y);
            let o = Dopri5Options {
                fixed_step: Some(h),
                ..Default::default()
            };
            let mut s = Dopri5::new(1, o);
            s.integrate_sampled(&mut sys, 0.0, &[1.0], 1.0, 1.0, |_, _, _| {
                ControlFlow::Continue(())
            })
            .unwrap();
            assert_eq!(s.t(), 1.0);
            (s.y()[0] - 0.5).abs()
        };
        let run_osc = |h: f64| {
            let mut sys = Harmonic { w: 1.0, calls: 0 };
            let o = Dopri5Options {
                fixed_step: Some(h),
                ..Default::default()
            };
            let mut s = Dopri5::new(2, o);
            s.integrate_sampled(&mut sys, 0.0, &[1.0, 0.0], 10.0, 10.0, |_, _, _| {
                ControlFlow::Continue(())
            })
            .unwrap();
            let ex = harmonic_exact(1.0, 10.0);
            (s.y()[0] - ex[0]).abs().max((s.y()[1] - ex[1]).abs())
        };
        for (name, run) in [
            ("-2ty^2", &run_scalar as &dyn Fn(f64) -> f64),
            ("osc", &run_osc),
        ] {
            let e: Vec<f64> = [0.1, 0.05, 0.025].iter().map(|&h| run(h)).collect();
            let (r1, r2) = (e[0] / e[1], e[1] / e[2]);
            eprintln!("order {name}: errors {e:?}, ratios {r1:.2} {r2:.2}");
            assert!(e[2] > 1e-13, "{name}: errors too close to roundoff");
            for r in [r1, r2] {
                assert!((20.0..=45.0).contains(&r), "{name}: ratio {r}");
            }
        }
    }

    /// y' = -y on [0, 10] with a pure relative tolerance (atol negligible):
    /// relative error of DOPRI5 grows ~linearly with the number of steps;
    /// bound 1e-8 = 100 x rtol.
    #[test]
    fn exponential_decay() {
        let mut sys = Scalar(|_t: f64, y: f64| -y);
        let mut s = Dopri5::new(1, opts(1e-10, 1e-30));
        let mut max_rel: f64 = 0.0;
        let mut n = 0;
        let st = s
            .integrate_sampled(&mut sys, 0.0, &[1.0], 10.0, 0.01, |_, t, y| {
                n += 1;
                max_rel = max_rel.max((y[0] / (-t).exp() - 1.0).abs());
                ControlFlow::Continue(())
            })
            .unwrap();
        eprintln!("exp decay: max rel err {max_rel:.3e}, {st:?}");
        assert_eq!(n, 1001);
        assert!(max_rel < 1e-8, "{max_rel:e}");
        assert_relative_eq!(s.y()[0], (-10.0f64).exp(), max_relative = 1e-8);
    }

    /// y' = [[a,-b],[b,a]] y, eigenvalues -0.5 ± 3i: y = e^{at}(cos bt, sin bt).
    /// Error relative to the envelope e^{at}; bound 1e-8 = 100 x rtol.
    #[test]
    fn linear_system_complex_eigenvalues() {
        let (a, b) = (-0.5, 3.0);
        let mut sys = Spiral { a, b };
        let mut s = Dopri5::new(2, opts(1e-10, 1e-30));
        let mut max_rel: f64 = 0.0;
        let st = s
            .integrate_sampled(&mut sys, 0.0, &[1.0, 0.0], 10.0, 0.01, |_, t, y| {
                let env = (a * t).exp();
                let e0 = (y[0] - env * (b * t).cos()).abs();
                let e1 = (y[1] - env * (b * t).sin()).abs();
                max_rel = max_rel.max(e0.max(e1) / env);
                ControlFlow::Continue(())
            })
            .unwrap();
        eprintln!("spiral: max err/envelope {max_rel:.3e}, {st:?}");
        assert!(max_rel < 1e-8, "{max_rel:e}");
    }

    /// y' = y^2, y(0)=1 blows up at t=1; integrating to 2 must fail cleanly
    /// near t = 1 (not hang, not return Ok).
    #[test]
    fn blow_up_returns_error() {
        let mut sys = Scalar(|_t: f64, y: f64| y * y);
        let mut s = Dopri5::new(1, Dopri5Options::default());
        let r = s.integrate_sampled(&mut sys, 0.0, &[1.0], 2.0, 0.1, |_, _, _| {
            ControlFlow::Continue(())
        });
        eprintln!(
            "blow-up: {r:?}, t = {}, y = {:e}, {:?}",
            s.t(),
            s.y()[0],
            s.stats()
        );
        match r {
            Err(Dopri5Error::StepSizeUnderflow { t, .. }) | Err(Dopri5Error::NonFinite { t }) => {
                assert!((t - 1.0).abs() < 1e-6, "t = {t}");
            }
            other => panic!("unexpected result {other:?}"),
        }
        // Fixed step across the singularity: overflow/NaN must be detected.
        let mut sys = Scalar(|_t: f64, y: f64| y * y);
        let mut s = Dopri5::new(
            1,
            Dopri5Options {
                fixed_step: Some(0.01),
                ..Default::default()
            },
        );
        let r = s.integrate_sampled(&mut sys, 0.0, &[1.0], 2.0, 0.1, |_, _, _| {
            ControlFlow::Continue(())
        });
        assert!(matches!(r, Err(Dopri5Error::NonFinite { .. })), "{r:?}");
        assert!(all_finite(s.y()));
    }

    /// NaN in y0 / in f(t0, y0) / appearing later.
    #[test]
    fn non_finite_detection() {
        let mut s = Dopri5::new(1, Dopri5Options::default());
        let mut ok = Scalar(|_t: f64, y: f64| -y);
        let r = s.integrate_sampled(&mut ok, 0.0, &[f64::NAN], 1.0, 0.1, |_, _, _| {
            ControlFlow::Continue(())
        });
        assert_eq!(r, Err(Dopri5Error::NonFinite { t: 0.0 }));
        let mut bad = Scalar(|_t: f64, _y: f64| f64::NAN);
        let r = s.integrate_sampled(&mut bad, 0.0, &[1.0], 1.0, 0.1, |_, _, _| {
            ControlFlow::Continue(())
        });
        assert_eq!(r, Err(Dopri5Error::NonFinite { t: 0.0 }));
        // NaN for t > 0.5: adaptive run must stop with an error near 0.5.
        let mut late = Scalar(|t: f64, y: f64| if t > 0.5 { f64::INFINITY } else { -y });
        let r = s.integrate_sampled(&mut late, 0.0, &[1.0], 1.0, 0.1, |_, _, _| {
            ControlFlow::Continue(())
        });
        match r {
            Err(Dopri5Error::StepSizeUnderflow { t, .. }) | Err(Dopri5Error::NonFinite { t }) => {
                assert!((t - 0.5).abs() < 1e-6, "t = {t}")
            }
            other => panic!("unexpected {other:?}"),
        }
    }

    #[test]
    fn invalid_inputs() {
        let mut sys = Scalar(|_t: f64, y: f64| -y);
        let mut s = Dopri5::new(1, Dopri5Options::default());
        let cont = |_: usize, _: f64, _: &[f64]| ControlFlow::Continue(());
        let is_invalid = |r: Result<Dopri5Stats, Dopri5Error>| {
            matches!(r, Err(Dopri5Error::InvalidInput { .. }))
        };
        assert!(is_invalid(s.integrate_sampled(
            &mut sys,
            0.0,
            &[1.0],
            1.0,
            0.0,
            cont
        )));
        assert!(is_invalid(s.integrate_sampled(
            &mut sys,
            0.0,
            &[1.0],
            1.0,
            -0.1,
            cont
        )));
        assert!(is_invalid(s.integrate_sampled(
            &mut sys,
            0.0,
            &[1.0],
            1.0,
            f64::NAN,
            cont
        )));
        assert!(is_invalid(s.integrate_sampled(
            &mut sys,
            0.0,
            &[1.0],
            1.0,
            f64::INFINITY,
            cont
        )));
        assert!(is_invalid(s.integrate_sampled(
            &mut sys,
            1.0,
            &[1.0],
            0.5,
            0.1,
            cont
        )));
        assert!(is_invalid(s.integrate_sampled(
            &mut sys,
            0.0,
            &[1.0],
            f64::NAN,
            0.1,
            cont
        )));
        assert!(is_invalid(s.integrate_sampled(
            &mut sys,
            f64::NAN,
            &[1.0],
            1.0,
            0.1,
            cont
        )));
        assert!(is_invalid(s.integrate_sampled(
            &mut sys,
            0.0,
            &[1.0, 2.0],
            1.0,
            0.1,
            cont
        )));
        assert!(is_invalid(s.integrate_sampled(
            &mut sys,
            0.0,
            &[1.0],
            1e300,
            1e-300,
            cont
        )));
        // System dimension mismatch.
        let mut s2 = Dopri5::new(2, Dopri5Options::default());
        assert!(is_invalid(s2.integrate_sampled(
            &mut sys,
            0.0,
            &[1.0, 2.0],
            1.0,
            0.1,
            cont
        )));
        // Bad options.
        for o in [
            Dopri5Options {
                rtol: -1.0,
                ..Default::default()
            },
            Dopri5Options {
                atol: 0.0,
                ..Default::default()
            },
            Dopri5Options {
                h_init: Some(0.0),
                ..Default::default()
            },
            Dopri5Options {
                h_max: f64::NAN,
                ..Default::default()
            },
            Dopri5Options {
                safety: 1.5,
                ..Default::default()
            },
            Dopri5Options {
                fac_min: 0.0,
                ..Default::default()
            },
            Dopri5Options {
                fac_max: 0.5,
                ..Default::default()
            },
            Dopri5Options {
                beta: 0.3,
                ..Default::default()
            },
            Dopri5Options {
                fixed_step: Some(-1.0),
                ..Default::default()
            },
        ] {
            let mut s = Dopri5::new(1, o);
            assert!(
                is_invalid(s.integrate_sampled(&mut sys, 0.0, &[1.0], 1.0, 0.1, cont)),
                "{o:?}"
            );
        }
        // Low-level API misuse.
        let mut s = Dopri5::new(1, Dopri5Options::default());
        let mut buf = [0.0];
        assert!(matches!(
            s.step(&mut sys, 1.0),
            Err(Dopri5Error::InvalidInput { .. })
        ));
        s.init(&mut sys, 0.0, &[1.0]).unwrap();
        assert!(matches!(
            s.dense(0.0, &mut buf),
            Err(Dopri5Error::InvalidInput { .. })
        ));
        assert!(matches!(
            s.step(&mut sys, 0.0),
            Err(Dopri5Error::InvalidInput { .. })
        ));
        assert!(matches!(
            s.step(&mut sys, f64::NAN),
            Err(Dopri5Error::InvalidInput { .. })
        ));
        s.step(&mut sys, 1.0).unwrap();
        assert!(matches!(
            s.dense(s.t() + 1.0, &mut buf),
            Err(Dopri5Error::InvalidInput { .. })
        ));
        assert!(matches!(
            s.dense(s.t(), &mut [0.0; 2]),
            Err(Dopri5Error::InvalidInput { .. })
        ));
        let mut s0 = Dopri5::new(0, Dopri5Options::default());
        assert!(matches!(
            s0.init(&mut sys, 0.0, &[]),
            Err(Dopri5Error::InvalidInput { .. })
        ));
        // Display works.
        let msg = Dopri5Error::InvalidInput {
            what: "dt_out",
            value: f64::NAN,
        }
        .to_string();
        assert!(msg.contains("dt_out"));
    }

    /// FSAL accounting: rhs_evals = 1 (f(t0)) + 6 per attempted step
    /// (+1 for hinit). Checked against an independent call counter, in runs
    /// with and without rejections and with fixed steps.
    #[test]
    fn stats_exact_rhs_relation() {
        let w = 2.0 * PI * 22.0;
        let cont = |_: usize, _: f64, _: &[f64]| ControlFlow::Continue(());
        // Automatic initial step.
        let mut sys = Harmonic { w, calls: 0 };
        let mut s = Dopri5::new(2, opts(1e-10, 1e-12));
        let st = s
            .integrate_sampled(&mut sys, 0.0, &[1.0, 0.0], 1.0, 1e-3, cont)
            .unwrap();
        eprintln!("stats (hinit): {st:?}");
        assert_eq!(st.rhs_evals, sys.calls);
        assert_eq!(st.rhs_evals, 6 * (st.accepted + st.rejected) + 2);
        // Far too large h_init forces rejections.
        let mut sys = Harmonic { w, calls: 0 };
        let mut s = Dopri5::new(
            2,
            Dopri5Options {
                h_init: Some(0.5),
                ..opts(1e-10, 1e-12)
            },
        );
        let st = s
            .integrate_sampled(&mut sys, 0.0, &[1.0, 0.0], 1.0, 1e-3, cont)
            .unwrap();
        eprintln!("stats (h_init = 0.5): {st:?}");
        assert!(st.rejected > 0);
        assert_eq!(st.rhs_evals, sys.calls);
        assert_eq!(st.rhs_evals, 6 * (st.accepted + st.rejected) + 1);
        // Fixed step: 100 steps exactly.
        let mut sys = Harmonic { w: 1.0, calls: 0 };
        let mut s = Dopri5::new(
            2,
            Dopri5Options {
                fixed_step: Some(0.01),
                ..Default::default()
            },
        );
        let st = s
            .integrate_sampled(&mut sys, 0.0, &[1.0, 0.0], 1.0, 0.1, cont)
            .unwrap();
        assert_eq!((st.accepted, st.rejected), (100, 0));
        assert_eq!(st.rhs_evals, sys.calls);
        assert_eq!(st.rhs_evals, 6 * st.accepted + 1);
    }

    #[test]
    fn sample_grid_count_and_last_sample() {
        let mut sys = Scalar(|_t: f64, y: f64| -y);
        let mut s = Dopri5::new(1, Dopri5Options::default());
        for (t0, t_end, dt, expected, last_expected) in [
            (0.0, 1.0, 1e-4, 10_001usize, 1.0),
            (0.3, 1.0, 0.1, 8, 1.0),
            (0.7, 1.0, 0.1, 4, 1.0),
            (0.0, 0.3, 0.1, 4, 0.3),
            (1e6, 1e6 + 1.0, 1e-3, 1001, 1e6 + 1.0),
            (0.0, 1.05, 0.1, 11, 1.0),
            (2.0, 2.0, 0.1, 1, 2.0),
        ] {
            let mut ts: Vec<f64> = Vec::new();
            s.integrate_sampled(&mut sys, t0, &[1.0], t_end, dt, |k, t, y| {
                assert_eq!(k, ts.len());
                if k + 1 < expected {
                    assert_eq!(t, t0 + k as f64 * dt);
                }
                assert_relative_eq!(y[0], (t0 - t).exp(), max_relative = 1e-7);
                ts.push(t);
                ControlFlow::Continue(())
            })
            .unwrap();
            assert_eq!(ts.len(), expected, "({t0}, {t_end}, {dt})");
            assert_eq!(*ts.last().unwrap(), last_expected, "({t0}, {t_end}, {dt})");
            assert_eq!(s.t(), t_end);
            assert!(ts.windows(2).all(|p| p[1] > p[0]));
        }
    }

    #[test]
    fn break_stops_early() {
        let mut sys = Scalar(|_t: f64, y: f64| -y);
        let mut s = Dopri5::new(1, Dopri5Options::default());
        let mut n = 0;
        let r = s.integrate_sampled(&mut sys, 0.0, &[1.0], 100.0, 0.01, |k, _, _| {
            n += 1;
            if k == 5 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        });
        assert!(r.is_ok());
        assert_eq!(n, 6);
        assert!(s.t() < 1.0);
    }

    #[test]
    fn too_many_steps() {
        let mut sys = Scalar(|_t: f64, y: f64| -y);
        let mut s = Dopri5::new(
            1,
            Dopri5Options {
                max_steps: 10,
                ..Default::default()
            },
        );
        let r = s.integrate_sampled(&mut sys, 0.0, &[1.0], 100.0, 1.0, |_, _, _| {
            ControlFlow::Continue(())
        });
        assert!(
            matches!(r, Err(Dopri5Error::TooManySteps { steps: 10, .. })),
            "{r:?}"
        );
    }

    /// Low-level stepping lands exactly on the limit and h_max is honoured.
    #[test]
    fn step_api_limit_and_h_max() {
        let mut sys = Scalar(|_t: f64, y: f64| -y);
        let mut s = Dopri5::new(
            1,
            Dopri5Options {
                h_max: 0.05,
                ..Default::default()
            },
        );
        s.init(&mut sys, 0.0, &[1.0]).unwrap();
        let mut n = 0;
        while s.t() < 1.0 {
            s.step(&mut sys, 1.0).unwrap();
            assert!(s.h_last() <= 0.05 * 1.0000001);
            n += 1;
        }
        assert_eq!(s.t(), 1.0);
        assert!(n >= 20);
        assert_relative_eq!(s.y()[0], (-1.0f64).exp(), max_relative = 1e-9);
        assert_relative_eq!(s.dydt()[0], -s.y()[0]);
    }
}
