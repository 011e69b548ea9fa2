//! Finite-element model of the shaft with a rigid disc at a node: Timoshenko beam elements by
//! default (shear deformation and rotary inertia), Euler–Bernoulli ones as an option
//! ([`ShaftSpec::beam`], [`BeamTheory`]).
//!
//! Two-node elements in the two lateral planes, 4 DOF per node in the order `[x, θ_y, y, θ_x]`:
//!
//! * `x`, `y` \[m\]: lateral displacement of the shaft axis;
//! * `θ_y` \[rad\]: small rotation of the section about +y (`= +dx/dz` without shear);
//! * `θ_x` \[rad\]: small rotation of the section about +x (`= −dy/dz` without shear).
//!
//! The rotations are true rotations about the fixed axes, so that the gyroscopic coupling of a
//! body spinning at `Ω` about +z with polar inertia `J_p` enters the θ_x row as `+Ω J_p θ̇_y` and
//! the θ_y row as `−Ω J_p θ̇_x` (`G[θx, θy] = +J_p`, `G[θy, θx] = −J_p`).
//!
//! The displacement and the section's rotation are interpolated interdependently (Kosmatka 1993,
//! with Φ = 12EI/(κGAh²), κ Cowper's shear coefficient of the solid circle): the element is exact
//! under end loads and free of shear locking, and at Φ = 0 its shape functions are the Hermite
//! cubics and their slopes. Element matrices (length h) are integrated by 4-point Gauss–Legendre
//! quadrature, exact for these polynomials:
//!
//! * `M_e = ∫ ρA (N_xᵀN_x + N_yᵀN_y) dz + ∫ ρI (B_αᵀB_α + B_βᵀB_β) dz` (consistent mass; the
//!   second integral is the optional rotary inertia of the shaft sections);
//! * `K_e = ∫ EI (B_α'ᵀB_α' + B_β'ᵀB_β') dz + ∫ κGA (Γ_xᵀΓ_x + Γ_yᵀΓ_y) dz` (bending, and the shear
//!   strains Γ = dw/dz − the section's slope);
//! * `G_e = ∫ 2ρI (B_αᵀB_β − B_βᵀB_α) dz` (shaft polar inertia per length `ρ I_p = 2ρI`,
//!   included with the rotary inertia).
//!
//! Shear matters little on this slender shaft (L/d = 56): Euler–Bernoulli elements put the
//! bench rotor's first three modes 0.034 %, 0.054 % and 0.31 % high (22.171, 207.094 and
//! 406.993 Hz pinned, 64 elements); the element is checked against the closed form of a pinned
//! Timoshenko beam in the tests.
//!
//! Supports (`ShaftSpec::bearings`, bottom then top): `None` removes the `x` and `y` DOFs of that
//! end node (exact pin, rotation free); `Some(k_b)` adds `k_b` to those diagonal terms instead.

use super::{
    add_gyroscopic, add_outer, select_columns, select_square, BeamTheory, LateralMap, LinearRotor,
    ModalError, ModalResult, RotorMatrices, ShaftSpec,
};
use nalgebra::DMatrix;

/// DOFs per node.
const NODE_DOFS: usize = 4;

/// 4-point Gauss–Legendre abscissae on [−1, 1].
const GAUSS_X: [f64; 4] = [
    -0.861_136_311_594_052_6,
    -0.339_981_043_584_856_3,
    0.339_981_043_584_856_3,
    0.861_136_311_594_052_6,
];
/// 4-point Gauss–Legendre weights.
const GAUSS_W: [f64; 4] = [
    0.347_854_845_137_453_9,
    0.652_145_154_862_546_1,
    0.652_145_154_862_546_1,
    0.347_854_845_137_453_9,
];

/// Which of a node's four DOFs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NodeDof {
    /// Lateral displacement x \[m\].
    X,
    /// Rotation about +y, `θ_y = dx/dz` \[rad\].
    ThetaY,
    /// Lateral displacement y \[m\].
    Y,
    /// Rotation about +x, `θ_x = −dy/dz` \[rad\].
    ThetaX,
}

impl NodeDof {
    fn offset(self) -> usize {
        match self {
            NodeDof::X => 0,
            NodeDof::ThetaY => 1,
            NodeDof::Y => 2,
            NodeDof::ThetaX => 3,
        }
    }
}

/// Modelling options of [`FeBeam`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FeOptions {
    /// Include the rotary inertia `ρI` and the gyroscopic (polar) inertia `2ρI` of the shaft
    /// sections (the disc's inertias are always included). Default `true`.
    pub shaft_rotary_inertia: bool,
}

impl Default for FeOptions {
    fn default() -> Self {
        Self {
            shaft_rotary_inertia: true,
        }
    }
}

/// The finite-element reference model.
#[derive(Debug, Clone)]
pub struct FeBeam {
    spec: ShaftSpec,
    options: FeOptions,
    node_z: Vec<f64>,
    disc_node: usize,
    /// Full-DOF index → reduced index (None if constrained).
    reduced_index: Vec<Option<usize>>,
    matrices: RotorMatrices,
    lateral: LateralMap,
}

impl FeBeam {
    /// Builds the model with `elements` beam elements and default [`FeOptions`].
    ///
    /// The disc station is made a node: `n₁ = round(elements · a/L)` elements (at least one on
    /// each side of an interior disc) uniformly span `[0, a]`, the rest uniformly span `[a, L]`
    /// (uniform overall when `a/L · elements` is an integer, e.g. an even count for a midspan
    /// disc). Errors: an invalid spec, `elements = 0`, or `elements < 2` with an interior disc.
    pub fn new(spec: &ShaftSpec, elements: usize) -> ModalResult<Self> {
        Self::with_options(spec, elements, FeOptions::default())
    }

    /// As [`FeBeam::new`] with explicit options.
    pub fn with_options(
        spec: &ShaftSpec,
        elements: usize,
        options: FeOptions,
    ) -> ModalResult<Self> {
        spec.validate()?;
        let length = spec.length;
        let a = spec.disc.station;
        let interior = a > 0.0 && a < length;
        let min_elements = if interior { 2 } else { 1 };
        if elements < min_elements {
            return Err(ModalError::InvalidCount {
                field: "elements",
                value: elements,
                allowed: format!(
                    ">= {min_elements} (one on each side of the disc at {a} m of {length} m)"
                ),
            });
        }
        // Mesh with the disc on a node.
        let below = if a <= 0.0 {
            0
        } else if a >= length {
            elements
        } else {
            ((elements as f64 * a / length).round() as usize).clamp(1, elements - 1)
        };
        let above = elements - below;
        let mut node_z = Vec::with_capacity(elements + 1);
        for i in 0..=below {
            node_z.push(if below == 0 {
                0.0
            } else {
                a * i as f64 / below as f64
            });
        }
        for i in 1..=above {
            node_z.push(a + (length - a) * i as f64 / above as f64);
        }
        let disc_node = below;
        let nodes = node_z.len();
        let full = NODE_DOFS * nodes;

        let ea = spec.mass_per_length();
        let ei = spec.bending_stiffness();
        let rho_i = spec.density * spec.second_moment();
        let shear = spec.beam == BeamTheory::Timoshenko;
        let kga = spec.shear_coefficient() * spec.shear_modulus * spec.area();
        let mut m = DMatrix::zeros(full, full);
        let mut g = DMatrix::zeros(full, full);
        let mut k = DMatrix::zeros(full, full);

        for e in 0..elements {
            let h = node_z[e + 1] - node_z[e];
            let base = NODE_DOFS * e;
            // Φ = 12 EI/(κGA h²): the element's bending-to-shear flexibility ratio.
            let phi = if shear {
                12.0 * ei / (kga * h * h)
            } else {
                0.0
            };
            for (&t, &w) in GAUSS_X.iter().zip(GAUSS_W.iter()) {
                let xi = 0.5 * (1.0 + t);
                let dz = 0.5 * h * w;
                let r = ElementRows::at(xi, h, phi, base);
                add_outer(&mut m, &r.x, &r.x, ea * dz);
                add_outer(&mut m, &r.y, &r.y, ea * dz);
                add_outer(&mut k, &r.curv_x, &r.curv_x, ei * dz);
                add_outer(&mut k, &r.curv_y, &r.curv_y, ei * dz);
                if shear {
                    add_outer(&mut k, &r.shear_x, &r.shear_x, kga * dz);
                    add_outer(&mut k, &r.shear_y, &r.shear_y, kga * dz);
                }
                if options.shaft_rotary_inertia {
                    add_outer(&mut m, &r.alpha, &r.alpha, rho_i * dz);
                    add_outer(&mut m, &r.beta, &r.beta, rho_i * dz);
                    add_gyroscopic(&mut g, &r.alpha, &r.beta, 2.0 * rho_i * dz);
                }
            }
        }

        // Rigid disc at its node.
        let d = &spec.disc;
        let dof = |node: usize, which: NodeDof| NODE_DOFS * node + which.offset();
        let (dx, dty, dy, dtx) = (
            dof(disc_node, NodeDof::X),
            dof(disc_node, NodeDof::ThetaY),
            dof(disc_node, NodeDof::Y),
            dof(disc_node, NodeDof::ThetaX),
        );
        m[(dx, dx)] += d.mass;
        m[(dy, dy)] += d.mass;
        m[(dty, dty)] += d.diametral_inertia;
        m[(dtx, dtx)] += d.diametral_inertia;
        add_gyroscopic(&mut g, &[(dtx, 1.0)], &[(dty, 1.0)], d.polar_inertia);

        // Supports.
        let ends = [0, nodes - 1];
        let mut constrained = vec![false; full];
        let mut c = DMatrix::zeros(full, full);
        for (&node, bearing) in ends.iter().zip(spec.bearings) {
            for (which, axis) in [NodeDof::X, NodeDof::Y].into_iter().zip(0..) {
                let i = dof(node, which);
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
        let mut reduced_index = vec![None; full];
        for (r, &i) in keep.iter().enumerate() {
            reduced_index[i] = Some(r);
        }

        let mut lx = DMatrix::zeros(nodes, full);
        let mut ly = DMatrix::zeros(nodes, full);
        for node in 0..nodes {
            lx[(node, dof(node, NodeDof::X))] = 1.0;
            ly[(node, dof(node, NodeDof::Y))] = 1.0;
        }

        let matrices = RotorMatrices {
            mass: select_square(&m, &keep),
            gyroscopic: select_square(&g, &keep),
            stiffness: select_square(&k, &keep),
            damping: select_square(&c, &keep),
        };
        let lateral = LateralMap {
            z: node_z.clone(),
            x: select_columns(&lx, &keep),
            y: select_columns(&ly, &keep),
            disc: disc_node,
        };
        Ok(Self {
            spec: *spec,
            options,
            node_z,
            disc_node,
            reduced_index,
            matrices,
            lateral,
        })
    }

    /// The spec the model was built from.
    pub fn spec(&self) -> &ShaftSpec {
        &self.spec
    }

    /// The options the model was built with.
    pub fn options(&self) -> FeOptions {
        self.options
    }

    /// Node positions `z_i` \[m\], ascending from 0 to L.
    pub fn node_z(&self) -> &[f64] {
        &self.node_z
    }

    /// Index of the node carrying the disc.
    pub fn disc_node(&self) -> usize {
        self.disc_node
    }

    /// Index in the generalized coordinates of a node's DOF; `None` if the node does not exist
    /// or the DOF is constrained (pinned end).
    pub fn dof(&self, node: usize, which: NodeDof) -> Option<usize> {
        if node >= self.node_z.len() {
            return None;
        }
        self.reduced_index
            .get(NODE_DOFS * node + which.offset())
            .copied()
            .flatten()
    }
}

impl LinearRotor for FeBeam {
    fn matrices(&self) -> &RotorMatrices {
        &self.matrices
    }
    fn lateral_map(&self) -> &LateralMap {
        &self.lateral
    }
}

/// Sparse rows of one element at a quadrature point, over the element's 8 full DOFs
/// `[x_i, θy_i, y_i, θx_i, x_j, θy_j, y_j, θx_j]` starting at `base`.
struct ElementRows {
    x: [(usize, f64); 4],
    y: [(usize, f64); 4],
    /// θ_y: the section's rotation about +y (= dx/dz without shear).
    beta: [(usize, f64); 4],
    /// θ_x: the section's rotation about +x (= −dy/dz without shear).
    alpha: [(usize, f64); 4],
    /// dθ_y/dz and its y-plane counterpart: the curvatures.
    curv_x: [(usize, f64); 4],
    curv_y: [(usize, f64); 4],
    /// The shear strains γ = dw/dz − (the section's slope), in each plane.
    shear_x: [(usize, f64); 4],
    shear_y: [(usize, f64); 4],
}

impl ElementRows {
    /// At ξ = z/h of an element of length `h` and shear parameter `phi` (Φ = 12EI/(κGAh²); 0 for
    /// Euler–Bernoulli): the interdependent interpolation of a Timoshenko element (Kosmatka 1993),
    /// displacement and section slope each interpolated so that the element is exact under end
    /// loads; at Φ = 0 the Hermite cubics and their derivative.
    fn at(xi: f64, h: f64, phi: f64, base: usize) -> Self {
        let (x2, x3) = (xi * xi, xi * xi * xi);
        let c = 1.0 / (1.0 + phi);
        // Displacement w = N1 w1 + N2 s1 + N3 w2 + N4 s2 (s the section slopes).
        let n = [
            c * (2.0 * x3 - 3.0 * x2 - phi * xi + 1.0 + phi),
            c * h * (x3 - (2.0 + 0.5 * phi) * x2 + (1.0 + 0.5 * phi) * xi),
            -c * (2.0 * x3 - 3.0 * x2 - phi * xi),
            c * h * (x3 - (1.0 - 0.5 * phi) * x2 - 0.5 * phi * xi),
        ];
        // The section slope s, and its derivative d/dz = (1/h) d/dξ.
        let slope = [
            c * 6.0 * (x2 - xi) / h,
            c * (3.0 * x2 - (4.0 + phi) * xi + 1.0 + phi),
            -c * 6.0 * (x2 - xi) / h,
            c * (3.0 * x2 - (2.0 - phi) * xi),
        ];
        let dslope = [
            c * 6.0 * (2.0 * xi - 1.0) / (h * h),
            c * (6.0 * xi - 4.0 - phi) / h,
            -c * 6.0 * (2.0 * xi - 1.0) / (h * h),
            c * (6.0 * xi - 2.0 + phi) / h,
        ];
        // γ = dw/dz − s: constant along the element.
        let gamma = [-c * phi / h, -0.5 * c * phi, c * phi / h, -0.5 * c * phi];
        // x plane: (w1, s1, w2, s2) = (x_i, θy_i, x_j, θy_j), all signs +.
        let xi_dofs = [base, base + 1, base + 4, base + 5];
        // y plane: (w1, s1, w2, s2) = (y_i, −θx_i, y_j, −θx_j).
        let yi_dofs = [base + 2, base + 3, base + 6, base + 7];
        let ysign = [1.0, -1.0, 1.0, -1.0];
        let px = |f: &[f64; 4]| std::array::from_fn(|a| (xi_dofs[a], f[a]));
        let py = |f: &[f64; 4], s: f64| std::array::from_fn(|a| (yi_dofs[a], s * ysign[a] * f[a]));
        Self {
            x: px(&n),
            y: py(&n, 1.0),
            beta: px(&slope),
            alpha: py(&slope, -1.0),
            curv_x: px(&dslope),
            curv_y: py(&dslope, 1.0),
            shear_x: px(&gamma),
            shear_y: py(&gamma, 1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::eigen::modes;
    use super::*;
    use crate::Bearing;

    /// Distinct (pair-averaged) frequencies at rest, in Hz: at Ω = 0 every mode is a
    /// degenerate x/y pair.
    fn rest_pairs(rotor: &dyn LinearRotor, count: usize) -> Vec<f64> {
        let m = modes(rotor, 0.0).unwrap();
        (0..count)
            .map(|i| 0.5 * (m[2 * i].frequency_hz + m[2 * i + 1].frequency_hz))
            .collect()
    }

    /// Exact Euler–Bernoulli frequencies \[Hz\] of a pinned–pinned uniform beam with a rigid
    /// disc (mass m, diametral inertia J_d) at midspan, no shaft rotary inertia, at rest.
    ///
    /// Half-beam h = L/2, w = A sin βz + B sinh βz (pinned at z = 0), ω² = EI β⁴/ρA.
    /// Symmetric modes (w'(h) = 0, −2EI w'''(h) = m ω² w(h)):
    ///   4 cos βh − (m β/ρA)(sin βh − cos βh tanh βh) = 0.
    /// Antisymmetric modes (w(h) = 0, EI w''(h) = (J_d/2) ω² w'(h)):
    ///   2 sin βh + (J_d β³/(2ρA))(cos βh − sin βh coth βh) = 0.
    fn analytic_midspan(spec: &ShaftSpec, count: usize) -> Vec<f64> {
        let h = 0.5 * spec.length;
        let ra = spec.mass_per_length();
        let ei = spec.bending_stiffness();
        let (md, jd) = (spec.disc.mass, spec.disc.diametral_inertia);
        let sym = |b: f64| {
            let x = b * h;
            4.0 * x.cos() - md * b / ra * (x.sin() - x.cos() * x.tanh())
        };
        let anti = |b: f64| {
            let x = b * h;
            2.0 * x.sin() + jd * b.powi(3) / (2.0 * ra) * (x.cos() - x.sin() / x.tanh())
        };
        let mut betas = Vec::new();
        for f in [&sym as &dyn Fn(f64) -> f64, &anti] {
            // Scan βh in (0, 20) for sign changes, then bisect.
            let steps = 20_000;
            let mut prev_x = 1e-6;
            let mut prev = f(prev_x / h);
            for i in 1..=steps {
                let x = 20.0 * i as f64 / steps as f64;
                let v = f(x / h);
                if prev.signum() != v.signum() && prev.is_finite() && v.is_finite() {
                    let (mut lo, mut hi) = (prev_x / h, x / h);
                    for _ in 0..200 {
                        let mid = 0.5 * (lo + hi);
                        if f(mid).signum() == f(lo).signum() {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    betas.push(0.5 * (lo + hi));
                }
                prev_x = x;
                prev = v;
            }
        }
        let mut freqs: Vec<f64> = betas
            .iter()
            .map(|b| b * b * (ei / ra).sqrt() / (2.0 * std::f64::consts::PI))
            .collect();
        freqs.sort_by(f64::total_cmp);
        freqs.truncate(count);
        freqs
    }

    #[test]
    fn consistent_mass_matches_textbook() {
        // One element of the x plane: ρAh/420 · [156, 22h, 54, −13h; …; 4h² …].
        let mut s = ShaftSpec::bench_rig();
        s.disc.mass = 0.0;
        s.disc.polar_inertia = 0.0;
        s.disc.diametral_inertia = 0.0;
        s.disc.station = 0.0;
        s.bearings = [Some(Bearing::isotropic(1.0)); 2];
        s.beam = BeamTheory::EulerBernoulli;
        let fe = FeBeam::with_options(
            &s,
            1,
            FeOptions {
                shaft_rotary_inertia: false,
            },
        )
        .unwrap();
        let m = &fe.matrices().mass;
        let k = &fe.matrices().stiffness;
        let h = s.length;
        let c = s.mass_per_length() * h / 420.0;
        assert!((m[(0, 0)] - 156.0 * c).abs() < 1e-12);
        assert!((m[(0, 1)] - 22.0 * h * c).abs() < 1e-12);
        assert!((m[(0, 4)] - 54.0 * c).abs() < 1e-12);
        assert!((m[(1, 5)] + 3.0 * h * h * c).abs() < 1e-12);
        // y plane with θ_x = −dy/dz flips the coupling sign.
        assert!((m[(2, 3)] + 22.0 * h * c).abs() < 1e-12);
        let ei = s.bending_stiffness();
        assert!((k[(0, 0)] - 12.0 * ei / h.powi(3) - 1.0).abs() < 1e-9);
        assert!((k[(0, 1)] - 6.0 * ei / h.powi(2)).abs() < 1e-9);
        assert!((k[(2, 3)] + 6.0 * ei / h.powi(2)).abs() < 1e-9);
        assert!((k[(1, 5)] - 2.0 * ei / h).abs() < 1e-9);
    }

    #[test]
    fn first_mode_at_rest_matches_expected_and_analytic() {
        let spec = ShaftSpec::bench_rig();
        let fe = FeBeam::new(&spec, 32).unwrap();
        let f = rest_pairs(&fe, 4);
        let fe_no_rot = FeBeam::with_options(
            &spec.with_beam(BeamTheory::EulerBernoulli),
            32,
            FeOptions {
                shaft_rotary_inertia: false,
            },
        )
        .unwrap();
        let f_nr = rest_pairs(&fe_no_rot, 4);
        let exact = analytic_midspan(&spec, 4);

        // Rayleigh (static-deflection shape, 17/35 of the shaft mass) and Dunkerley.
        let ei = spec.bending_stiffness();
        let l = spec.length;
        let k0 = 48.0 * ei / l.powi(3);
        let two_pi = 2.0 * std::f64::consts::PI;
        let rayleigh = (k0 / (spec.disc.mass + 17.0 / 35.0 * spec.shaft_mass())).sqrt() / two_pi;
        let f_disc = (k0 / spec.disc.mass).sqrt() / two_pi;
        let f_shaft = std::f64::consts::PI / (2.0 * l * l) * (ei / spec.mass_per_length()).sqrt();
        let dunkerley = 1.0 / (1.0 / (f_disc * f_disc) + 1.0 / (f_shaft * f_shaft)).sqrt();

        println!("FE 32 elements at rest [Hz] (shaft rotary inertia on): {f:.3?}");
        println!("FE 32 elements at rest [Hz] (shaft rotary inertia off): {f_nr:.3?}");
        println!("analytic EB, point disc (no shaft rotary inertia) [Hz]: {exact:.3?}");
        println!("Rayleigh (17/35) {rayleigh:.3} Hz, Dunkerley {dunkerley:.3} Hz");

        assert!((f[0] - 22.18).abs() / 22.18 < 0.005, "first mode {}", f[0]);
        assert!(f[1] > 200.0 && f[1] < 220.0, "second {}", f[1]);
        assert!(f[2] > 400.0 && f[2] < 425.0, "third {}", f[2]);
        // Independent analytic check: the FE (without rotary inertia, which the closed form
        // omits) reproduces the transcendental roots.
        for i in 0..4 {
            assert!(
                (f_nr[i] - exact[i]).abs() / exact[i] < 1e-5,
                "mode {i}: FE {} vs exact {}",
                f_nr[i],
                exact[i]
            );
        }
        assert!((rayleigh - f[0]).abs() / f[0] < 0.005);
        // Dunkerley is a lower bound.
        assert!(dunkerley < f[0] && dunkerley > 0.97 * f[0]);
    }

    #[test]
    fn mesh_convergence_16_to_32() {
        let spec = ShaftSpec::bench_rig();
        let f16 = rest_pairs(&FeBeam::new(&spec, 16).unwrap(), 3);
        let f32 = rest_pairs(&FeBeam::new(&spec, 32).unwrap(), 3);
        let f8 = rest_pairs(&FeBeam::new(&spec, 8).unwrap(), 3);
        println!("FE  8 elements: {f8:.4?}");
        println!("FE 16 elements: {f16:.4?}");
        println!("FE 32 elements: {f32:.4?}");
        for i in 0..3 {
            assert!((f16[i] - f32[i]).abs() / f32[i] < 1e-3, "mode {i}");
        }
    }

    #[test]
    fn stiff_bearings_approach_exact_pin() {
        let mut spec = ShaftSpec::bench_rig();
        let pinned = rest_pairs(&FeBeam::new(&spec, 16).unwrap(), 3);
        spec.bearings = [Some(Bearing::isotropic(1e9)); 2];
        let sprung = rest_pairs(&FeBeam::new(&spec, 16).unwrap(), 3);
        for i in 0..3 {
            assert!(sprung[i] < pinned[i] * (1.0 + 1e-12));
            assert!((sprung[i] - pinned[i]).abs() / pinned[i] < 1e-3, "mode {i}");
        }
    }

    /// Unequal k_xx and k_yy split each pair at rest into an x mode and a y mode: the sorted
    /// spectrum is the union of the isotropic rotor's on k_xx and its on k_yy, each mode planar.
    #[test]
    fn unequal_bearing_axes_split_the_pairs_into_planar_modes() {
        let mut spec = ShaftSpec::bench_rig();
        let (kxx, kyy) = (2e5, 8e5);
        let mut with = |k: Bearing| {
            spec.bearings = [Some(k); 2];
            modes(&FeBeam::new(&spec, 16).unwrap(), 0.0).unwrap()
        };
        let x = with(Bearing::isotropic(kxx));
        let y = with(Bearing::isotropic(kyy));
        let split = with(Bearing {
            kxx,
            kyy,
            ..Bearing::isotropic(0.0)
        });
        let mut expected: Vec<f64> = (0..3)
            .flat_map(|i| [x[2 * i].frequency_hz, y[2 * i].frequency_hz])
            .collect();
        expected.sort_by(f64::total_cmp);
        for (i, f) in expected.iter().enumerate() {
            let m = &split[i];
            // Measured: 5.4e-14 and a whirl ratio of 3.4e-12 at most.
            assert!(
                (m.frequency_hz - f).abs() / f < 1e-12,
                "mode {i}: {} {f}",
                m.frequency_hz
            );
            assert!(
                m.whirl_ratio.abs() < 1e-10,
                "mode {i} planar: {}",
                m.whirl_ratio
            );
        }
        // The soft bearings lower mode 1 measurably: 2e5 N/m against 8e5 N/m.
        assert!(expected[1] / expected[0] > 1.01, "{expected:?}");
    }

    #[test]
    fn off_centre_disc_and_dof_lookup() {
        let mut spec = ShaftSpec::bench_rig();
        spec.disc.station = 0.2;
        let fe = FeBeam::new(&spec, 14).unwrap();
        assert!((fe.node_z()[fe.disc_node()] - 0.2).abs() < 1e-15);
        assert_eq!(fe.dof(0, NodeDof::X), None);
        assert_eq!(fe.dof(0, NodeDof::ThetaY), Some(0));
        assert!(fe.dof(99, NodeDof::X).is_none());
        assert_eq!(fe.dof_count(), 4 * 15 - 4);
    }

    #[test]
    fn bad_input_is_a_typed_error() {
        let spec = ShaftSpec::bench_rig();
        assert!(matches!(
            FeBeam::new(&spec, 0),
            Err(ModalError::InvalidCount {
                field: "elements",
                value: 0,
                ..
            })
        ));
        assert!(matches!(
            FeBeam::new(&spec, 1),
            Err(ModalError::InvalidCount {
                field: "elements",
                ..
            })
        ));
        let mut bad = spec;
        bad.disc.station = -0.01;
        assert!(matches!(
            FeBeam::new(&bad, 8),
            Err(ModalError::OutOfRange {
                field: "disc.station",
                ..
            })
        ));
        let mut bad = spec;
        bad.diameter = -0.01;
        assert!(matches!(
            FeBeam::new(&bad, 8),
            Err(ModalError::OutOfRange {
                field: "diameter",
                ..
            })
        ));
    }
}

#[cfg(test)]
mod timoshenko_tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
    use super::super::eigen::modes;
    use super::*;
    use crate::Bearing;

    /// The closed form of a uniform Timoshenko beam pinned at both ends, mode n: with
    /// v = V sin kz, θ = Θ cos kz, k = nπ/L, the lower root ω² of
    /// (ρAω² − κGAk²)(ρIω² − EIk² − κGA) − (κGAk)² = 0 \[rad/s\].
    fn pinned_timoshenko(spec: &ShaftSpec, n: usize) -> f64 {
        let (ei, rho_a) = (spec.bending_stiffness(), spec.mass_per_length());
        let rho_i = spec.density * spec.second_moment();
        let kga = spec.shear_coefficient() * spec.shear_modulus * spec.area();
        let k = n as f64 * std::f64::consts::PI / spec.length;
        // a ω⁴ + b ω² + c = 0
        let a = rho_a * rho_i;
        let b = -(rho_a * (ei * k * k + kga) + rho_i * kga * k * k);
        let c = kga * k * k * (ei * k * k + kga) - (kga * k).powi(2);
        ((-b - (b * b - 4.0 * a * c).sqrt()) / (2.0 * a)).sqrt()
    }

    /// One Timoshenko element's stiffness is the textbook one (Przemieniecki):
    /// EI/((1 + Φ)h³) [12, 6h, −12, 6h; 6h, (4 + Φ)h², −6h, (2 − Φ)h²; …].
    #[test]
    fn one_element_stiffness_is_the_textbook_one() {
        let mut s = bare(0.05, 0.01);
        s.disc.station = 0.0;
        s.bearings = [Some(Bearing::isotropic(1.0)); 2];
        let fe = FeBeam::with_options(&s, 1, FeOptions::default()).unwrap();
        let k = &fe.matrices().stiffness;
        let (h, ei) = (s.length, s.bending_stiffness());
        let phi = 12.0 * ei / (s.shear_coefficient() * s.shear_modulus * s.area() * h * h);
        let c = ei / ((1.0 + phi) * h.powi(3));
        let scale = 12.0 * c;
        for (i, j, want) in [
            (0, 0, 12.0 * c + 1.0),
            (0, 1, 6.0 * h * c),
            (0, 4, -12.0 * c),
            (1, 1, (4.0 + phi) * h * h * c),
            (1, 5, (2.0 - phi) * h * h * c),
            (2, 3, -6.0 * h * c),
        ] {
            assert!(
                (k[(i, j)] - want).abs() < 1e-12 * scale,
                "K[{i},{j}] = {} ≠ {want}",
                k[(i, j)]
            );
        }
    }

    fn bare(length: f64, diameter: f64) -> ShaftSpec {
        let mut s = ShaftSpec::bench_rig();
        s.length = length;
        s.diameter = diameter;
        s.disc.mass = 0.0;
        s.disc.polar_inertia = 0.0;
        s.disc.diametral_inertia = 0.0;
        s.disc.station = 0.5 * length;
        s
    }

    /// Modes 1–3 of a pinned shaft without its disc against the closed form, 40 elements, for the
    /// bench's slender shaft (L/d = 56: measured 1.8e-7, 2.8e-6, 1.4e-5, where Euler–Bernoulli
    /// elements are 2.9e-4, 1.2e-3, 2.6e-3 high) and a stubby one (L/d = 5: 1.7e-5, 2.1e-4,
    /// 8.0e-4, against 3.4 %, 11.6 %, 21 % high). The error falls 4-fold per halving of the
    /// elements (80: 3.1e-6 on the bench's mode 3).
    #[test]
    fn pinned_shaft_matches_the_timoshenko_closed_form() {
        const ELEMENTS: usize = 40;
        for (length, diameter) in [(0.56, 0.01), (0.5, 0.1)] {
            let spec = bare(length, diameter);
            let rest = |beam: BeamTheory| -> Vec<f64> {
                let fe = FeBeam::new(&spec.with_beam(beam), ELEMENTS).unwrap();
                let mut f: Vec<f64> = modes(&fe, 0.0).unwrap().iter().map(|m| m.omega).collect();
                f.sort_by(f64::total_cmp);
                f.chunks(2).map(|p| 0.5 * (p[0] + p[1])).take(3).collect()
            };
            let (timoshenko, euler) = (
                rest(BeamTheory::Timoshenko),
                rest(BeamTheory::EulerBernoulli),
            );
            for n in 1..=3 {
                let exact = pinned_timoshenko(&spec, n);
                let (e_t, e_b) = (timoshenko[n - 1] / exact - 1.0, euler[n - 1] / exact - 1.0);
                println!(
                    "L/d = {:.0}, mode {n}: closed form {:.4} Hz; Timoshenko FE {e_t:+.2e}, \
                     Euler–Bernoulli FE {e_b:+.2e}",
                    length / diameter,
                    exact / std::f64::consts::TAU
                );
                let bound = if length / diameter > 20.0 { 1e-4 } else { 5e-3 };
                assert!(e_t.abs() < bound, "mode {n}: {e_t}");
            }
        }
    }
}
