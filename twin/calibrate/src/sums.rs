//! The sums that let a least-squares fit run over a record of any length: the normal equations
//! of its rows ([`NormalEquations`], solved by [`crate::solve_normal`]) and the Newey–West score
//! covariance ([`NeweyWest`], the sandwich's middle for [`crate::LsqSolution::sandwich`]), each
//! accumulated a row or a score at a time.

use nalgebra::{DMatrix, DVector};

/// The normal equations of a weighted least-squares problem, `AᵀWᵀWA`, `AᵀWᵀWb` and `bᵀWᵀWb`,
/// which are all [`crate::solve_normal`] needs: a problem with far more rows than fit in memory is
/// accumulated row by row ([`NormalEquations::add_row`]) or block by block
/// ([`NormalEquations::add`]) and solved the same way as [`crate::solve_lsq`] solves its rows.
#[derive(Debug, Clone, PartialEq)]
pub struct NormalEquations {
    /// `AᵀWᵀWA`, `p × p` (row units squared over parameter units squared).
    pub gram: DMatrix<f64>,
    /// `AᵀWᵀWb`, length `p`.
    pub atb: DVector<f64>,
    /// `bᵀWᵀWb` (row units squared).
    pub btb: f64,
    /// Rows with non-zero weight.
    pub rows: usize,
}

impl NormalEquations {
    /// No rows yet, `p` parameters.
    pub fn new(p: usize) -> Self {
        Self {
            gram: DMatrix::zeros(p, p),
            atb: DVector::zeros(p),
            btb: 0.0,
            rows: 0,
        }
    }

    /// Adds the row `a·x = b` (weight 1).
    pub fn add_row(&mut self, a: &[f64], b: f64) {
        let p = self.atb.len();
        for i in 0..p {
            if a[i] == 0.0 {
                continue;
            }
            for j in 0..p {
                self.gram[(i, j)] += a[i] * a[j];
            }
            self.atb[i] += a[i] * b;
        }
        self.btb += b * b;
        self.rows += 1;
    }

    /// Adds the rows of `other` (same `p`); summing blocks of rows keeps the rounding of a long
    /// record's sums small (pairwise rather than one running sum).
    pub fn add(&mut self, other: &NormalEquations) {
        self.gram += &other.gram;
        self.atb += &other.atb;
        self.btb += other.btb;
        self.rows += other.rows;
    }
}

/// The Newey–West score covariance `Ω = Σ_{|l|≤L} (1 − |l|/(L+1)) Σ_g s_g s_{g+l}ᵀ` accumulated
/// one score at a time, in memory bounded by the lag (`L` scores): the streaming twin of
/// [`crate::LsqSolution::robust_covariance`], which it matches to rounding (test
/// `newey_west_stream_matches_the_fft_form`). Scores outside the pushed series count as zero,
/// as there.
///
/// With `h_g = Σ_{l=1}^{L} w_l s_{g−l}` (the weighted past) `Ω = Σ_g (s_g s_gᵀ + s_g h_gᵀ +
/// h_g s_gᵀ)`, and `h` follows from a box sum `B_g = Σ_{l=1}^{L} s_{g−l}` as
/// `h_{g+1} = h_g + w_1 s_g − B_g/(L+1)`, O(p²) per score; both sums are recomputed from the
/// stored scores every `L` scores so that their rounding does not grow with the record.
#[derive(Debug, Clone)]
pub struct NeweyWest {
    p: usize,
    lag: usize,
    /// The last `lag` scores, oldest first once full (ring, `lag × p`).
    ring: Vec<f64>,
    /// Next slot of the ring.
    head: usize,
    /// Scores pushed.
    groups: usize,
    h: Vec<f64>,
    boxsum: Vec<f64>,
    omega: DMatrix<f64>,
}

impl NeweyWest {
    /// An empty sum for `p` parameters and `lag` lags (Bartlett window; 0 = White's estimator).
    pub fn new(p: usize, lag: usize) -> Self {
        Self {
            p,
            lag,
            ring: vec![0.0; lag * p],
            head: 0,
            groups: 0,
            h: vec![0.0; p],
            boxsum: vec![0.0; p],
            omega: DMatrix::zeros(p, p),
        }
    }

    /// Adds the next score `s_g` (length `p`).
    pub fn push(&mut self, s: &[f64]) {
        let (p, lag) = (self.p, self.lag);
        for i in 0..p {
            for j in 0..p {
                self.omega[(i, j)] += s[i] * (s[j] + self.h[j]) + self.h[i] * s[j];
            }
        }
        if lag == 0 {
            self.groups += 1;
            return;
        }
        let l1 = (lag + 1) as f64;
        let w1 = lag as f64 / l1;
        // h_{g+1} = h_g + w_1 s_g − B_g/(L+1); B_{g+1} = B_g + s_g − s_{g−L}
        let slot = self.head * p;
        for j in 0..p {
            self.h[j] += w1 * s[j] - self.boxsum[j] / l1;
            let old = if self.groups >= lag {
                self.ring[slot + j]
            } else {
                0.0
            };
            self.boxsum[j] += s[j] - old;
        }
        self.ring[slot..slot + p].copy_from_slice(&s[..p]);
        self.head = (self.head + 1) % lag;
        self.groups += 1;
        if self.head == 0 {
            // Exact h and B from the stored scores: slot (head + k) % lag holds s_{g+1−lag+k}.
            self.h.iter_mut().for_each(|v| *v = 0.0);
            self.boxsum.iter_mut().for_each(|v| *v = 0.0);
            let stored = self.groups.min(lag);
            for back in 1..=stored {
                let slot = ((self.head + lag - back) % lag) * p;
                let w = 1.0 - back as f64 / l1;
                for j in 0..p {
                    self.h[j] += w * self.ring[slot + j];
                    self.boxsum[j] += self.ring[slot + j];
                }
            }
        }
    }

    /// Scores pushed so far (the `G` of the sandwich's `G/(G − p)`).
    pub fn groups(&self) -> usize {
        self.groups
    }

    /// Ω so far, `p × p`.
    pub fn omega(&self) -> &DMatrix<f64> {
        &self.omega
    }
}
