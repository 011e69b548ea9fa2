//! Quadratic eigenproblem `M q̈ + Ω G q̇ + K q = 0` of a [`LinearRotor`], whirl labelling,
//! mode tracking and the Campbell diagram.
//!
//! **Method.** With `M = L_M L_Mᵀ`, `K = L_K L_Kᵀ` (Cholesky; both must be SPD) and the
//! 2n-state `y = [L_Kᵀ q; L_Mᵀ q̇]`, the equations become `ẏ = A y` with the real
//! **skew-symmetric** state matrix
//!
//! ```text
//!     A = [  0    Cᵀ ]      C = L_M⁻¹ L_K,   Ĝ = Ω L_M⁻¹ G L_M⁻ᵀ
//!         [ −C   −Ĝ  ]
//! ```
//!
//! (the first-order form `M* ẋ + G* x = 0`, `M* = diag(K, M)`, `G* = [[0, −K], [K, ΩG]]`,
//! symmetrised by `M*`'s Cholesky factor). Its eigenvalues are exactly `±iω`; `A` is normal, so
//! its real Schur form (nalgebra's Francis double-shift QR) is block diagonal with one 2×2 block
//! per mode and the Schur vectors span each block's invariant plane: the eigenvector is read off
//! the block, no inverse iteration needed, and the eigenvectors are orthonormal in the energy
//! norm. `q = L_K⁻ᵀ y_top`.
//!
//! **Damped rotors.** With a damping matrix `C` (the bearings' dampers), `ẏ_bot` gains
//! `−Ĉ y_bot`, `Ĉ = L_M⁻¹ C L_M⁻ᵀ`: `A` is no longer normal. Its complex Schur form (the real
//! one, its 2×2 blocks triangularised by complex Givens rotations) gives the eigenvalues
//! `λ = −ζω_n + iω` (the oscillatory ones, Im λ > 0; overdamped real ones are no modes and are
//! left out); an isolated eigenvalue's eigenvector is the back substitution in the triangular
//! factor, a degenerate cluster's eigenspace comes from subspace inverse iteration through the
//! same factors. A damped FE Campbell diagram (32 elements, 41 speeds) takes 2.9 s, the
//! undamped one 2.5 s. [`Mode::damping_ratio`] is `−Re λ/|λ|`, and
//! `omega` the damped frequency. A conservative rotor (`C = 0`) takes the path below unchanged.
//!
//! **Degenerate pairs.** At rest (and whenever a split is below `1e-6` relative) a mode is a
//! degenerate x/y pair and the solver's eigenvectors are an arbitrary basis of the pair's
//! plane. Within such a cluster the basis is rotated (Hermitian Jacobi) to diagonalise the
//! whirl form below, which yields the circular forward and backward modes of an isotropic
//! rotor; their frequencies are the Rayleigh quotients `Im(yᴴ A y)`.
//!
//! **Whirl.** For the eigenvalue `+iω` (ω > 0) the motion is `Re(q e^{iωt})`; at a station
//! with complex amplitudes X, Y, the orbit runs counter-clockwise seen from +z (the sense of a
//! positive spin) iff `Im(X Ȳ) > 0`. The whirl ratio `Σ 2 Im(X_k Ȳ_k) / Σ (|X_k|² + |Y_k|²)`
//! over all stations of the [`super::LateralMap`] is +1 for a circular forward orbit, −1 for a
//! circular backward one. The sum over stations, rather than the disc alone, is used because
//! the disc does not translate at all in the rocking modes of a midspan disc. For a negative
//! spin the sense is taken relative to the spin (forward = with the spin).

use super::{LinearRotor, ModalError, ModalResult};
use nalgebra::{Cholesky, Complex, DMatrix, DVector, Schur};
use std::f64::consts::PI;
use std::fmt;

/// Complex double.
pub type C64 = Complex<f64>;

/// Relative frequency gap under which modes are treated as one degenerate cluster.
const CLUSTER_TOL: f64 = 1e-6;
/// Relative tolerance of the symmetry checks on M, K (and skew-symmetry of G).
const SYMMETRY_TOL: f64 = 1e-9;

/// Sense of a mode's whirl relative to the spin.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Whirl {
    /// The shaft's orbit turns with the spin.
    Forward,
    /// The orbit turns against the spin.
    Backward,
}

impl fmt::Display for Whirl {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Whirl::Forward => "F",
            Whirl::Backward => "B",
        })
    }
}

/// One mode of the spinning rotor.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Natural frequency `ω` [rad/s] (> 0).
    pub omega: f64,
    /// Natural frequency `f = ω/2π` \[Hz\].
    pub frequency_hz: f64,
    /// Damping ratio `ζ = −Re λ/|λ|` of the eigenvalue `λ = −ζ ω_n + iω` \[-\] (the bearings'
    /// dampers; 0 for a conservative rotor, negative for an unstable mode). The logarithmic
    /// decrement is `2π ζ/√(1 − ζ²)`; `omega` is the damped frequency `ω_n √(1 − ζ²)`.
    pub damping_ratio: f64,
    /// Forward or backward whirl.
    pub whirl: Whirl,
    /// Whirl ratio in [−1, 1] relative to the spin: +1 circular forward, −1 circular backward.
    pub whirl_ratio: f64,
    /// Station positions `z_k` \[m\] of the shape (from the rotor's [`super::LateralMap`]).
    pub z: Vec<f64>,
    /// Complex x amplitude at each station, normalised so that `max_k √(|X_k|² + |Y_k|²) = 1`
    /// and the dominant component is real positive.
    pub x: Vec<C64>,
    /// Complex y amplitude at each station (same normalisation). Forward circular: `Y = −iX`.
    pub y: Vec<C64>,
    /// Index of the disc centre in `z`.
    pub disc: usize,
    /// The eigenvector in the model's generalized coordinates (same scaling as `x`, `y`).
    pub dofs: DVector<C64>,
}

impl Mode {
    /// A real, signed lateral shape along z (max |·| = 1): the real part of the amplitude in the
    /// plane (x or y) that moves most, after the phase normalisation. For circular modes this is
    /// the deflected shape of the whirling shaft.
    pub fn signed_shape(&self) -> Vec<f64> {
        let nx: f64 = self.x.iter().map(|c| c.norm_sqr()).sum();
        let ny: f64 = self.y.iter().map(|c| c.norm_sqr()).sum();
        let plane = if nx >= ny { &self.x } else { &self.y };
        let k = argmax(plane.iter().map(|c| c.norm()));
        let phase = if plane[k].norm() > 0.0 {
            plane[k].conj() / plane[k].norm()
        } else {
            C64::new(1.0, 0.0)
        };
        let re: Vec<f64> = plane.iter().map(|c| (c * phase).re).collect();
        let max = re.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if max > 0.0 {
            re.iter().map(|v| v / max).collect()
        } else {
            re
        }
    }

    /// Amplitude `√(|X|² + |Y|²)` of the disc centre (relative to the shape's maximum).
    pub fn disc_amplitude(&self) -> f64 {
        (self.x[self.disc].norm_sqr() + self.y[self.disc].norm_sqr()).sqrt()
    }

    /// Modal assurance criterion `|aᴴb|² / (aᴴa · bᴴb)` between the lateral shapes
    /// `[X; Y]` of two modes of the same model (0 if the station counts differ). Forward and
    /// backward modes of the same shape have MAC = 0.
    pub fn mac(&self, other: &Mode) -> f64 {
        if self.x.len() != other.x.len() {
            return 0.0;
        }
        let a = self.x.iter().chain(self.y.iter());
        let b = other.x.iter().chain(other.y.iter());
        let (mut ab, mut aa, mut bb) = (C64::new(0.0, 0.0), 0.0, 0.0);
        for (u, v) in a.zip(b) {
            ab += u.conj() * v;
            aa += u.norm_sqr();
            bb += v.norm_sqr();
        }
        if aa > 0.0 && bb > 0.0 {
            ab.norm_sqr() / (aa * bb)
        } else {
            0.0
        }
    }
}

/// Converts rpm to rad/s.
pub fn rpm_to_rad_per_s(rpm: f64) -> f64 {
    rpm * PI / 30.0
}

/// Converts rad/s to rpm.
pub fn rad_per_s_to_rpm(omega: f64) -> f64 {
    omega * 30.0 / PI
}

/// All `n` modes of `rotor` spinning at `spin` = Ω [rad/s] about +z, sorted by frequency
/// (a degenerate pair: backward first).
///
/// Errors: a non-finite spin, inconsistent matrix sizes, `M` or `K` not SPD (an unsupported
/// rotor), `G` not skew, or a Schur iteration that does not converge.
pub fn modes(rotor: &dyn LinearRotor, spin: f64) -> ModalResult<Vec<Mode>> {
    if !spin.is_finite() {
        return Err(ModalError::OutOfRange {
            field: "spin",
            value: spin,
            unit: "rad/s",
            allowed: "finite".to_string(),
        });
    }
    let mats = rotor.matrices();
    let map = rotor.lateral_map();
    let n = mats.mass.nrows();
    if n == 0 {
        return Err(ModalError::InvalidCount {
            field: "dof_count",
            value: 0,
            allowed: ">= 1".to_string(),
        });
    }
    check_square("mass", &mats.mass, n)?;
    check_square("gyroscopic", &mats.gyroscopic, n)?;
    check_square("stiffness", &mats.stiffness, n)?;
    check_square("damping", &mats.damping, n)?;
    for (name, m) in [("lateral_map.x", &map.x), ("lateral_map.y", &map.y)] {
        if m.ncols() != n {
            return Err(ModalError::DimensionMismatch {
                matrix: name,
                found: m.ncols(),
                expected: n,
            });
        }
        if m.nrows() != map.z.len() {
            return Err(ModalError::DimensionMismatch {
                matrix: name,
                found: m.nrows(),
                expected: map.z.len(),
            });
        }
    }
    if map.disc >= map.z.len() {
        return Err(ModalError::InvalidCount {
            field: "lateral_map.disc",
            value: map.disc,
            allowed: format!("< {} (the number of stations)", map.z.len()),
        });
    }
    check_symmetry("mass", &mats.mass, 1.0)?;
    check_symmetry("stiffness", &mats.stiffness, 1.0)?;
    check_symmetry("gyroscopic", &mats.gyroscopic, -1.0)?;
    check_symmetry("damping", &mats.damping, 1.0)?;

    let lm = Cholesky::new(mats.mass.clone())
        .ok_or(ModalError::NotPositiveDefinite { matrix: "mass" })?
        .l();
    let lk = Cholesky::new(mats.stiffness.clone())
        .ok_or(ModalError::NotPositiveDefinite {
            matrix: "stiffness",
        })?
        .l();
    let singular = || ModalError::EigenSolver {
        reason: "singular Cholesky factor".to_string(),
    };
    let c = lm.solve_lower_triangular(&lk).ok_or_else(singular)?;
    let t1 = lm
        .solve_lower_triangular(&mats.gyroscopic)
        .ok_or_else(singular)?;
    let ghat = lm
        .solve_lower_triangular(&t1.transpose())
        .ok_or_else(singular)?
        .transpose()
        * spin;

    let dim = 2 * n;
    let mut a = DMatrix::<f64>::zeros(dim, dim);
    a.view_mut((0, n), (n, n)).copy_from(&c.transpose());
    a.view_mut((n, 0), (n, n)).copy_from(&(-&c));
    a.view_mut((n, n), (n, n)).copy_from(&(-&ghat));
    let a = (&a - a.transpose()) * 0.5;
    let damped = mats.damping.iter().any(|&v| v != 0.0);
    let a = if damped {
        // The dampers in the same coordinates: ẏ_bot gains −Ĉ y_bot, Ĉ = L_M⁻¹ C L_M⁻ᵀ.
        let t2 = lm
            .solve_lower_triangular(&mats.damping)
            .ok_or_else(singular)?;
        let chat = lm
            .solve_lower_triangular(&t2.transpose())
            .ok_or_else(singular)?
            .transpose();
        let chat = (&chat + chat.transpose()) * 0.5;
        let mut a = a;
        let mut block = a.view_mut((n, n), (n, n));
        block -= &chat;
        a
    } else {
        a
    };

    let schur = Schur::try_new(a.clone(), f64::EPSILON, 200 * dim).ok_or_else(|| {
        ModalError::EigenSolver {
            reason: format!(
                "real Schur decomposition of the {dim}x{dim} state matrix did not converge"
            ),
        }
    })?;
    let (qs, t) = schur.unpack();
    let mut raw: Vec<(C64, DVector<C64>)> = if damped {
        damped_pairs(qs, t)
    } else {
        // One 2×2 block per mode: eigenvalue μ + iω (μ ≈ 0), eigenvector from the block.
        let mut raw: Vec<(C64, DVector<C64>)> = Vec::with_capacity(n);
        let mut i = 0;
        while i < dim {
            if i + 1 < dim && t[(i + 1, i)] != 0.0 {
                let (ta, tb, tc, td) = (t[(i, i)], t[(i, i + 1)], t[(i + 1, i)], t[(i + 1, i + 1)]);
                let half = 0.5 * (ta - td);
                let disc = half * half + tb * tc;
                if disc >= 0.0 {
                    return Err(real_eigenvalue(0.5 * (ta + td)));
                }
                let omega = (-disc).sqrt();
                let lambda = C64::new(0.5 * (ta + td), omega);
                let (w0, w1) = if tb.abs() >= tc.abs() {
                    (C64::new(tb, 0.0), lambda - ta)
                } else {
                    (lambda - td, C64::new(tc, 0.0))
                };
                let mut y =
                    DVector::<C64>::from_fn(dim, |r, _| w0 * qs[(r, i)] + w1 * qs[(r, i + 1)]);
                let norm = y.norm();
                y /= C64::new(norm, 0.0);
                raw.push((C64::new(0.0, omega), y));
                i += 2;
            } else {
                return Err(real_eigenvalue(t[(i, i)]));
            }
        }
        if raw.len() != n {
            return Err(ModalError::EigenSolver {
                reason: format!("found {} eigenvalue pairs, expected {n}", raw.len()),
            });
        }
        raw
    };
    raw.sort_by(|p, q| p.0.im.total_cmp(&q.0.im));

    // Lateral maps and the back-substitution q = L_K⁻ᵀ y_top, in complex arithmetic.
    let lkt = lk.transpose().map(|v| C64::new(v, 0.0));
    let cx = map.x.map(|v| C64::new(v, 0.0));
    let cy = map.y.map(|v| C64::new(v, 0.0));
    let to_q = |y: &DVector<C64>| -> ModalResult<DVector<C64>> {
        let top = y.rows(0, n).into_owned();
        lkt.solve_upper_triangular(&top).ok_or_else(singular)
    };
    let whirl_form = |qa: &DVector<C64>, qb: &DVector<C64>| -> C64 {
        let (xa, ya) = (&cx * qa, &cy * qa);
        let (xb, yb) = (&cx * qb, &cy * qb);
        C64::new(0.0, -1.0) * (ya.dotc(&xb) - xa.dotc(&yb))
    };

    // Resolve degenerate clusters into circular (whirl-diagonal) modes.
    let mut start = 0;
    while start < raw.len() {
        let end = cluster_end(start, raw.len(), |i| raw[i].0);
        if end - start >= 2 {
            let p = end - start;
            let qv: Vec<DVector<C64>> = raw[start..end]
                .iter()
                .map(|(_, y)| to_q(y))
                .collect::<ModalResult<_>>()?;
            let mut w = DMatrix::<C64>::from_fn(p, p, |r, s| whirl_form(&qv[r], &qv[s]));
            let v = hermitian_jacobi(&mut w);
            let basis: Vec<DVector<C64>> = raw[start..end].iter().map(|(_, y)| y.clone()).collect();
            for col in 0..p {
                let mut y = DVector::<C64>::zeros(dim);
                for (r, b) in basis.iter().enumerate() {
                    y += b * v[(r, col)];
                }
                let norm = y.norm();
                y /= C64::new(norm, 0.0);
                // Rayleigh quotient yᴴ A y: i ω of the skew (conservative) A, λ of the damped
                // one (exact for an eigenvector).
                let re = y.map(|z| z.re);
                let im = y.map(|z| z.im);
                let (are, aim) = (&a * &re, &a * &im);
                let omega = re.dot(&aim) - im.dot(&are);
                let decay = if damped {
                    re.dot(&are) + im.dot(&aim)
                } else {
                    0.0
                };
                raw[start + col] = (C64::new(decay, omega), y);
            }
        }
        start = end;
    }

    // Build the modes.
    let spin_sign = if spin < 0.0 { -1.0 } else { 1.0 };
    let mut out = Vec::with_capacity(n);
    for (lambda, y) in raw {
        let omega = lambda.im;
        let mut q = to_q(&y)?;
        let mut x = &cx * &q;
        let mut yv = &cy * &q;
        let denom: f64 = x.iter().chain(yv.iter()).map(|c| c.norm_sqr()).sum();
        let ratio = if denom > 0.0 {
            spin_sign * whirl_form(&q, &q).re / denom
        } else {
            0.0
        };
        // Normalise: max station amplitude 1, dominant component real positive.
        let amp = |k: usize| (x[k].norm_sqr() + yv[k].norm_sqr()).sqrt();
        let k = argmax((0..x.len()).map(amp));
        let peak = amp(k);
        if peak > 0.0 {
            let dominant = if x[k].norm() >= 0.999 * yv[k].norm() {
                x[k]
            } else {
                yv[k]
            };
            let scale = dominant.conj() / (dominant.norm() * peak);
            x *= scale;
            yv *= scale;
            q *= scale;
        }
        out.push(Mode {
            omega,
            frequency_hz: omega / (2.0 * PI),
            damping_ratio: -lambda.re / lambda.norm(),
            whirl: if ratio >= 0.0 {
                Whirl::Forward
            } else {
                Whirl::Backward
            },
            whirl_ratio: ratio,
            z: map.z.clone(),
            x: x.iter().copied().collect(),
            y: yv.iter().copied().collect(),
            disc: map.disc,
            dofs: q,
        });
    }
    out.sort_by(|p, q| p.omega.total_cmp(&q.omega));
    // Within a degenerate cluster: backward first.
    let mut start = 0;
    while start < out.len() {
        let end = cluster_end(start, out.len(), |i| C64::new(0.0, out[i].omega));
        out[start..end].sort_by_key(|m| m.whirl == Whirl::Forward);
        start = end;
    }
    Ok(out)
}

/// The oscillatory eigenpairs (Im λ > 0) of a damped state matrix from its real Schur form
/// Q T Qᵀ: the complex Schur form ([`complex_schur`]) gives the eigenvalues; an isolated eigenvalue's
/// eigenvector is the back substitution in the triangular factor, a cluster's (within
/// [`CLUSTER_TOL`]: the x/y pairs of an isotropic rotor at rest) an orthonormal basis of its
/// eigenspace by subspace inverse iteration, (A − μI)⁻¹ = Q (T − μI)⁻¹ Qᴴ. Overdamped (real)
/// eigenvalues are not vibration modes and are left out. Eigenvectors unit-normed.
fn damped_pairs(q: DMatrix<f64>, t: DMatrix<f64>) -> Vec<(C64, DVector<C64>)> {
    let dim = t.nrows();
    let (q, t) = complex_schur(q, t);
    let tiny = f64::EPSILON * t.norm();
    let mut eig: Vec<(usize, C64)> = (0..dim)
        .map(|k| (k, t[(k, k)]))
        .filter(|(_, l)| l.im > 1e-9 * l.norm())
        .collect();
    eig.sort_by(|p, r| p.1.im.total_cmp(&r.1.im));
    let mut out = Vec::with_capacity(eig.len());
    let mut start = 0;
    while start < eig.len() {
        let end = cluster_end(start, eig.len(), |i| eig[i].1);
        if end - start == 1 {
            let (k, lambda) = eig[start];
            let mut z = DVector::<C64>::zeros(dim);
            z[k] = C64::new(1.0, 0.0);
            for j in (0..k).rev() {
                let mut sum = C64::new(0.0, 0.0);
                for l in j + 1..=k {
                    sum += t[(j, l)] * z[l];
                }
                let mut den = t[(j, j)] - lambda;
                if den.norm() < tiny {
                    den = C64::new(tiny, 0.0);
                }
                z[j] = -sum / den;
            }
            let mut y = &q * z;
            let norm = y.norm();
            y /= C64::new(norm, 0.0);
            out.push((lambda, y));
        } else {
            let p = end - start;
            let mean = eig[start..end]
                .iter()
                .fold(C64::new(0.0, 0.0), |acc, e| acc + e.1)
                / p as f64;
            // Shifted just off the cluster; (A − μI)⁻¹ = Q (T − μI)⁻¹ Qᴴ, by back substitution.
            let mu = mean + C64::new(0.0, 1e-10 * mean.norm());
            let mut basis: Vec<DVector<C64>> = eig[start..end]
                .iter()
                .map(|(k, _)| q.column(*k).into_owned())
                .collect();
            for _ in 0..3 {
                for v in basis.iter_mut() {
                    let mut x = q.ad_mul(v);
                    for j in (0..dim).rev() {
                        let mut sum = x[j];
                        for l in j + 1..dim {
                            sum -= t[(j, l)] * x[l];
                        }
                        let mut den = t[(j, j)] - mu;
                        if den.norm() < tiny {
                            den = C64::new(tiny, 0.0);
                        }
                        x[j] = sum / den;
                    }
                    *v = &q * x;
                }
                orthonormalise(&mut basis);
            }
            for (v, e) in basis.into_iter().zip(&eig[start..end]) {
                out.push((e.1, v));
            }
        }
        start = end;
    }
    out
}

/// The end of the degenerate cluster that starts at `start` among `len` eigenvalues sorted by
/// frequency (`lambda(i)`): each within [`CLUSTER_TOL`] of the one before (relative to its
/// modulus).
fn cluster_end(start: usize, len: usize, lambda: impl Fn(usize) -> C64) -> usize {
    let mut end = start + 1;
    while end < len
        && (lambda(end) - lambda(end - 1)).norm() <= CLUSTER_TOL * lambda(end - 1).norm()
    {
        end += 1;
    }
    end
}

/// The complex Schur form Q T Qᴴ of a real one (T quasi-triangular with 2×2 blocks for the
/// complex pairs): each block triangularised by a complex Givens rotation, bottom up (the method
/// of MATLAB's `rsf2csf`). Cheaper than the complex Schur iteration by about the cost of complex
/// arithmetic.
fn complex_schur(q: DMatrix<f64>, t: DMatrix<f64>) -> (DMatrix<C64>, DMatrix<C64>) {
    let n = t.nrows();
    let mut t = t.map(|v| C64::new(v, 0.0));
    let mut u = q.map(|v| C64::new(v, 0.0));
    for m in (1..n).rev() {
        let sub = t[(m, m - 1)];
        if sub == C64::new(0.0, 0.0) {
            continue;
        }
        // An eigenvalue of the block, less T(m, m).
        let (a, b, d) = (t[(m - 1, m - 1)], t[(m - 1, m)], t[(m, m)]);
        let half = (a - d) * 0.5;
        let mu = half + (half * half + b * sub).sqrt();
        let r = (mu.norm_sqr() + sub.norm_sqr()).sqrt();
        let (c, s) = (mu / r, sub / r);
        // G = [c̄ s̄; −s c] on rows m−1, m; Gᴴ on the columns.
        for j in m - 1..n {
            let (x, y) = (t[(m - 1, j)], t[(m, j)]);
            t[(m - 1, j)] = c.conj() * x + s.conj() * y;
            t[(m, j)] = -s * x + c * y;
        }
        let columns = |mat: &mut DMatrix<C64>, rows: usize| {
            for i in 0..rows {
                let (x, y) = (mat[(i, m - 1)], mat[(i, m)]);
                mat[(i, m - 1)] = x * c + y * s;
                mat[(i, m)] = -x * s.conj() + y * c.conj();
            }
        };
        columns(&mut t, m + 1);
        columns(&mut u, n);
        t[(m, m - 1)] = C64::new(0.0, 0.0);
    }
    (u, t)
}

/// Gram–Schmidt (twice) on complex vectors, in place.
fn orthonormalise(vs: &mut [DVector<C64>]) {
    for i in 0..vs.len() {
        for _ in 0..2 {
            for j in 0..i {
                let proj = vs[j].dotc(&vs[i]);
                let vj = vs[j].clone();
                vs[i] -= vj * proj;
            }
        }
        let norm = vs[i].norm();
        if norm > 0.0 {
            vs[i] /= C64::new(norm, 0.0);
        }
    }
}

/// Frequencies versus spin speed, tracked by continuity of the mode shapes.
#[derive(Debug, Clone, PartialEq)]
pub struct CampbellTable {
    /// Spin speeds Ω [rad/s], as given.
    pub speeds: Vec<f64>,
    /// One branch per tracked mode; branch `b` starts as the `b`-th mode at `speeds[0]`.
    pub branches: Vec<CampbellBranch>,
}

/// One tracked mode of a [`CampbellTable`].
#[derive(Debug, Clone, PartialEq)]
pub struct CampbellBranch {
    /// Frequency \[Hz\] at each speed.
    pub frequency_hz: Vec<f64>,
    /// Whirl at each speed.
    pub whirl: Vec<Whirl>,
    /// Damping ratio ζ at each speed \[-\] ([`Mode::damping_ratio`]; all 0 for a conservative
    /// rotor, negative where the mode is unstable).
    pub damping_ratio: Vec<f64>,
    /// MAC between this speed's shape and the previous speed's (1 at the first speed): a
    /// low value flags an uncertain assignment (speed step too coarse).
    pub mac: Vec<f64>,
}

/// A crossing of a branch with an excitation line `f = r Ω/2π`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CriticalSpeed {
    /// Index of the branch in [`CampbellTable::branches`].
    pub branch: usize,
    /// Engine order r (1 = 1X, 2 = 2X, …).
    pub order: f64,
    /// Whirl of the branch at the nearer tabulated speed.
    pub whirl: Whirl,
    /// Critical spin speed Ω [rad/s] (linear interpolation between tabulated speeds).
    pub speed: f64,
    /// Same in rpm.
    pub rpm: f64,
    /// The frequency there, `r Ω/2π` \[Hz\].
    pub frequency_hz: f64,
}

/// Campbell diagram: the `count` lowest modes at `speeds[0]` [rad/s], tracked through the
/// other speeds by MAC (greedy best-MAC assignment among the `count + 4` lowest modes at each
/// speed, ties broken by the nearest frequency). Use a speed step small enough that shapes
/// change little between steps (the `mac` fields tell).
pub fn campbell(
    rotor: &dyn LinearRotor,
    speeds: &[f64],
    count: usize,
) -> ModalResult<CampbellTable> {
    let n = rotor.dof_count();
    if speeds.is_empty() {
        return Err(ModalError::InvalidCount {
            field: "speeds.len()",
            value: 0,
            allowed: ">= 1".to_string(),
        });
    }
    if count == 0 || count > n {
        return Err(ModalError::InvalidCount {
            field: "count",
            value: count,
            allowed: format!("1..={n} (the number of DOFs)"),
        });
    }
    if let Some(&bad) = speeds.iter().find(|s| !s.is_finite()) {
        return Err(ModalError::OutOfRange {
            field: "speeds",
            value: bad,
            unit: "rad/s",
            allowed: "finite".to_string(),
        });
    }
    let window = (count + 4).min(n);
    let mut branches: Vec<CampbellBranch> = (0..count)
        .map(|_| CampbellBranch {
            frequency_hz: Vec::with_capacity(speeds.len()),
            whirl: Vec::with_capacity(speeds.len()),
            damping_ratio: Vec::with_capacity(speeds.len()),
            mac: Vec::with_capacity(speeds.len()),
        })
        .collect();
    let mut previous: Vec<Mode> = Vec::new();
    for (si, &speed) in speeds.iter().enumerate() {
        let mut current = modes(rotor, speed)?;
        current.truncate(window);
        if si == 0 {
            current.truncate(count);
            for (b, m) in branches.iter_mut().zip(current.iter()) {
                b.frequency_hz.push(m.frequency_hz);
                b.whirl.push(m.whirl);
                b.damping_ratio.push(m.damping_ratio);
                b.mac.push(1.0);
            }
            previous = current;
            continue;
        }
        let mut pairs: Vec<(f64, f64, usize, usize)> = Vec::with_capacity(count * window);
        for (bi, pm) in previous.iter().enumerate() {
            for (ci, cm) in current.iter().enumerate() {
                let df = (cm.frequency_hz - pm.frequency_hz).abs();
                pairs.push((pm.mac(cm), df, bi, ci));
            }
        }
        pairs.sort_by(|p, q| q.0.total_cmp(&p.0).then(p.1.total_cmp(&q.1)));
        let mut branch_of: Vec<Option<(usize, f64)>> = vec![None; count];
        let mut taken = vec![false; current.len()];
        for &(mac, _, bi, ci) in &pairs {
            if branch_of[bi].is_none() && !taken[ci] {
                branch_of[bi] = Some((ci, mac));
                taken[ci] = true;
            }
        }
        let mut next = Vec::with_capacity(count);
        for (bi, slot) in branch_of.iter().enumerate() {
            let (ci, mac) = slot.ok_or_else(|| ModalError::EigenSolver {
                reason: format!("mode tracking lost branch {bi}"),
            })?;
            let m = current[ci].clone();
            branches[bi].frequency_hz.push(m.frequency_hz);
            branches[bi].whirl.push(m.whirl);
            branches[bi].damping_ratio.push(m.damping_ratio);
            branches[bi].mac.push(mac);
            next.push(m);
        }
        previous = next;
    }
    Ok(CampbellTable {
        speeds: speeds.to_vec(),
        branches,
    })
}

impl CampbellTable {
    /// Whether any tracked mode is damped (a rotor with dampers).
    pub fn is_damped(&self) -> bool {
        self.branches
            .iter()
            .any(|b| b.damping_ratio.iter().any(|&z| z != 0.0))
    }

    /// Where each branch crosses the line `f = order · |Ω|/2π` (order 1 = synchronous 1X),
    /// linearly interpolated between consecutive tabulated speeds; sorted by speed.
    ///
    /// Errors: `order` not finite and > 0.
    pub fn critical_speeds(&self, order: f64) -> ModalResult<Vec<CriticalSpeed>> {
        if !(order.is_finite() && order > 0.0) {
            return Err(ModalError::OutOfRange {
                field: "order",
                value: order,
                unit: "",
                allowed: "finite and > 0".to_string(),
            });
        }
        let mut out = Vec::new();
        for (bi, b) in self.branches.iter().enumerate() {
            let g = |i: usize| b.frequency_hz[i] - order * self.speeds[i].abs() / (2.0 * PI);
            for i in 0..self.speeds.len().saturating_sub(1) {
                let (g0, g1) = (g(i), g(i + 1));
                let crosses = (g0 > 0.0 && g1 <= 0.0) || (g0 < 0.0 && g1 >= 0.0);
                if !crosses || (g0 == 0.0 && i > 0) {
                    continue;
                }
                let s = g0 / (g0 - g1);
                let speed = self.speeds[i] + s * (self.speeds[i + 1] - self.speeds[i]);
                out.push(CriticalSpeed {
                    branch: bi,
                    order,
                    whirl: if s < 0.5 { b.whirl[i] } else { b.whirl[i + 1] },
                    speed,
                    rpm: rad_per_s_to_rpm(speed),
                    frequency_hz: order * speed.abs() / (2.0 * PI),
                });
            }
        }
        out.sort_by(|p, q| p.speed.abs().total_cmp(&q.speed.abs()));
        Ok(out)
    }
}

impl fmt::Display for CampbellTable {
    /// A text table: rpm, then each branch's frequency \[Hz\] and whirl (and its damping ratio
    /// ζ when the rotor is damped).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let damped = self.is_damped();
        write!(f, "{:>9}", "rpm")?;
        for b in 0..self.branches.len() {
            write!(f, " {:>12}", format!("mode {} [Hz]", b + 1))?;
            if damped {
                write!(f, " {:>8}", "ζ")?;
            }
        }
        writeln!(f)?;
        for (i, &s) in self.speeds.iter().enumerate() {
            write!(f, "{:9.1}", rad_per_s_to_rpm(s))?;
            for b in &self.branches {
                write!(f, " {:10.3} {}", b.frequency_hz[i], b.whirl[i])?;
                if damped {
                    write!(f, " {:8.5}", b.damping_ratio[i])?;
                }
            }
            writeln!(f)?;
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------

fn real_eigenvalue(value: f64) -> ModalError {
    ModalError::EigenSolver {
        reason: format!(
            "real eigenvalue {value:e} of the state matrix: not a conservative gyroscopic system"
        ),
    }
}

fn check_square(name: &'static str, m: &DMatrix<f64>, n: usize) -> ModalResult<()> {
    for found in [m.nrows(), m.ncols()] {
        if found != n {
            return Err(ModalError::DimensionMismatch {
                matrix: name,
                found,
                expected: n,
            });
        }
    }
    if m.iter().any(|v| !v.is_finite()) {
        return Err(ModalError::EigenSolver {
            reason: format!("matrix `{name}` has a non-finite entry"),
        });
    }
    Ok(())
}

/// `sign = 1`: symmetric, `sign = −1`: skew-symmetric, within `SYMMETRY_TOL · max|m|`.
fn check_symmetry(name: &'static str, m: &DMatrix<f64>, sign: f64) -> ModalResult<()> {
    let scale = m.amax();
    let n = m.nrows();
    for i in 0..n {
        for j in 0..=i {
            if (m[(i, j)] - sign * m[(j, i)]).abs() > SYMMETRY_TOL * scale {
                return Err(if sign > 0.0 {
                    ModalError::NotPositiveDefinite { matrix: name }
                } else {
                    ModalError::EigenSolver {
                        reason: format!("matrix `{name}` is not skew-symmetric at ({i}, {j})"),
                    }
                });
            }
        }
    }
    Ok(())
}

fn argmax(values: impl Iterator<Item = f64>) -> usize {
    let mut best = (0, f64::NEG_INFINITY);
    for (i, v) in values.enumerate() {
        if v > best.1 {
            best = (i, v);
        }
    }
    best.0
}

/// Cyclic Jacobi for a small Hermitian matrix: on return `w` is (nearly) diagonal and the
/// returned unitary `V` satisfies `w_in = V w_out Vᴴ`.
fn hermitian_jacobi(w: &mut DMatrix<C64>) -> DMatrix<C64> {
    let p = w.nrows();
    let mut v = DMatrix::<C64>::identity(p, p);
    for _sweep in 0..60 {
        let total: f64 = w.iter().map(|c| c.norm_sqr()).sum();
        let mut off = 0.0;
        for r in 0..p {
            for s in 0..p {
                if r != s {
                    off += w[(r, s)].norm_sqr();
                }
            }
        }
        if off <= 1e-30 * total || total == 0.0 {
            break;
        }
        for r in 0..p {
            for s in r + 1..p {
                let b = w[(r, s)];
                let bn = b.norm();
                if bn == 0.0 {
                    continue;
                }
                let (a, d) = (w[(r, r)].re, w[(s, s)].re);
                let phase_c = (b / bn).conj();
                let theta = 0.5 * (2.0 * bn).atan2(a - d);
                let (c, sn) = (theta.cos(), theta.sin());
                // U = diag(1, e^{−iφ}) · [[c, −s], [s, c]].
                let u00 = C64::new(c, 0.0);
                let u01 = C64::new(-sn, 0.0);
                let u10 = phase_c * sn;
                let u11 = phase_c * c;
                for k in 0..p {
                    let (wr, ws) = (w[(k, r)], w[(k, s)]);
                    w[(k, r)] = wr * u00 + ws * u10;
                    w[(k, s)] = wr * u01 + ws * u11;
                }
                for k in 0..p {
                    let (wr, ws) = (w[(r, k)], w[(s, k)]);
                    w[(r, k)] = u00.conj() * wr + u10.conj() * ws;
                    w[(s, k)] = u01.conj() * wr + u11.conj() * ws;
                }
                for k in 0..p {
                    let (vr, vs) = (v[(k, r)], v[(k, s)]);
                    v[(k, r)] = vr * u00 + vs * u10;
                    v[(k, s)] = vr * u01 + vs * u11;
                }
            }
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::super::fe_beam::FeBeam;
    use super::super::segmented::Segmented;
    use super::super::{LateralMap, RotorMatrices, ShaftSpec};
    use super::*;

    /// The complex Schur form from the real one: Q T Qᴴ is the matrix again and T upper
    /// triangular, Q unitary (measured 9.9e-15 and 1.5e-14).
    #[test]
    fn the_complex_schur_form_from_the_real_one_reproduces_the_matrix() {
        let n = 12;
        let a = DMatrix::<f64>::from_fn(n, n, |i, j| {
            let x = (i * 7 + j * 3) as f64;
            (x.sin() * 2.0 + if i == j { -0.1 } else { 0.0 }) * if j > i { 1.0 } else { 0.7 }
        });
        let (q, t) = Schur::new(a.clone()).unpack();
        let (u, t) = complex_schur(q, t);
        let back = &u * &t * u.adjoint();
        let err = (back - a.map(|v| C64::new(v, 0.0))).norm() / a.norm();
        let below: f64 = (0..n)
            .flat_map(|i| (0..i).map(move |j| (i, j)))
            .map(|(i, j)| t[(i, j)].norm())
            .sum();
        let unitary = ((&u.adjoint() * &u) - DMatrix::<C64>::identity(n, n)).norm();
        println!("reconstruction {err:.2e}, unitarity {unitary:.2e}");
        assert!(err < 1e-13, "{err:e}");
        assert_eq!(below, 0.0);
        assert!(unitary < 1.5e-13, "{unitary:e}");
    }

    /// A custom rotor built from explicit matrices.
    struct Explicit {
        m: RotorMatrices,
        l: LateralMap,
    }
    impl LinearRotor for Explicit {
        fn matrices(&self) -> &RotorMatrices {
            &self.m
        }
        fn lateral_map(&self) -> &LateralMap {
            &self.l
        }
    }

    /// A disc on a rotational spring: q = [θ_x, θ_y], J_d θ̈ + Ω J_p (..) + k θ = 0. A point
    /// at height h on the axis moves x = h θ_y, y = −h θ_x.
    fn tilting_disc(jd: f64, jp: f64, k: f64) -> Explicit {
        Explicit {
            m: RotorMatrices {
                mass: DMatrix::from_diagonal_element(2, 2, jd),
                gyroscopic: DMatrix::from_row_slice(2, 2, &[0.0, jp, -jp, 0.0]),
                stiffness: DMatrix::from_diagonal_element(2, 2, k),
                damping: DMatrix::zeros(2, 2),
            },
            l: LateralMap {
                z: vec![0.1],
                x: DMatrix::from_row_slice(1, 2, &[0.0, 0.1]),
                y: DMatrix::from_row_slice(1, 2, &[-0.1, 0.0]),
                disc: 0,
            },
        }
    }

    #[test]
    fn tilting_disc_matches_closed_form() {
        // J_d ω² ∓ J_p Ω ω − k = 0: forward ω_F = (J_pΩ + √(J_p²Ω² + 4 J_d k))/(2 J_d).
        let (jd, jp, k) = (5.5e-4, 8.5e-4, 2000.0);
        let rotor = tilting_disc(jd, jp, k);
        for spin in [0.0, 50.0, 1000.0, -1000.0] {
            let m = modes(&rotor, spin).unwrap();
            let s = spin.abs();
            let root = (jp * jp * s * s + 4.0 * jd * k).sqrt();
            let wf = (jp * s + root) / (2.0 * jd);
            let wb = (-jp * s + root) / (2.0 * jd);
            assert_eq!(m.len(), 2);
            assert_eq!(m[0].whirl, Whirl::Backward, "spin {spin}");
            assert_eq!(m[1].whirl, Whirl::Forward, "spin {spin}");
            assert!((m[0].omega - wb).abs() < 1e-9 * wb, "spin {spin}");
            assert!((m[1].omega - wf).abs() < 1e-9 * wf, "spin {spin}");
            assert!((m[1].whirl_ratio - 1.0).abs() < 1e-9);
            assert!((m[0].whirl_ratio + 1.0).abs() < 1e-9);
            // Circular forward orbit: Y = −i X (for positive spin).
            if spin >= 0.0 {
                let (x, y) = (m[1].x[0], m[1].y[0]);
                assert!((y - C64::new(0.0, -1.0) * x).norm() < 1e-9, "{x} {y}");
            }
        }
    }

    #[test]
    fn jeffcott_rest_pair_is_split_into_circular_modes() {
        let (mass, k) = (1.2, 2.6e4);
        let rotor = Explicit {
            m: RotorMatrices {
                mass: DMatrix::from_diagonal_element(2, 2, mass),
                gyroscopic: DMatrix::zeros(2, 2),
                stiffness: DMatrix::from_diagonal_element(2, 2, k),
                damping: DMatrix::zeros(2, 2),
            },
            l: LateralMap {
                z: vec![0.0],
                x: DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
                y: DMatrix::from_row_slice(1, 2, &[0.0, 1.0]),
                disc: 0,
            },
        };
        let m = modes(&rotor, 0.0).unwrap();
        let w = (k / mass).sqrt();
        for (mode, whirl) in m.iter().zip([Whirl::Backward, Whirl::Forward]) {
            assert!((mode.omega - w).abs() < 1e-10 * w);
            assert_eq!(mode.whirl, whirl);
            assert!((mode.whirl_ratio.abs() - 1.0).abs() < 1e-9);
        }
        assert!(m[0].mac(&m[1]) < 1e-12);
    }

    #[test]
    fn eigenpairs_have_small_residuals() {
        let spec = ShaftSpec::bench_rig();
        let fe = FeBeam::new(&spec, 16).unwrap();
        let spin = rpm_to_rad_per_s(5000.0);
        let m = modes(&fe, spin).unwrap();
        let mats = fe.matrices();
        let to_c = |a: &DMatrix<f64>| a.map(|v| C64::new(v, 0.0));
        let (mc, gc, kc) = (
            to_c(&mats.mass),
            to_c(&mats.gyroscopic),
            to_c(&mats.stiffness),
        );
        for mode in m.iter().take(8) {
            let w = C64::new(0.0, mode.omega);
            let q = &mode.dofs;
            let r = &kc * q + &gc * q * (w * spin) + &mc * q * (w * w);
            let rel = r.norm() / (&kc * q).norm();
            assert!(rel < 1e-8, "{} Hz residual {rel:e}", mode.frequency_hz);
            // Isotropic rotor: every mode is circular.
            assert!((mode.whirl_ratio.abs() - 1.0).abs() < 1e-6);
        }
        // Normalisation.
        let amp = m[0]
            .x
            .iter()
            .zip(m[0].y.iter())
            .map(|(x, y)| (x.norm_sqr() + y.norm_sqr()).sqrt())
            .fold(0.0, f64::max);
        assert!((amp - 1.0).abs() < 1e-12);
        let shape = m[0].signed_shape();
        assert!((shape[fe.disc_node()] - 1.0).abs() < 1e-9, "{shape:?}");
        assert!(shape.iter().all(|&v| v >= -1e-12));
        // The rocking modes have a node at the (midspan) disc.
        assert!(m[2].disc_amplitude() < 1e-6);
        let rocking = m[2].signed_shape();
        assert!(rocking[2] * rocking[14] < 0.0);
    }

    #[test]
    fn campbell_tracks_through_crossings() {
        // Up to 20 000 rpm: the rocking pair splits monotonically (backward falls, forward
        // rises) and keeps its whirl; every tracked step keeps a high MAC.
        let seg = Segmented::new(&ShaftSpec::bench_rig(), 9).unwrap();
        let speeds: Vec<f64> = (0..=40)
            .map(|i| rpm_to_rad_per_s(500.0 * i as f64))
            .collect();
        let t = campbell(&seg, &speeds, 6).unwrap();
        let fwd = &t.branches[3];
        assert!(fwd.whirl.iter().all(|&w| w == Whirl::Forward));
        assert!(fwd.frequency_hz.windows(2).all(|p| p[1] > p[0]));
        let bwd = &t.branches[2];
        assert!(bwd.whirl.iter().all(|&w| w == Whirl::Backward));
        assert!(bwd.frequency_hz.windows(2).all(|p| p[1] < p[0]));
        for b in &t.branches {
            assert!(b.mac.iter().all(|&m| m > 0.9), "{:?}", b.mac);
        }
        let c2 = t.critical_speeds(2.0).unwrap();
        let c3 = t.critical_speeds(3.0).unwrap();
        let first2 = c2.iter().find(|c| c.branch <= 1).unwrap();
        let first3 = c3.iter().find(|c| c.branch <= 1).unwrap();
        println!("2X: {c2:#?}\n3X: {c3:#?}");
        let f1 = t.branches[0].frequency_hz[0];
        assert!((first2.rpm - 30.0 * f1).abs() < 0.01 * 30.0 * f1);
        assert!((first3.rpm - 20.0 * f1).abs() < 0.01 * 20.0 * f1);
    }

    #[test]
    fn bad_input_is_a_typed_error() {
        let seg = Segmented::new(&ShaftSpec::bench_rig(), 5).unwrap();
        assert!(matches!(
            modes(&seg, f64::NAN),
            Err(ModalError::OutOfRange { field: "spin", .. })
        ));
        assert!(matches!(
            campbell(&seg, &[], 2),
            Err(ModalError::InvalidCount { .. })
        ));
        assert!(matches!(
            campbell(&seg, &[0.0], 0),
            Err(ModalError::InvalidCount { field: "count", .. })
        ));
        let t = campbell(&seg, &[0.0, 10.0], 2).unwrap();
        assert!(matches!(
            t.critical_speeds(-1.0),
            Err(ModalError::OutOfRange { field: "order", .. })
        ));
        // A free (unsupported) shaft: K singular.
        let free = Explicit {
            m: RotorMatrices {
                mass: DMatrix::identity(2, 2),
                gyroscopic: DMatrix::zeros(2, 2),
                stiffness: DMatrix::zeros(2, 2),
                damping: DMatrix::zeros(2, 2),
            },
            l: LateralMap {
                z: vec![0.0],
                x: DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
                y: DMatrix::from_row_slice(1, 2, &[0.0, 1.0]),
                disc: 0,
            },
        };
        assert!(matches!(
            modes(&free, 0.0),
            Err(ModalError::NotPositiveDefinite {
                matrix: "stiffness"
            })
        ));
    }
}
