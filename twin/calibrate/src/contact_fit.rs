//! Formulation (c): casing contact stiffness and clearance from the
//! penetration–force relation.
//!
//! With the rotor parameters known (or fitted by
//! [`crate::equation_error`] on the contact-free part, see
//! [`contact_free_mask`]) the equation of motion leaves the contact force
//! as its residual:
//!
//! ```text
//! F_c = m Z̈ + c Ż + k Z + U Ë          (Z = Z_m − o − R E, filtered)
//! ```
//!
//! Along the radius `r̂ = Z/|Z|` the model is `F_r = Re(F_c r̂*) = −K_s (r − δ)
//! = −K_s r + P` with `P = K_s δ`: linear in `(K_s, P)`. The QP (Clarabel)
//! has `K_s ≥ 0`, `P ≥ 0` (i.e. `δ ≥ 0`) and `P − r_min K_s ≤ 0` (i.e.
//! `δ ≤ r_min`, the smallest radius among the contact samples). Friction is
//! tangential and does not enter the radial rows; it is estimated
//! afterwards as `μ = −Σ F_t sgn(Ω) F_N / Σ F_N²` for information.
//!
//! Derivatives are spectral ([`crate::spectral_derivatives`]).
//! The contact force is not an LTI function of the signals, so here the
//! low-pass has to pass the contact force's spectrum; its cut-off trades
//! the smearing of the force at the start and end of each contact episode
//! (cut-off too low: `K_s` biased low) against noise, whose
//! errors-in-variables bias grows like the cube of the cut-off (noise in
//! `r` correlates with `m n̈` in `F_r`; cut-off too high: `K_s` and `δ`
//! biased high). Default: flat to 3×, zero from 6× the top 1X frequency
//! (capped at Nyquist) — for the bench rotor run up through a 1 mm casing
//! (one long rubbing episode, penetration ≤ 75 µm) this gave |ΔK_s| ≤ 2.2 %
//! and |Δδ| ≤ 1.1 µm at 30 dB over six noise seeds, against +77 % / +18 µm
//! with the band at 250–400 Hz and −2.5 % / −0.7 µm (mean) with the
//! equation-error band (1.15–1.6×). Bouncing
//! contacts (many short episodes, in-contact frequency `√((k+K_s)/m)` above
//! the pass band) need a wider band. Standard errors: Newey–West sandwich
//! over the (correlated) contact samples, Bartlett window of
//! [`LowPass::edge_samples`] lags, as in (a); `δ = P/K_s` by the delta
//! method.

use super::{spectral_derivatives, CalibrationError, JeffcottParams, LowPass, ProbeErrors, Result};
use crate::passes::{for_each_block, InMemory, RecordPasses, DEFAULT_BLOCK_SAMPLES};
use crate::record::Samples;
use crate::{solve_normal, NeweyWest, NormalEquations};
use nalgebra::{DMatrix, DVector};
use rustfft::num_complex::Complex64;
use std::time::Instant;
use twin_signal::probes::ProbeRecord;

/// Which samples are in contact.
#[derive(Debug, Clone, PartialEq)]
pub enum ContactSelection {
    /// Samples whose radius `|Z − o − R e^{iφ}|` exceeds the value \[m\].
    RadiusAbove(f64),
    /// Explicit mask (`true` = in contact), one entry per sample.
    Mask(Vec<bool>),
    /// Profile fit of the hinge model `F_r = −K_s max(r − δ, 0)` over all
    /// samples (grid over δ between the median and the largest radius,
    /// then golden-section refinement, `K_s` by linear least squares for
    /// each δ), then `selection = {r > δ̂}`, re-selected with the QP's δ
    /// until it no longer changes (if it still changes after
    /// `max_iterations`, the last selection is used and
    /// [`ContactFit::iterations`] equals `max_iterations`; seen at 10 dB).
    /// Assumes at least half of the samples are out of contact.
    Auto,
}

/// Options of [`fit_contact`].
#[derive(Debug, Clone, PartialEq)]
pub struct ContactFitOptions {
    /// Low-pass of the differentiator; `None` = flat to 3×, zero from 6×
    /// the record's top 1X frequency (see module docs).
    pub lowpass: Option<LowPass>,
    /// Samples dropped at each end; `None` = [`LowPass::edge_samples`].
    pub edge_samples: Option<usize>,
    /// Contact sample selection.
    pub selection: ContactSelection,
    /// Iteration limit of [`ContactSelection::Auto`] (default 30).
    pub max_iterations: usize,
    /// Samples per block of the differentiator; `None` =
    /// [`DEFAULT_BLOCK_SAMPLES`] or ten edges, whichever is more.
    pub block_samples: Option<usize>,
}

impl Default for ContactFitOptions {
    fn default() -> Self {
        Self {
            lowpass: None,
            edge_samples: None,
            selection: ContactSelection::Auto,
            max_iterations: 30,
            block_samples: None,
        }
    }
}

/// Result of [`fit_contact`].
#[derive(Debug, Clone, PartialEq)]
pub struct ContactFit {
    /// Contact stiffness `K_s` \[N/m\].
    pub stiffness: f64,
    /// Radial clearance `δ` \[m\].
    pub clearance: f64,
    /// Standard error of `K_s` \[N/m\].
    pub stiffness_se: f64,
    /// Standard error of `δ` \[m\].
    pub clearance_se: f64,
    /// Friction coefficient estimated from the tangential residual (information only).
    pub friction: f64,
    /// Samples used as in contact.
    pub contact_samples: usize,
    /// Smallest / largest radius among them \[m\].
    pub radius_range: (f64, f64),
    /// `λmax/λmin` of the weighted normal matrix (unit-dependent).
    pub condition_number: f64,
    /// Same after column equilibration.
    pub scaled_condition_number: f64,
    /// Clarabel status.
    pub solver_status: String,
    /// Which constraints are active: any of "stiffness >= 0", "clearance >= 0", "clearance <= r_min".
    pub active_constraints: Vec<&'static str>,
    /// Selection iterations (1 unless `Auto`).
    pub iterations: usize,
    /// How the covariance behind the standard errors was estimated.
    pub covariance: String,
    /// Wall time \[s\].
    pub elapsed_s: f64,
}

/// Bins of the radius histogram: the contact selection and the hinge profile are resolved to
/// `r_max / 65 536` (about 17 nm for a 1.1 mm orbit).
const RADIUS_BINS: usize = 1 << 16;

/// Sums over a set of samples of the radius `r` \[m\], the radial residual force `F_r` \[N\] and
/// the tangential one signed by the spin, `F_t sgn Ω` \[N\]: what the radial fit, the hinge
/// profile and the friction estimate need of them.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Moments {
    n: usize,
    r_min: f64,
    r_max: f64,
    s1: f64,
    s2: f64,
    f1: f64,
    rf: f64,
    f2: f64,
    t1: f64,
    tr: f64,
}

impl Default for Moments {
    fn default() -> Self {
        Self {
            n: 0,
            r_min: f64::INFINITY,
            r_max: 0.0,
            s1: 0.0,
            s2: 0.0,
            f1: 0.0,
            rf: 0.0,
            f2: 0.0,
            t1: 0.0,
            tr: 0.0,
        }
    }
}

impl Moments {
    fn push(&mut self, r: f64, fr: f64, ft_sgn: f64) {
        self.n += 1;
        self.r_min = self.r_min.min(r);
        self.r_max = self.r_max.max(r);
        self.s1 += r;
        self.s2 += r * r;
        self.f1 += fr;
        self.rf += r * fr;
        self.f2 += fr * fr;
        self.t1 += ft_sgn;
        self.tr += r * ft_sgn;
    }
    fn add(&mut self, o: &Moments) {
        self.n += o.n;
        self.r_min = self.r_min.min(o.r_min);
        self.r_max = self.r_max.max(o.r_max);
        self.s1 += o.s1;
        self.s2 += o.s2;
        self.f1 += o.f1;
        self.rf += o.rf;
        self.f2 += o.f2;
        self.t1 += o.t1;
        self.tr += o.tr;
    }
}

/// The samples' moments by radius: bin `j` holds `j·w ≤ r < (j+1)·w`; the width doubles (pairs
/// of bins merge, exactly) whenever a radius beyond the last bin arrives.
struct RadiusHistogram {
    width: f64,
    bins: Vec<Moments>,
}

impl RadiusHistogram {
    fn new() -> Self {
        Self {
            width: 0.0,
            bins: vec![Moments::default(); RADIUS_BINS],
        }
    }
    fn push(&mut self, r: f64, fr: f64, ft_sgn: f64) {
        if self.width == 0.0 {
            self.width = 2.0 * r / RADIUS_BINS as f64;
        }
        while r >= self.width * RADIUS_BINS as f64 {
            for j in 0..RADIUS_BINS / 2 {
                let mut m = self.bins[2 * j];
                m.add(&self.bins[2 * j + 1]);
                self.bins[j] = m;
            }
            for b in &mut self.bins[RADIUS_BINS / 2..] {
                *b = Moments::default();
            }
            self.width *= 2.0;
        }
        let j = ((r / self.width) as usize).min(RADIUS_BINS - 1);
        self.bins[j].push(r, fr, ft_sgn);
    }
    /// The first bin whose lower edge is at or above `d` \[m\] (nearest edge).
    fn bin_of(&self, d: f64) -> usize {
        if self.width > 0.0 {
            ((d / self.width).round().max(0.0) as usize).min(RADIUS_BINS)
        } else {
            0
        }
    }
    fn above(&self, j: usize) -> Moments {
        let mut m = Moments::default();
        for b in &self.bins[j.min(RADIUS_BINS)..] {
            m.add(b);
        }
        m
    }
    fn total(&self) -> Moments {
        self.above(0)
    }
    /// Lower edge \[m\] of the bin holding the sample of rank `k` (0 = smallest radius).
    fn rank_edge(&self, k: usize) -> usize {
        let mut seen = 0;
        for (j, b) in self.bins.iter().enumerate() {
            seen += b.n;
            if seen > k {
                return j;
            }
        }
        RADIUS_BINS - 1
    }
}

struct Lin {
    k: f64,
    p: f64,
    sol: crate::LsqSolution,
    r_min: f64,
    r_max: f64,
    active: Vec<&'static str>,
}

/// The radial fit `F_r = −K_s r + P` over the samples summed in `m`, with `K_s ≥ 0`, `P ≥ 0` and
/// `P ≤ r_min K_s`; classical covariance (the robust one needs the samples again).
fn fit_selected(m: &Moments) -> Result<Lin> {
    if m.n < 8 {
        return Err(CalibrationError::TooFewSamples {
            field: "contact samples",
            value: m.n,
            required: 8,
        });
    }
    let mut ne = NormalEquations::new(2);
    ne.gram[(0, 0)] = m.s2;
    ne.gram[(0, 1)] = -m.s1;
    ne.gram[(1, 0)] = -m.s1;
    ne.gram[(1, 1)] = m.n as f64;
    ne.atb[0] = -m.rf;
    ne.atb[1] = m.f1;
    ne.btb = m.f2;
    ne.rows = m.n;
    let lower = [0.0, 0.0];
    let g = DMatrix::from_row_slice(1, 2, &[-m.r_min, 1.0]);
    let h = DVector::from_vec(vec![0.0]);
    let names = ["contact stiffness K_s", "K_s * clearance"];
    let sol = solve_normal(&ne, Some(&lower), None, Some((&g, &h)), Some(&names))?;
    let active = sol
        .active_constraints
        .iter()
        .filter_map(|&c| match c {
            0 => Some("stiffness >= 0"),
            2 => Some("clearance >= 0"),
            4 => Some("clearance <= r_min"),
            _ => None,
        })
        .collect();
    Ok(Lin {
        k: sol.x[0],
        p: sol.x[1],
        sol,
        r_min: m.r_min,
        r_max: m.r_max,
        active,
    })
}

/// The bin edge (index) minimising the residual of the hinge model `F_r = −K_s max(r − δ, 0)`
/// over all samples, for `δ` between the median radius and the 8th largest.
fn hinge_profile(h: &RadiusHistogram) -> Result<usize> {
    let total = h.total();
    let n = total.n;
    if n < 16 {
        return Err(CalibrationError::TooFewSamples {
            field: "samples for the contact selection",
            value: n,
            required: 16,
        });
    }
    let (lo, hi) = (h.rank_edge(n / 2), h.rank_edge(n - 8));
    if hi <= lo {
        return Err(CalibrationError::NotIdentifiable {
            parameters: "contact clearance".into(),
            reason: "the radii do not spread above their median: no contact episode".into(),
        });
    }
    // suffix sums from the top bin down
    let mut best = (f64::INFINITY, lo);
    let mut m = h.above(hi + 1);
    for j in (lo..=hi).rev() {
        m.add(&h.bins[j]);
        let d = j as f64 * h.width;
        let sxx = m.s2 - 2.0 * d * m.s1 + d * d * m.n as f64;
        let sxy = -(m.rf - d * m.f1);
        let rss = if sxx > 0.0 {
            let k = (sxy / sxx).max(0.0);
            total.f2 - 2.0 * k * sxy + k * k * sxx
        } else {
            total.f2
        };
        if rss < best.0 {
            best = (rss, j);
        }
    }
    Ok(best.1)
}

/// Fit the casing stiffness and clearance (formulation c) given the rotor
/// parameters and probe errors (e.g. from
/// [`crate::equation_error::fit_equation_error`]).
pub fn fit_contact(
    rec: &ProbeRecord,
    rotor: &JeffcottParams,
    probe: &ProbeErrors,
    opts: &ContactFitOptions,
) -> Result<ContactFit> {
    fit_contact_passes(&InMemory::new(rec)?, rotor, probe, opts)
}

/// [`fit_contact`] over a record read in passes (a [`crate::ProbeFile`] streams its CSV): the
/// first pass sums the residual force's moments by radius (a histogram of 65 536 bins, so the
/// selection and the hinge profile are resolved to the largest radius / 65 536), the second the
/// Newey–West scores of the selected samples; memory bounded by the block and the histogram.
pub fn fit_contact_passes(
    rec: &dyn RecordPasses,
    rotor: &JeffcottParams,
    probe: &ProbeErrors,
    opts: &ContactFitOptions,
) -> Result<ContactFit> {
    let start = Instant::now();
    rotor.validate()?;
    let info = *rec.info();
    let (n, dt) = (info.samples, info.dt);
    let lp = match opts.lowpass {
        Some(lp) => lp,
        None => {
            let fmax = info.max_abs_speed() / (2.0 * std::f64::consts::PI);
            if !(fmax > 0.0) {
                return Err(super::out_of_range(
                    "record max |speed|",
                    fmax,
                    "(0, inf) rad/s (the rotor must turn)",
                ));
            }
            let nyq = 0.5 / dt;
            let stop = (6.0 * fmax).min(nyq);
            LowPass {
                pass_hz: (3.0 * fmax).min(0.5 * stop),
                stop_hz: stop,
            }
        }
    };
    let edge = opts.edge_samples.unwrap_or_else(|| lp.edge_samples(dt));
    let lag = lp.edge_samples(dt);
    match &opts.selection {
        ContactSelection::RadiusAbove(r0) if !(r0.is_finite() && *r0 >= 0.0) => {
            return Err(super::out_of_range(
                "ContactSelection::RadiusAbove",
                *r0,
                "[0, inf) m",
            ));
        }
        ContactSelection::Mask(m) if m.len() != n => {
            return Err(CalibrationError::Length {
                field: "ContactSelection::Mask",
                value: m.len(),
                allowed: format!("{n} (the record length)"),
            });
        }
        ContactSelection::Auto if opts.max_iterations == 0 => {
            return Err(super::out_of_range(
                "ContactFitOptions::max_iterations",
                0.0,
                "[1, inf)",
            ));
        }
        _ => {}
    }
    let o = Complex64::new(probe.offset_x, probe.offset_y);
    let ro = Complex64::new(probe.runout_c, probe.runout_s);
    let u = rotor.unbalance_vector();
    let block = opts
        .block_samples
        .unwrap_or(DEFAULT_BLOCK_SAMPLES.max(10 * edge));
    // The residual force of every row: (global index, r, F_r, F_t sgn Ω).
    let residuals = |f: &mut dyn FnMut(usize, f64, f64, f64)| -> Result<()> {
        for_each_block(rec, block, edge, edge, &mut |b| {
            if b.rows.is_empty() {
                return Ok(());
            }
            let [z0, z1, z2] = spectral_derivatives(b.z, dt, &lp)?;
            let [e0, e1, e2] = spectral_derivatives(b.e, dt, &lp)?;
            for i in b.rows.clone() {
                let z = z0[i] - o - ro * e0[i];
                let zd = z1[i] - ro * e1[i];
                let zdd = z2[i] - ro * e2[i];
                let force = zdd * rotor.mass + zd * rotor.damping + z * rotor.stiffness + u * e2[i];
                let r = z.norm();
                if r == 0.0 {
                    continue;
                }
                let proj = force * (z / r).conj();
                f(b.start + i, r, proj.re, proj.im * b.speed[i].signum());
            }
            Ok(())
        })
    };
    // Pass 1: the moments by radius (and of the masked samples).
    let mut hist = RadiusHistogram::new();
    let mut masked = Moments::default();
    let mask = match &opts.selection {
        ContactSelection::Mask(m) => Some(m),
        _ => None,
    };
    residuals(&mut |i, r, fr, ft| {
        hist.push(r, fr, ft);
        if mask.is_some_and(|m| m[i]) {
            masked.push(r, fr, ft);
        }
    })?;
    let (sel_bin, iterations) = match &opts.selection {
        ContactSelection::RadiusAbove(r0) => (Some(hist.bin_of(*r0)), 1),
        ContactSelection::Mask(_) => (None, 1),
        ContactSelection::Auto => {
            let mut j = hinge_profile(&hist)?;
            let mut it = 1;
            // refine: reselect with the QP's clearance until stable
            while it < opts.max_iterations {
                let lin = fit_selected(&hist.above(j))?;
                if lin.k <= 0.0 {
                    break;
                }
                let new = hist.bin_of(lin.p / lin.k);
                it += 1;
                if new == j || hist.above(new).n < 8 {
                    break;
                }
                j = new;
            }
            (Some(j), it)
        }
    };
    let sel = match sel_bin {
        Some(j) => hist.above(j),
        None => masked,
    };
    let mut lin = fit_selected(&sel)?;
    let (k, p) = (lin.k, lin.p);
    // Pass 2: the selected samples' scores (concatenated in time order), for Newey–West.
    let selected = |i: usize, r: f64| match sel_bin {
        Some(j) => ((r / hist.width) as usize).min(RADIUS_BINS - 1) >= j,
        None => mask.is_some_and(|m| m[i]),
    };
    let mut nw = NeweyWest::new(2, lag.min(sel.n.saturating_sub(1)));
    let mut rss = 0.0;
    residuals(&mut |i, r, fr, _| {
        if selected(i, r) {
            let e = -k * r + p - fr;
            rss += e * e;
            nw.push(&[-r * e, e]);
        }
    })?;
    if nw.groups() != sel.n {
        return Err(CalibrationError::Changed(format!(
            "{} contact samples in the first pass, {} in the second",
            sel.n,
            nw.groups()
        )));
    }
    lin.sol.set_rss(rss);
    let cov = lin.sol.sandwich(nw.omega(), nw.groups())?;
    let (clearance, clearance_se) = if k > 0.0 {
        let d = p / k;
        let jk = -p / (k * k);
        let jp = 1.0 / k;
        let var = jk * jk * cov[(0, 0)] + 2.0 * jk * jp * cov[(0, 1)] + jp * jp * cov[(1, 1)];
        (d, var.max(0.0).sqrt())
    } else {
        (f64::NAN, f64::INFINITY)
    };
    // friction from the tangential residual: μ = −Σ F_t sgn Ω F_N / Σ F_N², F_N = K_s (r − δ)
    let num = -k * (sel.tr - clearance * sel.t1);
    let den = k * k * (sel.s2 - 2.0 * clearance * sel.s1 + clearance * clearance * sel.n as f64);
    let friction = if den > 0.0 { num / den } else { f64::NAN };
    Ok(ContactFit {
        stiffness: k,
        clearance,
        stiffness_se: cov[(0, 0)].max(0.0).sqrt(),
        clearance_se,
        friction,
        contact_samples: sel.n,
        radius_range: (lin.r_min, lin.r_max),
        condition_number: lin.sol.condition_number,
        scaled_condition_number: lin.sol.scaled_condition_number,
        solver_status: format!("{:?}", lin.sol.status),
        active_constraints: lin.active,
        iterations,
        covariance: format!(
            "Newey-West HAC, Bartlett, {lag} lags (samples; contact samples concatenated)"
        ),
        elapsed_s: start.elapsed().as_secs_f64(),
    })
}

/// Mask (`true` = usable) of the samples that are safely out of contact:
/// radius about the record mean (a proxy for the probe offset) at most
/// `radius` \[m\], with `guard_s` \[s\] removed on both sides of every
/// sample above it (the differentiator's filter spreads the contact force
/// by about [`LowPass::edge_samples`]).
pub fn contact_free_mask(rec: &ProbeRecord, radius: f64, guard_s: f64) -> Result<Vec<bool>> {
    if !(radius.is_finite() && radius > 0.0) {
        return Err(super::out_of_range("radius", radius, "(0, inf) m"));
    }
    if !(guard_s.is_finite() && guard_s >= 0.0) {
        return Err(super::out_of_range("guard_s", guard_s, "[0, inf) s"));
    }
    let rec = Samples::of(rec)?;
    let z = rec.z();
    let n = z.len();
    let mean = z.iter().sum::<Complex64>() / n as f64;
    let g = (guard_s / rec.dt()).ceil() as usize;
    let mut mask = vec![true; n];
    for i in 0..n {
        if (z[i] - mean).norm() > radius {
            let lo = i.saturating_sub(g);
            let hi = (i + g + 1).min(n);
            for m in &mut mask[lo..hi] {
                *m = false;
            }
        }
    }
    Ok(mask)
}

#[cfg(test)]
mod tests {
    use super::super::equation_error::{fit_equation_error, EquationErrorOptions};
    use super::super::testkit::*;
    use super::super::*;
    use super::*;

    fn casing() -> Casing {
        Casing {
            clearance: 1.0e-3,
            stiffness: 2e5,
            friction: 0.0,
        }
    }

    fn probe() -> ProbeErrors {
        ProbeErrors {
            offset_x: 80e-6,
            offset_y: -45e-6,
            ..Default::default()
        }
    }

    fn contact_params() -> JeffcottParams {
        bench_params()
    }

    fn report(label: &str, f: &ContactFit) {
        println!(
            "[c] {label}: K_s {:+.3} % (±{:.3}), delta error {:+.3} um (±{:.3}), mu {:.4}, {} samples, r in [{:.4}, {:.4}] mm, it {}, cond {:.3e} scaled {:.3e}, active {:?}, {:.1} ms",
            pct(f.stiffness, 2e5),
            100.0 * f.stiffness_se / 2e5,
            (f.clearance - 1e-3) * 1e6,
            f.clearance_se * 1e6,
            f.friction,
            f.contact_samples,
            f.radius_range.0 * 1e3,
            f.radius_range.1 * 1e3,
            f.iterations,
            f.condition_number,
            f.scaled_condition_number,
            f.active_constraints,
            f.elapsed_s * 1e3
        );
    }

    #[test]
    fn blocks_and_the_streamed_exclusion_agree_with_the_whole_record() {
        let p = contact_params();
        let rec = add_noise(&runup(&p, 1600.0, 8.0, Some(casing()), probe()), 30.0, 77);
        let whole = fit_contact(&rec, &p, &probe(), &ContactFitOptions::default()).unwrap();
        let cut = fit_contact(
            &rec,
            &p,
            &probe(),
            &ContactFitOptions {
                block_samples: Some(1),
                ..Default::default()
            },
        )
        .unwrap();
        let dk = (cut.stiffness - whole.stiffness) / whole.stiffness_se;
        let dd = (cut.clearance - whole.clearance) / whole.clearance_se;
        println!(
            "[c] blocks vs whole: K_s {dk:+.3e} SE, delta {dd:+.3e} SE, {} vs {} samples",
            cut.contact_samples, whole.contact_samples
        );
        // measured 2.7e-3 and 2.4e-3 standard errors
        assert!(dk.abs() < 0.03 && dd.abs() < 0.03, "{dk} {dd}");
        // The contact-free rows found block by block are the mask's.
        let spec = FitSpec::mass_known(p.mass);
        let masked = EquationErrorOptions {
            mask: Some(contact_free_mask(&rec, 0.9e-3, 0.3).unwrap()),
            ..Default::default()
        };
        let streamed = EquationErrorOptions {
            exclude_contact: Some(crate::equation_error::ContactExclusion {
                radius: 0.9e-3,
                guard_s: 0.3,
            }),
            block_samples: Some(1),
            ..Default::default()
        };
        let a = fit_equation_error(&rec, &spec, &masked).unwrap();
        let b = fit_equation_error(&rec, &spec, &streamed).unwrap();
        println!(
            "[c] exclusion in blocks vs mask: {} vs {} rows, k {:+.2e} SE",
            b.diagnostics.rows,
            a.diagnostics.rows,
            (b.params.stiffness - a.params.stiffness) / a.std_errors.stiffness
        );
        assert_eq!(a.diagnostics.rows, b.diagnostics.rows);
    }

    #[test]
    fn contact_runup() {
        let p = contact_params();
        let clean = runup(&p, 1600.0, 8.0, Some(casing()), probe());
        let z = Samples::of(&clean).unwrap().z();
        let o = Complex64::new(80e-6, -45e-6);
        let n_contact = z.iter().filter(|q| (*q - o).norm() > 1e-3).count();
        let r_max = z.iter().map(|q| (q - o).norm()).fold(0.0, f64::max);
        println!(
            "[c] record: {} of {} samples in contact, max r {:.4} mm",
            n_contact,
            z.len(),
            r_max * 1e3
        );
        assert!(n_contact > 500);
        let bench = runup(&bench_params(), 1600.0, 8.0, None, ProbeErrors::default());
        let r_bench = Samples::of(&bench)
            .unwrap()
            .z()
            .iter()
            .map(|q| q.norm())
            .fold(0.0, f64::max);
        println!(
            "[c] (same rotor without casing: max r {:.4} mm)",
            r_bench * 1e3
        );

        // true rotor parameters, noise-free and 30 dB
        for (label, rec) in [
            ("noise-free", clean.clone()),
            ("30 dB", add_noise(&clean, 30.0, 77)),
        ] {
            let f = fit_contact(&rec, &p, &probe(), &ContactFitOptions::default()).unwrap();
            report(&format!("{label}, true rotor"), &f);
            assert!((f.clearance - 1e-3).abs() < 2e-6);
            assert!(pct(f.stiffness, 2e5).abs() < 5.0);
            assert!(cfg!(debug_assertions) || f.elapsed_s < 1.0);
        }

        // rotor fitted by (a) on the contact-free part, mass known
        let rec = add_noise(&clean, 30.0, 78);
        let mask = contact_free_mask(&rec, 0.9e-3, 0.3).unwrap();
        let ee = EquationErrorOptions {
            mask: Some(mask),
            ..Default::default()
        };
        let rotor = fit_equation_error(&rec, &FitSpec::mass_known(p.mass), &ee).unwrap();
        println!(
            "[c] (a) on contact-free part: k {:+.3} %, c {:+.3} %, U {:+.3} %, {} rows",
            pct(rotor.params.stiffness, p.stiffness),
            pct(rotor.params.damping, p.damping),
            pct(rotor.params.unbalance, p.unbalance),
            rotor.diagnostics.rows
        );
        let f = fit_contact(
            &rec,
            &rotor.params,
            &rotor.probe,
            &ContactFitOptions::default(),
        )
        .unwrap();
        report("30 dB, rotor from (a)", &f);
        assert!((f.clearance - 1e-3).abs() < 2e-6);
        assert!(pct(f.stiffness, 2e5).abs() < 5.0);

        // rerun with the fitted casing
        let prof = SpeedProfile::from_record(&rec);
        let opts = SimulationOptions {
            dt: rec.dt,
            samples: rec.len(),
            substeps: 10,
            initial: [0.0; 4],
            casing: Some(Casing {
                clearance: f.clearance,
                stiffness: f.stiffness,
                friction: 0.0,
            }),
            probe: rotor.probe,
        };
        let sim = simulate(&rotor.params, &prof, &opts).unwrap();
        let rr = relative_rms(&sim, &clean).unwrap();
        println!("[c] rerun with fitted rotor + casing: relative RMS vs clean {rr:.4}");
        assert!(rr < 0.05);
    }

    #[test]
    fn contact_with_friction_and_explicit_selection() {
        let p = contact_params();
        let cs = Casing {
            friction: 0.05,
            ..casing()
        };
        let clean = runup(&p, 1600.0, 8.0, Some(cs), probe());
        let rec = add_noise(&clean, 30.0, 79);
        let f = fit_contact(&rec, &p, &probe(), &ContactFitOptions::default()).unwrap();
        report("30 dB, mu = 0.05, Auto", &f);
        assert!((f.clearance - 1e-3).abs() < 2e-6);
        assert!(pct(f.stiffness, 2e5).abs() < 5.0);
        let o = ContactFitOptions {
            selection: ContactSelection::RadiusAbove(1.01e-3),
            ..Default::default()
        };
        let f = fit_contact(&rec, &p, &probe(), &o).unwrap();
        report("30 dB, mu = 0.05, r > 1.01 mm", &f);
        assert!((f.clearance - 1e-3).abs() < 2e-6);
        assert!(pct(f.stiffness, 2e5).abs() < 5.0);
    }
}
