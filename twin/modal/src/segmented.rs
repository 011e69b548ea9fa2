//! Linearised model of the shaft as a chain of N rigid segments (the rapier multibody's model).
//!
//! The shaft `[0, L]` is cut into `N` equal rigid segments of length `ℓ = L/N`, joined at the
//! `N − 1` interior points `z_j = j ℓ` by spherical joints carrying isotropic bending springs.
//!
//! **Coordinates.** The lateral displacements of the `N + 1` segment end points (joint
//! centres), per node `[x_i, y_i]` \[m\], node `i` at `z_i = i ℓ`. Segment `s` (nodes `s`,
//! `s + 1`) then has centre displacement `(x_s + x_{s+1})/2` and tilts
//! `β_s = θ_y = (x_{s+1} − x_s)/ℓ`, `α_s = θ_x = −(y_{s+1} − y_s)/ℓ` (same conventions as
//! [`super::fe_beam`]). Axial and torsional motion decouple at linear order and are left out.
//!
//! **Inertia.** Each segment is the rigid cylinder of the shaft over its length:
//! mass `m_s = ρAℓ`, transverse inertia about its centre `J_t = m_s(3r² + ℓ²)/12`, polar inertia
//! `J_p,s = m_s r²/2` (r = d/2). In node coordinates its kinetic energy is exactly
//! `m_s/6 (x_s² + x_s x_{s+1} + x_{s+1}²)` (translation plus the `m_s ℓ²/12` part of `J_t`) plus
//! `½ (m_s r²/4) β̇_s²`, and likewise in y. The disc is rigidly fixed to the segment `s` that
//! contains its station, at `ξ = (a − z_s)/ℓ` along it: displacement `(1 − ξ) x_s + ξ x_{s+1}`,
//! tilt = the segment's tilt. If the station falls exactly on an interior joint the disc is
//! fixed to the segment *above* it (`s = floor(a/ℓ)`, clamped to `N − 1`); this breaks the
//! symmetry of a midspan disc, so an **odd** `N` (disc at a segment centre) is recommended for
//! the bench rig.
//!
//! **Gyroscopics.** Each body of polar inertia `J_p` (segments and disc) contributes
//! `Ω J_p (r_αᵀ r_β − r_βᵀ r_α)` with `α = r_α q`, `β = r_β q` — what rapier computes for a
//! body spinning at Ω about its axis once linearised.
//!
//! **Stiffness.** Interior joint `j` (1 ≤ j ≤ N − 1) has rotational stiffness
//! `k_j = EI/ℓ` [N·m/rad] on the relative rotation of the two segments,
//! `Δβ_j = β_j − β_{j−1} = (x_{j+1} − 2x_j + x_{j−1})/ℓ` (and the same in y): the bending
//! energy `½ EI κ² ℓ` of a length ℓ with curvature `κ = Δβ/ℓ`. The spring is isotropic, so it
//! is the same whether rapier applies it in the body frames (spinning) or in the fixed frame.
//! No spring at the two ends: pinned = zero end moment.
//!
//! **Supports.** `bearings = [None, None]`: `x_0 = y_0 = x_N = y_N = 0` exactly (those
//! coordinates are removed; rotation free), needs `N ≥ 2`. `Some(k_b)`: a lateral spring `k_b`
//! at node 0 (bottom) or N (top) — what a rapier chain whose top end is held by a stiff spring (or a
//! compliant joint) to the motor does.

use super::{
    add_gyroscopic, add_outer, select_columns, select_square, LateralMap, LinearRotor, ModalError,
    ModalResult, RotorMatrices, ShaftSpec,
};
use nalgebra::DMatrix;

/// Number of segments recommended for the bench rig: the first three frequencies at rest are
/// within 1 % of the FE reference (see the convergence table in the module docs).
pub const DEFAULT_SEGMENTS: usize = 21;

/// Relative tolerance (of ℓ) under which the disc station counts as lying on a joint.
const JOINT_TOL: f64 = 1e-9;

/// Rigid-body properties of one segment, for building the multibody chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentInertia {
    /// Segment length `ℓ` \[m\].
    pub length: f64,
    /// Mass `ρ A ℓ` \[kg\].
    pub mass: f64,
    /// Transverse moment of inertia about the segment centre, `m (3r² + ℓ²)/12` [kg·m²].
    pub transverse_inertia: f64,
    /// Polar moment of inertia `m r²/2` [kg·m²].
    pub polar_inertia: f64,
}

/// The rigid-segment chain model.
#[derive(Debug, Clone)]
pub struct Segmented {
    spec: ShaftSpec,
    segments: usize,
    disc_segment: usize,
    disc_xi: f64,
    matrices: RotorMatrices,
    lateral: LateralMap,
}

impl Segmented {
    /// Builds the chain with `segments` = N rigid segments.
    ///
    /// Errors: an invalid spec, `N = 0`, or `N < 2` with exactly pinned ends (a single
    /// segment pinned at both ends cannot move).
    pub fn new(spec: &ShaftSpec, segments: usize) -> ModalResult<Self> {
        spec.validate()?;
        let pinned = spec.bearings.iter().all(Option::is_none);
        let min = if pinned { 2 } else { 1 };
        if segments < min {
            return Err(ModalError::InvalidCount {
                field: "segments",
                value: segments,
                allowed: if pinned {
                    ">= 2 with exactly pinned ends".to_string()
                } else {
                    ">= 1".to_string()
                },
            });
        }
        let n_seg = segments;
        let ell = spec.length / n_seg as f64;
        let nodes = n_seg + 1;
        let full = 2 * nodes;
        let ix: fn(usize) -> usize = |i| 2 * i;
        let iy: fn(usize) -> usize = |i| 2 * i + 1;

        let seg = Self::inertia_of(spec, ell);
        let rotary = seg.transverse_inertia - seg.mass * ell * ell / 12.0; // m r²/4
        let mut m = DMatrix::zeros(full, full);
        let mut g = DMatrix::zeros(full, full);
        let mut k = DMatrix::zeros(full, full);

        let tilt_rows = |s: usize| {
            let beta = [(ix(s), -1.0 / ell), (ix(s + 1), 1.0 / ell)];
            let alpha = [(iy(s), 1.0 / ell), (iy(s + 1), -1.0 / ell)];
            (alpha, beta)
        };

        for s in 0..n_seg {
            for plane in [ix, iy] {
                let (a, b) = (plane(s), plane(s + 1));
                m[(a, a)] += seg.mass / 3.0;
                m[(b, b)] += seg.mass / 3.0;
                m[(a, b)] += seg.mass / 6.0;
                m[(b, a)] += seg.mass / 6.0;
            }
            let (alpha, beta) = tilt_rows(s);
            add_outer(&mut m, &alpha, &alpha, rotary);
            add_outer(&mut m, &beta, &beta, rotary);
            add_gyroscopic(&mut g, &alpha, &beta, seg.polar_inertia);
        }

        // Disc on its segment.
        let d = &spec.disc;
        let disc_segment = ((d.station / ell + JOINT_TOL).floor() as usize).min(n_seg - 1);
        let disc_xi = ((d.station - disc_segment as f64 * ell) / ell).clamp(0.0, 1.0);
        {
            let s = disc_segment;
            let rx = [(ix(s), 1.0 - disc_xi), (ix(s + 1), disc_xi)];
            let ry = [(iy(s), 1.0 - disc_xi), (iy(s + 1), disc_xi)];
            add_outer(&mut m, &rx, &rx, d.mass);
            add_outer(&mut m, &ry, &ry, d.mass);
            let (alpha, beta) = tilt_rows(s);
            add_outer(&mut m, &alpha, &alpha, d.diametral_inertia);
            add_outer(&mut m, &beta, &beta, d.diametral_inertia);
            add_gyroscopic(&mut g, &alpha, &beta, d.polar_inertia);
        }

        // Joint springs on the kinks φ_j = Δβ_j = (q_{j+1} − 2 q_j + q_{j−1})/ℓ: the energy
        // ½ φᵀ K_φ φ with K_φ = C⁻¹ (`ShearCompliance`; k = EI/ℓ on each kink without shear).
        if n_seg > 1 {
            let kphi = ShearCompliance::of(spec, n_seg, disc_segment).stiffness();
            for plane in [ix, iy] {
                let mut d = DMatrix::zeros(n_seg - 1, full);
                for j in 1..n_seg {
                    d[(j - 1, plane(j - 1))] = 1.0 / ell;
                    d[(j - 1, plane(j))] = -2.0 / ell;
                    d[(j - 1, plane(j + 1))] = 1.0 / ell;
                }
                k += d.transpose() * &kphi * d;
            }
        }

        // Supports.
        let ends = [0, n_seg];
        let mut constrained = vec![false; full];
        let mut c = DMatrix::zeros(full, full);
        for (&node, bearing) in ends.iter().zip(spec.bearings) {
            for (i, axis) in [ix(node), iy(node)].into_iter().zip(0..) {
                match bearing {
                    Some(b) => {
                        k[(i, i)] += b.axes()[axis];
                        c[(i, i)] += b.damping_axes()[axis];
                    }
                    None => constrained[i] = true,
                }
            }
        }
        let keep: Vec<usize> = (0..full).filter(|&i| !constrained[i]).collect();

        // Stations: every node, plus the disc centre when it is inside a segment.
        let mut z: Vec<f64> = (0..nodes).map(|i| i as f64 * ell).collect();
        let mut lx_rows: Vec<Vec<(usize, f64)>> = (0..nodes).map(|i| vec![(ix(i), 1.0)]).collect();
        let mut ly_rows: Vec<Vec<(usize, f64)>> = (0..nodes).map(|i| vec![(iy(i), 1.0)]).collect();
        let disc_station = if disc_xi <= JOINT_TOL {
            disc_segment
        } else if disc_xi >= 1.0 - JOINT_TOL {
            disc_segment + 1
        } else {
            let at = disc_segment + 1;
            z.insert(at, d.station);
            let s = disc_segment;
            lx_rows.insert(at, vec![(ix(s), 1.0 - disc_xi), (ix(s + 1), disc_xi)]);
            ly_rows.insert(at, vec![(iy(s), 1.0 - disc_xi), (iy(s + 1), disc_xi)]);
            at
        };
        let to_dense = |rows: &[Vec<(usize, f64)>]| {
            let mut out = DMatrix::zeros(rows.len(), full);
            for (r, row) in rows.iter().enumerate() {
                for &(c, v) in row {
                    out[(r, c)] += v;
                }
            }
            out
        };
        let lx = to_dense(&lx_rows);
        let ly = to_dense(&ly_rows);

        Ok(Self {
            spec: *spec,
            segments: n_seg,
            disc_segment,
            disc_xi,
            matrices: RotorMatrices {
                mass: select_square(&m, &keep),
                gyroscopic: select_square(&g, &keep),
                stiffness: select_square(&k, &keep),
                damping: select_square(&c, &keep),
            },
            lateral: LateralMap {
                z,
                x: select_columns(&lx, &keep),
                y: select_columns(&ly, &keep),
                disc: disc_station,
            },
        })
    }

    fn inertia_of(spec: &ShaftSpec, ell: f64) -> SegmentInertia {
        let mass = spec.mass_per_length() * ell;
        let r = 0.5 * spec.diameter;
        SegmentInertia {
            length: ell,
            mass,
            transverse_inertia: mass * (3.0 * r * r + ell * ell) / 12.0,
            polar_inertia: 0.5 * mass * r * r,
        }
    }

    /// The spec the model was built from.
    pub fn spec(&self) -> &ShaftSpec {
        &self.spec
    }

    /// Number of segments N.
    pub fn segments(&self) -> usize {
        self.segments
    }

    /// Segment length `ℓ = L/N` \[m\].
    pub fn segment_length(&self) -> f64 {
        self.spec.length / self.segments as f64
    }

    /// Rotational stiffness of each interior joint, `EI/ℓ` [N·m/rad].
    pub fn joint_stiffness(&self) -> f64 {
        self.spec.bending_stiffness() / self.segment_length()
    }

    /// Rigid-body properties of each segment.
    pub fn segment_inertia(&self) -> SegmentInertia {
        Self::inertia_of(&self.spec, self.segment_length())
    }

    /// Index (0-based from the bottom) of the segment carrying the disc, and the disc
    /// centre's fractional position `ξ ∈ [0, 1]` along it.
    pub fn disc_segment(&self) -> (usize, f64) {
        (self.disc_segment, self.disc_xi)
    }

    /// Whether the disc station lies on a joint (then attached to the segment above it).
    pub fn disc_on_joint(&self) -> bool {
        self.disc_xi <= JOINT_TOL || self.disc_xi >= 1.0 - JOINT_TOL
    }
}

/// The chain's joint compliance with shear: the kinks φ_j (the relative tilt of the segments
/// either side of interior joint j, 1 ≤ j ≤ N − 1) under the joints' bending moments M_j.
///
/// A kink is the change of the centreline's slope w′ = ψ + γ across the joint: the sections'
/// part Δψ_j = M_j ℓ/EI (the bending spring k = EI/ℓ) and the shear angles' part
/// γ_j − γ_{j−1}, where segment s carries the shear force V_s = −(M_{s+1} − M_s)/ℓ (M′ = −V,
/// the segment's own inertia aside) and shears by γ_s = V_s/(κGA) = −g_s (M_{s+1} − M_s),
/// g_s = 1/(κGAℓ). The ends carry no moment (M_0 = M_N = 0: pins and bearings). So
///
/// ```text
/// φ = C M,   C_jj = 1/k + g_{j−1} + g_j,   C_j,j+1 = C_j+1,j = −g_j,
/// ```
///
/// symmetric, positive definite and tridiagonal: the joints' moments for given kinks are one
/// O(N) solve, M = C⁻¹ φ, and the springs' energy is ½ φᵀ C⁻¹ φ = ½ Σ M_j²/k + ½ Σ κGAℓ γ_s²,
/// the bending and the shear energies. C⁻¹ ≤ k I (shear only adds compliance): no mode of the
/// shear-corrected chain is stiffer than the bending chain's, so the explicit step that holds
/// for one holds for the other. Without shear (Euler–Bernoulli, κGA = ∞) C = I/k.
///
/// The disc's segment does not shear (g = 0 there): the joints either side of it differ in
/// moment by the disc's inertia couple J_d ψ̈ (its rocking), which is no shear force, and the
/// disc's hub holds the shaft's sections there. Left out elsewhere: the shear force's part from
/// the sections' rotary inertia (−ρIω²ψ in M′ = −V − ρIω²ψ) and the distinction between the
/// section's rotation ψ and the centreline's slope for the segments' rotary inertia (they turn
/// with the centreline): products of two small terms. The exact Timoshenko beam checks what is
/// left (`tests/timoshenko_modes.rs`).
#[derive(Debug, Clone, PartialEq)]
pub struct ShearCompliance {
    /// C's off-diagonal −g_j between joints j and j + 1 (0-based from the bottom joint)
    /// [rad/(N m)]; all zero without shear.
    off_diagonal: Vec<f64>,
    /// The Thomas algorithm's pivots' inverses of C (its forward elimination, done once)
    /// [N m/rad].
    inverse_pivot: Vec<f64>,
}

impl ShearCompliance {
    /// The compliance of `spec`'s chain of `segments` equal segments, the disc's segment
    /// `disc_segment` rigid in shear.
    pub fn of(spec: &ShaftSpec, segments: usize, disc_segment: usize) -> Self {
        let ell = spec.length / segments as f64;
        let k = spec.bending_stiffness() / ell;
        let shear = 1.0 / (spec.shear_stiffness() * ell); // 0 for Euler–Bernoulli
        let g = |s: usize| if s == disc_segment { 0.0 } else { shear };
        let joints = segments.saturating_sub(1);
        // Joint j (0-based) sits between segments j (below) and j + 1 (above).
        let off_diagonal: Vec<f64> = (0..joints.saturating_sub(1)).map(|j| -g(j + 1)).collect();
        let mut inverse_pivot = Vec::with_capacity(joints);
        for j in 0..joints {
            let diagonal = 1.0 / k + g(j) + g(j + 1);
            let pivot = match j {
                0 => diagonal,
                _ => diagonal - off_diagonal[j - 1].powi(2) * inverse_pivot[j - 1],
            };
            inverse_pivot.push(1.0 / pivot);
        }
        Self {
            off_diagonal,
            inverse_pivot,
        }
    }

    /// Interior joints, N − 1.
    pub fn joints(&self) -> usize {
        self.inverse_pivot.len()
    }

    /// The joints' moments M = C⁻¹ φ for the kinks in `values` (one joint after another,
    /// bottom first; any number of independent components per joint, each solved alone),
    /// in place: O(N). Without shear, M_j = k φ_j.
    pub fn moments_in_place<const D: usize>(&self, values: &mut [[f64; D]]) {
        let n = values.len().min(self.joints());
        // Forward: y_j = (φ_j − e_{j−1} y_{j−1}) / pivot_j.
        for j in 0..n {
            let carried = match j {
                0 => [0.0; D],
                _ => values[j - 1].map(|v| self.off_diagonal[j - 1] * v),
            };
            for (v, c) in values[j].iter_mut().zip(carried) {
                *v = (*v - c) * self.inverse_pivot[j];
            }
        }
        // Back: M_j = y_j − (e_j / pivot_j) M_{j+1}.
        for j in (0..n.saturating_sub(1)).rev() {
            let ratio = self.off_diagonal[j] * self.inverse_pivot[j];
            let above = values[j + 1];
            for (v, a) in values[j].iter_mut().zip(above) {
                *v -= ratio * a;
            }
        }
    }

    /// C⁻¹ as a dense (N − 1)² matrix [N m/rad], for the modal chain.
    pub fn stiffness(&self) -> DMatrix<f64> {
        let n = self.joints();
        let mut out = DMatrix::zeros(n, n);
        for col in 0..n {
            let mut unit: Vec<[f64; 1]> = (0..n).map(|j| [f64::from(u8::from(j == col))]).collect();
            self.moments_in_place(&mut unit);
            for (row, v) in unit.iter().enumerate() {
                out[(row, col)] = v[0];
            }
        }
        // C is symmetric, so is its inverse; the solve's round-off aside.
        (&out + out.transpose()) * 0.5
    }
}

impl LinearRotor for Segmented {
    fn matrices(&self) -> &RotorMatrices {
        &self.matrices
    }
    fn lateral_map(&self) -> &LateralMap {
        &self.lateral
    }
}

#[cfg(test)]
mod tests {
    use super::super::eigen::{campbell, modes, rpm_to_rad_per_s, Whirl};
    use super::super::fe_beam::FeBeam;
    use super::*;
    use crate::BeamTheory;
    use crate::Bearing;
    use std::time::Instant;

    fn rest_pairs(rotor: &dyn LinearRotor, count: usize) -> Vec<f64> {
        let m = modes(rotor, 0.0).unwrap();
        (0..count)
            .map(|i| 0.5 * (m[2 * i].frequency_hz + m[2 * i + 1].frequency_hz))
            .collect()
    }

    fn fe_reference() -> Vec<f64> {
        rest_pairs(&FeBeam::new(&ShaftSpec::bench_rig(), 32).unwrap(), 3)
    }

    #[test]
    fn convergence_study_vs_fe() {
        let spec = ShaftSpec::bench_rig();
        let fe = fe_reference();
        println!(
            "FE (32 el.)        {:9.3} {:9.3} {:9.3}",
            fe[0], fe[1], fe[2]
        );
        println!("   N  on-joint     f1 [Hz]   f2 [Hz]   f3 [Hz]   err1 %  err2 %  err3 %");
        let mut last_err = [f64::INFINITY; 3];
        for n in [4, 5, 8, 9, 15, 16, 17, 19, 21, 31, 32, 63, 64] {
            let seg = Segmented::new(&spec, n).unwrap();
            let f = rest_pairs(&seg, 3);
            let err: Vec<f64> = (0..3).map(|i| 100.0 * (f[i] - fe[i]) / fe[i]).collect();
            println!(
                "{n:4}  {:8} {:9.3} {:9.3} {:9.3}  {:6.2}  {:6.2}  {:6.2}",
                seg.disc_on_joint(),
                f[0],
                f[1],
                f[2],
                err[0],
                err[1],
                err[2]
            );
            if n % 2 == 1 && n >= 9 {
                // Odd N converges monotonically.
                for i in 0..3 {
                    assert!(err[i].abs() <= last_err[i] + 1e-9, "N = {n}, mode {i}");
                    last_err[i] = err[i].abs();
                }
            }
        }
        let seg = Segmented::new(&spec, 64).unwrap();
        let f = rest_pairs(&seg, 3);
        for i in 0..3 {
            assert!((f[i] - fe[i]).abs() / fe[i] < 0.005, "N = 64 mode {i}");
        }
    }

    #[test]
    fn default_segments_within_one_percent_of_fe() {
        let spec = ShaftSpec::bench_rig();
        let fe = fe_reference();
        let seg = Segmented::new(&spec, DEFAULT_SEGMENTS).unwrap();
        assert!(!seg.disc_on_joint());
        let f = rest_pairs(&seg, 3);
        for i in 0..3 {
            let err = (f[i] - fe[i]).abs() / fe[i];
            assert!(err < 0.01, "mode {i}: {} vs FE {} ({err})", f[i], fe[i]);
        }
        // Timing of one modes() call at the default N (release builds only meaningful).
        let reps = 20;
        for spin in [0.0, 100.0] {
            let t = Instant::now();
            for _ in 0..reps {
                let _ = modes(&seg, spin).unwrap();
            }
            println!(
                "modes() at N = {DEFAULT_SEGMENTS} ({} DOF), spin {spin} rad/s: {:.3} ms per call",
                seg.dof_count(),
                1e3 * t.elapsed().as_secs_f64() / reps as f64
            );
        }
        let fe32 = FeBeam::new(&spec, 32).unwrap();
        let t = Instant::now();
        let _ = modes(&fe32, 100.0).unwrap();
        println!(
            "modes() FE 32 elements ({} DOF): {:.1} ms per call",
            fe32.dof_count(),
            1e3 * t.elapsed().as_secs_f64()
        );
    }

    #[test]
    fn lumped_jeffcott_matches_first_mode() {
        // K0 = 48 EI/L³ with m_eq = m_d + 17/35 m_shaft (Rayleigh, static-deflection shape).
        let spec = ShaftSpec::bench_rig();
        let k0 = 48.0 * spec.bending_stiffness() / spec.length.powi(3);
        let m_eq = spec.disc.mass + 17.0 / 35.0 * spec.shaft_mass();
        let f_lumped = (k0 / m_eq).sqrt() / (2.0 * std::f64::consts::PI);
        let seg = Segmented::new(&spec, DEFAULT_SEGMENTS).unwrap();
        let f = rest_pairs(&seg, 1)[0];
        println!("lumped {f_lumped:.3} Hz, segmented N={DEFAULT_SEGMENTS} {f:.3} Hz");
        assert!((f - f_lumped).abs() / f_lumped < 0.01);
    }

    #[test]
    fn gyroscopic_split_of_disc_rocking_pair() {
        let spec = ShaftSpec::bench_rig();
        let fe = FeBeam::new(&spec, 16).unwrap();
        let seg = Segmented::new(&spec, DEFAULT_SEGMENTS).unwrap();
        let rpm: Vec<f64> = (0..=50).map(|i| 200.0 * i as f64).collect();
        let speeds: Vec<f64> = rpm.iter().map(|&r| rpm_to_rad_per_s(r)).collect();
        for (name, rotor) in [("FE 16", &fe as &dyn LinearRotor), ("segmented", &seg)] {
            let table = campbell(rotor, &speeds, 6).unwrap();
            let rest = table.branches[2].frequency_hz[0];
            for target in [1600.0, 10_000.0] {
                let i = rpm.iter().position(|&r| r == target).unwrap();
                let (b, f) = (&table.branches[2], &table.branches[3]);
                assert_eq!(b.whirl[i], Whirl::Backward, "{name}");
                assert_eq!(f.whirl[i], Whirl::Forward, "{name}");
                println!(
                    "{name:9} {target:6} rpm: rocking pair B {:.2} Hz, F {:.2} Hz (rest {:.2}); \
                     mode 1 B {:.3} F {:.3}; mode 3 B {:.2} F {:.2}",
                    b.frequency_hz[i],
                    f.frequency_hz[i],
                    rest,
                    table.branches[0].frequency_hz[i],
                    table.branches[1].frequency_hz[i],
                    table.branches[4].frequency_hz[i],
                    table.branches[5].frequency_hz[i],
                );
                assert!(f.frequency_hz[i] > rest + 1.0, "{name} {target}");
                assert!(b.frequency_hz[i] < rest - 1.0, "{name} {target}");
            }
        }
    }

    #[test]
    fn first_critical_speed_from_campbell() {
        let spec = ShaftSpec::bench_rig();
        let seg = Segmented::new(&spec, DEFAULT_SEGMENTS).unwrap();
        let fe = FeBeam::new(&spec, 16).unwrap();
        let speeds: Vec<f64> = (0..=30)
            .map(|i| rpm_to_rad_per_s(100.0 * i as f64))
            .collect();
        for (name, rotor) in [("segmented", &seg as &dyn LinearRotor), ("FE 16", &fe)] {
            let table = campbell(rotor, &speeds, 4).unwrap();
            let f1 = table.branches[1].frequency_hz[0];
            let crit = table.critical_speeds(1.0).unwrap();
            if name == "segmented" {
                println!("{table}");
            }
            let first: Vec<_> = crit.iter().filter(|c| c.branch <= 1).collect();
            assert_eq!(first.len(), 2, "{crit:?}");
            for c in first {
                println!(
                    "{name}: 1X critical speed of mode 1 ({}): {:.1} rpm ({:.3} Hz; rest {f1:.3} Hz)",
                    c.whirl, c.rpm, c.frequency_hz
                );
                assert!((c.rpm - f1 * 60.0).abs() / (f1 * 60.0) < 0.002, "{c:?}");
                assert!((c.rpm - 22.18 * 60.0).abs() / 1331.0 < 0.01, "{c:?}");
            }
        }
    }

    #[test]
    fn stiff_bearings_match_pinned() {
        let mut spec = ShaftSpec::bench_rig();
        let pinned = rest_pairs(&Segmented::new(&spec, 9).unwrap(), 3);
        spec.bearings = [Some(Bearing::isotropic(1e9)); 2];
        let sprung = rest_pairs(&Segmented::new(&spec, 9).unwrap(), 3);
        for i in 0..3 {
            assert!((sprung[i] - pinned[i]).abs() / pinned[i] < 1e-3, "mode {i}");
        }
        // A single sprung segment is allowed (a rigid rotor on two bearings).
        assert!(Segmented::new(&spec, 1).is_ok());
    }

    #[test]
    fn disc_on_joint_is_reported() {
        let spec = ShaftSpec::bench_rig();
        let even = Segmented::new(&spec, 8).unwrap();
        assert!(even.disc_on_joint());
        assert_eq!(even.disc_segment().0, 4);
        assert_eq!(even.lateral_map().z.len(), 9);
        let odd = Segmented::new(&spec, 9).unwrap();
        assert!(!odd.disc_on_joint());
        let (s, xi) = odd.disc_segment();
        assert_eq!(s, 4);
        assert!((xi - 0.5).abs() < 1e-12);
        assert_eq!(odd.lateral_map().z.len(), 11);
        assert!((odd.lateral_map().z[odd.lateral_map().disc] - 0.28).abs() < 1e-12);
        assert!((odd.joint_stiffness() - spec.bending_stiffness() * 9.0 / 0.56).abs() < 1e-9);
    }

    #[test]
    fn bad_input_is_a_typed_error() {
        let spec = ShaftSpec::bench_rig();
        assert!(matches!(
            Segmented::new(&spec, 0),
            Err(ModalError::InvalidCount {
                field: "segments",
                value: 0,
                ..
            })
        ));
        assert!(matches!(
            Segmented::new(&spec, 1),
            Err(ModalError::InvalidCount {
                field: "segments",
                ..
            })
        ));
        let mut bad = spec;
        bad.length = -1.0;
        assert!(matches!(
            Segmented::new(&bad, 8),
            Err(ModalError::OutOfRange {
                field: "length",
                ..
            })
        ));
        let mut bad = spec;
        bad.disc.station = 0.6;
        let e = Segmented::new(&bad, 8).unwrap_err();
        assert!(matches!(
            e,
            ModalError::OutOfRange {
                field: "disc.station",
                ..
            }
        ));
        println!("{e}");
    }

    /// The moments `ShearCompliance` solves for satisfy the kinks' definition joint by joint
    /// (φ_j = M_j/k + γ_j − γ_{j−1}, γ_s = −(M_{s+1} − M_s)/(κGAℓ), M_0 = M_N = 0, the disc's
    /// segment rigid in shear; residual measured 4.4e-16 of the kinks), their energy ½ φ·M is
    /// the bending plus the shear energy (2.2e-16), and the dense C⁻¹ the modal chain takes is
    /// positive definite with every eigenvalue at most k (shear only adds compliance).
    #[test]
    fn shear_compliance_solves_the_kinks_definition() {
        let spec = ShaftSpec::bench_rig();
        for (n, disc) in [(21, 10), (8, 4), (2, 1)] {
            let c = ShearCompliance::of(&spec, n, disc);
            let ell = spec.length / n as f64;
            let k = spec.bending_stiffness() / ell;
            let kga_ell = spec.shear_stiffness() * ell;
            let kinks: Vec<[f64; 2]> = (0..n - 1)
                .map(|j| {
                    [
                        1e-3 * (0.7 * j as f64 + 0.3).sin(),
                        -2e-4 * (2.0 + j as f64).ln(),
                    ]
                })
                .collect();
            let mut m = kinks.clone();
            c.moments_in_place(&mut m);
            let moment = |j: isize, comp: usize| -> f64 {
                if j < 0 || j as usize >= n - 1 {
                    0.0
                } else {
                    m[j as usize][comp]
                }
            };
            // Segment s lies between joints s − 1 and s (0-based joints: joint j tops segment j).
            let gamma = |s: usize, comp: usize| -> f64 {
                if s == disc {
                    0.0
                } else {
                    -(moment(s as isize, comp) - moment(s as isize - 1, comp)) / kga_ell
                }
            };
            let scale = kinks.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
            let (mut worst, mut energy, mut parts) = (0.0f64, 0.0, 0.0);
            for j in 0..n - 1 {
                for comp in 0..2 {
                    let phi = m[j][comp] / k + gamma(j + 1, comp) - gamma(j, comp);
                    worst = worst.max((phi - kinks[j][comp]).abs() / scale);
                    energy += 0.5 * kinks[j][comp] * m[j][comp];
                    parts += 0.5 * m[j][comp].powi(2) / k;
                }
            }
            for s in 0..n {
                for comp in 0..2 {
                    parts += 0.5 * kga_ell * gamma(s, comp).powi(2);
                }
            }
            println!(
                "N = {n}: kinks' residual {worst:e}, energy {:e}",
                energy / parts - 1.0
            );
            assert!(worst < 1e-14, "N = {n}: {worst:e}");
            assert!((energy / parts - 1.0).abs() < 1e-14, "N = {n}");
            let dense = c.stiffness();
            let eigen = dense.symmetric_eigenvalues();
            let (low, top) = (eigen.min(), eigen.max());
            assert!(
                low > 0.0 && top <= k * (1.0 + 1e-12),
                "N = {n}: {low} … {top}, k = {k}"
            );
        }
        // Without shear: k on each kink, uncoupled.
        let eb = ShearCompliance::of(&spec.with_beam(BeamTheory::EulerBernoulli), 21, 10);
        let k = spec.bending_stiffness() / (spec.length / 21.0);
        let mut m = vec![[1.0, -2.0]; 20];
        eb.moments_in_place(&mut m);
        assert!(m
            .iter()
            .all(|v| (v[0] - k).abs() < 1e-12 * k && (v[1] + 2.0 * k).abs() < 2e-12 * k));
    }
}
