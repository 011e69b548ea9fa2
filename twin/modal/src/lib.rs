//! Linear modal analysis of the bench rotor: a vertical shaft with a rigid disc, pinned at both
//! ends — natural frequencies, forward/backward whirl, mode shapes, Campbell diagram and critical
//! speeds.
//!
//! Self-contained: depends only on `std`, `nalgebra` and `thiserror`. SI units throughout
//! (m, kg, s, N, Pa, rad); spin speeds Ω in rad/s ([`rpm_to_rad_per_s`] converts).
//!
//! # Two models of the same rotor
//!
//! Both implement [`LinearRotor`]: they assemble `M q̈ + Ω G q̇ + K q = 0` (M, K symmetric
//! positive definite, G skew, per unit spin) in their own coordinates `q`, and a
//! [`LateralMap`] from `q` to the lateral displacements x(z), y(z) of the shaft axis.
//!
//! * [`fe_beam::FeBeam`] — the independent reference: Euler–Bernoulli Hermite-cubic beam
//!   elements, consistent mass, optional (default on) rotary and gyroscopic inertia of the shaft
//!   sections, the rigid disc (m_d, J_d, J_p) on a node. 4 DOF per node `[x, θ_y, y, θ_x]`.
//!   No Timoshenko shear (estimated effect −0.01/−0.09/−0.19 % on modes 1–3).
//! * [`segmented::Segmented`] — the linearisation of the rapier multibody: N rigid segments
//!   (each the shaft's rigid cylinder over ℓ = L/N: mass ρAℓ, transverse inertia
//!   m(3r² + ℓ²)/12, polar m r²/2) joined at the N − 1 interior points by spherical joints with
//!   isotropic bending springs **k = EI/ℓ**, no spring at the pinned ends, the disc rigidly
//!   fixed to the segment containing its station (on a joint: the segment above; use an odd N
//!   for a midspan disc). Coordinates: the lateral displacements `[x_i, y_i]` of the N + 1
//!   segment end points.
//!
//! Supports ([`ShaftSpec::bearings`], bottom then top): `None` = exactly pinned (the end's lateral
//! DOFs removed, rotation free); `Some(Bearing { kxx, kyy, cxx, cyy })` = lateral springs and
//! dampers at that end along x and y (1e9 N/m reproduces the pin to < 1e-3; dampers make the
//! eigenproblem damped, [`eigen`]). Unequal k_xx and k_yy split each x/y pair at
//! rest into two planar modes, whose whirl label follows the sign of the (then tiny) `Im(X Ȳ)`.
//!
//! # Sign conventions
//!
//! z is the shaft axis (0 = bottom support, L = motor coupling), spin Ω > 0 about +z. Tilts are
//! true small rotations about the fixed axes: `θ_y = β = +dx/dz`, `θ_x = α = −dy/dz`. A body
//! of polar inertia J_p then adds `+Ω J_p β̇` to its α equation and `−Ω J_p α̇` to its β
//! equation, i.e. `G = J_p (r_αᵀ r_β − r_βᵀ r_α)` for `α = r_α q`, `β = r_β q`. Checked
//! against the closed form of a tilting disc, `J_d ω² ∓ J_p Ω ω − k = 0` (upper sign forward).
//! Whirl: for the eigenvalue `+iω` an orbit is forward (with the spin) when `Im(X Ȳ) > 0`;
//! the label uses the sum over all stations (see [`eigen`]).
//!
//! # The solver
//!
//! [`modes`] turns the quadratic problem into the 2n-state skew-symmetric matrix
//! `A = [[0, Cᵀ], [−C, −Ĝ]]` (`C = L_M⁻¹ L_K`, `Ĝ = Ω L_M⁻¹ G L_M⁻ᵀ`), takes its real Schur
//! form and reads each eigenvector off its 2×2 block; degenerate x/y pairs (at rest) are
//! rotated into circular forward/backward modes. [`campbell`] tracks the lowest modes over
//! speeds by MAC and [`CampbellTable::critical_speeds`] interpolates crossings with the
//! `r·Ω/2π` lines. Timing (release, this 2-core machine): 3–4 ms per [`modes`] call for the
//! segmented model at the default N = 21 (40 DOF); 55–80 ms for the FE model with 32
//! elements (128 DOF).
//!
//! # The bench rig and what the tests measure
//!
//! [`ShaftSpec::bench_rig`]: L = 0.560 m, d = 10 mm, E = 200 GPa, ρ = 7850 kg/m³
//! (EI = 98.17 N·m², shaft mass 0.3453 kg); steel disc R = 37.5 mm, t = 35 mm at a = 0.280 m,
//! `m_d = ρπR²t = 1.2138 kg` (bore not subtracted), `J_p = m R²/2 = 8.535e-4 kg·m²`,
//! `J_d = m(3R² + t²)/12 = 5.506e-4 kg·m²`.
//!
//! At rest, Hz (every mode is a degenerate x/y pair):
//!
//! | model                                        | mode 1 | mode 2 (disc rocking) | mode 3 | mode 4 |
//! |----------------------------------------------|-------:|------:|------:|------:|
//! | FE 32 el., Timoshenko, shaft rotary inertia on (default) | 22.171 | 207.094 | 406.996 | 558.099 |
//! | FE 32 el., Euler–Bernoulli, shaft rotary inertia off | 22.179 | 207.258 | 408.455 | 559.793 |
//! | exact EB transcendental roots (rotary off)   | 22.179 | 207.258 | 408.454 | 559.792 |
//! | Rayleigh, 48EI/L³ with m_d + 17/35 m_shaft   | 22.181 |   |   |   |
//! | Dunkerley (lower bound)                      | 22.162 |   |   |   |
//!
//! Euler–Bernoulli FE mesh convergence (modes 1–3): 8 el. 22.1784 / 207.2289 / 408.5165; 16 el.
//! 22.1784 / 207.2076 / 408.2746; 32 el. 22.1784 / 207.2062 / 408.2592 (16 → 32: < 0.004 %).
//! Shear lowers them by 0.03 / 0.05 / 0.31 %. Modes 2 and 3 sit at the low end of the expected
//! 207–213 / 408–419 Hz bands: this is the point-disc value; a model that also stiffened the
//! 35 mm of shaft inside the disc would come out higher.
//!
//! Segmented model (shear-corrected, [`ShearCompliance`]) vs the Timoshenko FE (32 el.) at rest,
//! error of modes 1 / 2 / 3 in %:
//!
//! | N  | disc on joint | f1 | f2 | f3 | err1 | err2 | err3 |
//! |---:|:---:|---:|---:|---:|---:|---:|---:|
//! |  4 | yes | 21.038 | 218.132 | 297.033 | −5.11 | +5.33 | −27.02 |
//! |  5 | no  | 22.564 | 204.476 | 448.179 | +1.77 | −1.26 | +10.12 |
//! |  8 | yes | 21.872 | 209.951 | 353.205 | −1.35 | +1.38 | −13.22 |
//! |  9 | no  | 22.290 | 206.393 | 419.754 | +0.54 | −0.34 |  +3.13 |
//! | 15 | no  | 22.214 | 206.853 | 411.595 | +0.19 | −0.12 |  +1.13 |
//! | 16 | yes | 22.095 | 207.811 | 387.195 | −0.34 | +0.35 |  −4.87 |
//! | 17 | no  | 22.204 | 206.908 | 410.587 | +0.15 | −0.09 |  +0.88 |
//! | 19 | no  | 22.198 | 206.946 | 409.880 | +0.12 | −0.07 |  +0.71 |
//! | **21** | no | 22.193 | 206.974 | 409.365 | +0.10 | −0.06 | +0.58 |
//! | 31 | no  | 22.181 | 207.040 | 408.104 | +0.05 | −0.03 |  +0.27 |
//! | 32 | yes | 22.152 | 207.275 | 401.207 | −0.09 | +0.09 |  −1.42 |
//! | 63 | no  | 22.173 | 207.082 | 407.280 | +0.01 | −0.01 |  +0.07 |
//! | 64 | yes | 22.166 | 207.140 | 405.489 | −0.02 | +0.02 |  −0.37 |
//!
//! Odd N (disc at a segment centre) converges as ~1/N², from above for modes 1 and 3 (the
//! disc's segment is rigid); even N (disc on a joint, attached to one side) is much worse for
//! mode 3. Default [`segmented::DEFAULT_SEGMENTS`] = 21: worst error 0.58 % (mode 3), close to a
//! 2× margin on the 1 % target; 17 (0.88 %) and 19 (0.71 %) pass with less margin, 15 (1.13 %)
//! fails. The cost of [`modes`] grows as N³, that of a rapier chain as N. The Euler–Bernoulli
//! chain (`BeamTheory::EulerBernoulli`) converges to the Euler–Bernoulli FE alike (N = 21:
//! 22.200 / 207.080 / 410.519 Hz, +0.10 / −0.06 / +0.55 %).
//!
//! Gyroscopic split of the disc-rocking pair (tracked by [`campbell`]), Hz:
//!
//! | speed | FE 16 el. backward | FE 16 el. forward | segmented N = 21 backward | forward |
//! |---|---:|---:|---:|---:|
//! | 0 rpm      | 207.10 | 207.10 | 206.97 | 206.97 |
//! | 1600 rpm   | 199.44 | 214.78 | 199.32 | 214.66 |
//! | 10 000 rpm | 161.54 | 253.53 | 161.49 | 253.55 |
//!
//! Mode 1 hardly moves (10 000 rpm: 22.167 B / 22.175 F in FE) because at a midspan disc it is
//! pure translation; mode 3 splits by only ±0.16 Hz at 10 000 rpm. 1X critical speed of mode 1
//! from the Campbell table (0–3000 rpm in 100 rpm steps): 1330.2 rpm (FE), 1331.5 rpm
//! (segmented N = 21), vs 22.171 × 60 = 1330.3 rpm. The lumped Jeffcott rotor (K0 = 48EI/L³ and
//! the shear's L/(4κGA), m_d + 17/35 m_shaft) gives 22.173 Hz against 22.193 Hz for the
//! segmented model (0.09 %).

pub mod eigen;
pub mod fe_beam;
pub mod segmented;

pub use eigen::{
    campbell, modes, rad_per_s_to_rpm, rpm_to_rad_per_s, CampbellBranch, CampbellTable,
    CriticalSpeed, Mode, Whirl, C64,
};
pub use fe_beam::{FeBeam, FeOptions, NodeDof};
pub use segmented::ShearCompliance;
pub use segmented::{SegmentInertia, Segmented, DEFAULT_SEGMENTS};

use nalgebra::DMatrix;
use std::f64::consts::PI;

/// Result type of this module.
pub type ModalResult<T> = std::result::Result<T, ModalError>;

/// Everything that can go wrong building a rotor model or solving its eigenproblem.
///
/// Each message names the field, the value and the allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModalError {
    /// A physical parameter is outside its allowed range (or not finite).
    #[error("modal field `{field}` = {value} {unit}: allowed {allowed}")]
    OutOfRange {
        /// Dotted name of the field, e.g. `disc.station`.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// SI unit of the field (`m`, `Pa`, `kg`, …; empty if dimensionless).
        unit: &'static str,
        /// Human-readable allowed range, with numbers.
        allowed: String,
    },

    /// A count (elements, segments, modes, speeds) is outside its allowed range.
    #[error("modal field `{field}` = {value}: allowed {allowed}")]
    InvalidCount {
        /// Name of the count, e.g. `segments`.
        field: &'static str,
        /// The offending value.
        value: usize,
        /// Human-readable allowed range.
        allowed: String,
    },

    /// A matrix handed to the eigen solver has the wrong size.
    #[error("modal matrix `{matrix}` has {found} rows/columns: expected {expected}")]
    DimensionMismatch {
        /// Which matrix (`mass`, `gyroscopic`, `stiffness`, `lateral_map.x`, …).
        matrix: &'static str,
        /// Size found.
        found: usize,
        /// Size expected (the number of generalized coordinates).
        expected: usize,
    },

    /// `M` or `K` is not symmetric positive definite (e.g. an unsupported, free rotor).
    #[error(
        "modal matrix `{matrix}` is not symmetric positive definite \
         (allowed: SPD; a free rotor needs bearing stiffness or pinned ends)"
    )]
    NotPositiveDefinite {
        /// Which matrix.
        matrix: &'static str,
    },

    /// The eigen solver did not converge or produced an inconsistent result.
    #[error("modal eigen solver: {reason}")]
    EigenSolver {
        /// What went wrong.
        reason: String,
    },
}

/// A rigid disc mounted on the shaft.
///
/// The disc is treated as a rigid body whose centre lies on the shaft axis at `station`; its
/// inertia tensor about its centre, in shaft axes, is `diag(J_d, J_d, J_p)` (z = shaft axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscSpec {
    /// Axial position of the disc centre, `a` \[m\], measured from the bottom support (z = 0).
    pub station: f64,
    /// Disc mass `m_d` \[kg\].
    pub mass: f64,
    /// Polar moment of inertia about the shaft axis, `J_p` [kg·m²].
    pub polar_inertia: f64,
    /// Diametral (transverse) moment of inertia about a diameter through the centre, `J_d` [kg·m²].
    pub diametral_inertia: f64,
    /// Outer radius `R` \[m\] (informative: the inertias above are what the models use).
    pub radius: f64,
    /// Axial thickness `t` \[m\] (informative).
    pub thickness: f64,
}

impl DiscSpec {
    /// A solid cylindrical disc of radius `R` \[m\], thickness `t` \[m\] and density `ρ` [kg/m³]
    /// centred at `station` \[m\].
    ///
    /// `m = ρ π R² t` (the bore through which the shaft passes is *not* subtracted: the shaft's
    /// own mass over the disc's 35 mm is then counted twice, +0.0216 kg ≈ 1.8 % of the bench
    /// disc, which is within the rounding of the quoted 1.21 kg), `J_p = m R²/2`,
    /// `J_d = m (3R² + t²)/12`.
    pub fn solid(station: f64, radius: f64, thickness: f64, density: f64) -> Self {
        Self::bored(station, radius, 0.0, thickness, density)
    }

    /// A cylindrical disc of outer radius `R` \[m\] with a bore of radius `r_b` \[m\] (< R),
    /// thickness `t` \[m\] and density `ρ` [kg/m³] centred at `station` \[m\]: the annulus
    /// `m = ρ π (R² − r_b²) t`, `J_p = m (R² + r_b²)/2`, `J_d = m (3(R² + r_b²) + t²)/12`.
    pub fn bored(
        station: f64,
        radius: f64,
        bore_radius: f64,
        thickness: f64,
        density: f64,
    ) -> Self {
        let (r2, b2) = (radius * radius, bore_radius * bore_radius);
        let mass = density * PI * (r2 - b2) * thickness;
        Self {
            station,
            mass,
            polar_inertia: 0.5 * mass * (r2 + b2),
            diametral_inertia: mass * (3.0 * (r2 + b2) + thickness * thickness) / 12.0,
            radius,
            thickness,
        }
    }
}

/// The shaft, its disc and its end supports (SI units throughout).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShaftSpec {
    /// Length between the two supports, `L` \[m\]; the bottom support is at z = 0, the top
    /// (motor coupling) at z = L.
    pub length: f64,
    /// Shaft diameter `d` \[m\] (solid circular section).
    pub diameter: f64,
    /// Young's modulus `E` \[Pa\].
    pub youngs_modulus: f64,
    /// Shear modulus `G` \[Pa\]: the sections' shear stiffness κGA where `beam` is
    /// [`BeamTheory::Timoshenko`].
    pub shear_modulus: f64,
    /// Whether the sections shear (Timoshenko) or not (Euler–Bernoulli), in the FE model and
    /// the chain alike.
    pub beam: BeamTheory,
    /// Density `ρ` [kg/m³] of the shaft.
    pub density: f64,
    /// The rigid disc.
    pub disc: DiscSpec,
    /// The bearing at the bottom (z = 0) and at the top (z = L); `None` = exactly pinned
    /// (lateral displacement constrained to zero, rotation free).
    pub bearings: [Option<Bearing>; 2],
}

/// Cowper's shear coefficient κ = 6(1 + ν)/(7 + 6ν) of a solid circular section \[-\], with
/// ν = E/(2G) − 1 from Young's modulus `e` and the shear modulus `g` \[Pa\] (0.886 for steel).
pub fn cowper_shear_coefficient(e: f64, g: f64) -> f64 {
    let nu = e / (2.0 * g) - 1.0;
    6.0 * (1.0 + nu) / (7.0 + 6.0 * nu)
}

/// The beam theory of the shaft's sections.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BeamTheory {
    /// Sections shear: w′ = ψ + V/(κGA), κ Cowper's coefficient of the solid circle
    /// ([`ShaftSpec::shear_coefficient`]). The default: the sound model.
    #[default]
    Timoshenko,
    /// Sections stay normal to the centreline (w′ = ψ): infinite shear stiffness.
    EulerBernoulli,
}

/// A bearing's lateral springs and dampers on the shaft's end node, along the fixed axes x and
/// y (rotation free: a bearing carries no moment).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bearing {
    /// k_xx [N/m].
    pub kxx: f64,
    /// k_yy [N/m].
    pub kyy: f64,
    /// c_xx [N·s/m].
    pub cxx: f64,
    /// c_yy [N·s/m].
    pub cyy: f64,
}

impl Bearing {
    /// The same stiffness `k` [N/m] in x and y, no damping.
    pub fn isotropic(k: f64) -> Self {
        Bearing {
            kxx: k,
            kyy: k,
            cxx: 0.0,
            cyy: 0.0,
        }
    }

    /// [k_xx, k_yy] [N/m].
    pub fn axes(&self) -> [f64; 2] {
        [self.kxx, self.kyy]
    }

    /// [c_xx, c_yy] [N·s/m].
    pub fn damping_axes(&self) -> [f64; 2] {
        [self.cxx, self.cyy]
    }
}

impl ShaftSpec {
    /// The bench rig: steel shaft L = 0.560 m, d = 10 mm, E = 200 GPa, G = 76.9 GPa,
    /// ρ = 7850 kg/m³, exactly pinned at both ends, steel disc R = 37.5 mm, t = 35 mm at
    /// a = 0.280 m (m_d = 1.2138 kg, J_p = 8.535e-4 kg·m², J_d = 5.506e-4 kg·m²).
    pub fn bench_rig() -> Self {
        let density = 7850.0;
        Self {
            length: 0.560,
            diameter: 0.010,
            youngs_modulus: 200.0e9,
            shear_modulus: 76.9e9,
            density,
            disc: DiscSpec::solid(0.280, 0.0375, 0.035, density),
            bearings: [None, None],
            beam: BeamTheory::Timoshenko,
        }
    }

    /// The same shaft under the beam theory `beam`.
    pub fn with_beam(self, beam: BeamTheory) -> Self {
        Self { beam, ..self }
    }

    /// The sections' shear stiffness κGA \[N\]; infinite for [`BeamTheory::EulerBernoulli`].
    pub fn shear_stiffness(&self) -> f64 {
        match self.beam {
            BeamTheory::Timoshenko => self.shear_coefficient() * self.shear_modulus * self.area(),
            BeamTheory::EulerBernoulli => f64::INFINITY,
        }
    }

    /// Cross-section area `A = π d²/4` \[m²\].
    pub fn area(&self) -> f64 {
        0.25 * PI * self.diameter * self.diameter
    }

    /// Second moment of area `I = π d⁴/64` \[m⁴\] (about a diameter).
    pub fn second_moment(&self) -> f64 {
        PI * self.diameter.powi(4) / 64.0
    }

    /// Bending stiffness `EI` [N·m²].
    pub fn bending_stiffness(&self) -> f64 {
        self.youngs_modulus * self.second_moment()
    }

    /// Poisson's ratio of the shaft's material, ν = E/(2G) − 1 \[-\] (isotropic).
    pub fn poisson_ratio(&self) -> f64 {
        self.youngs_modulus / (2.0 * self.shear_modulus) - 1.0
    }

    /// Shear coefficient κ of the solid circular section, Cowper's 6(1 + ν)/(7 + 6ν) \[-\]
    /// (0.886 for steel).
    pub fn shear_coefficient(&self) -> f64 {
        cowper_shear_coefficient(self.youngs_modulus, self.shear_modulus)
    }

    /// Mass per unit length `ρA` [kg/m].
    pub fn mass_per_length(&self) -> f64 {
        self.density * self.area()
    }

    /// Shaft mass `ρ A L` \[kg\] (disc excluded).
    pub fn shaft_mass(&self) -> f64 {
        self.mass_per_length() * self.length
    }

    /// Checks every field; the error names the field, its value and the allowed range.
    pub fn validate(&self) -> ModalResult<()> {
        positive("length", self.length, "m")?;
        positive("diameter", self.diameter, "m")?;
        positive("youngs_modulus", self.youngs_modulus, "Pa")?;
        positive("shear_modulus", self.shear_modulus, "Pa")?;
        positive("density", self.density, "kg/m^3")?;
        let d = &self.disc;
        if !d.station.is_finite() || d.station < 0.0 || d.station > self.length {
            return Err(ModalError::OutOfRange {
                field: "disc.station",
                value: d.station,
                unit: "m",
                allowed: format!("0 <= station <= length = {} m", self.length),
            });
        }
        non_negative("disc.mass", d.mass, "kg")?;
        non_negative("disc.polar_inertia", d.polar_inertia, "kg m^2")?;
        non_negative("disc.diametral_inertia", d.diametral_inertia, "kg m^2")?;
        non_negative("disc.radius", d.radius, "m")?;
        non_negative("disc.thickness", d.thickness, "m")?;
        let fields = [
            ["bearings[0].kxx", "bearings[0].kyy"],
            ["bearings[1].kxx", "bearings[1].kyy"],
        ];
        let dampers = [
            ["bearings[0].cxx", "bearings[0].cyy"],
            ["bearings[1].cxx", "bearings[1].cyy"],
        ];
        for ((bearing, names), dampers) in self.bearings.iter().zip(fields).zip(dampers) {
            if let Some(b) = bearing {
                for (k, field) in b.axes().into_iter().zip(names) {
                    positive(field, k, "N/m")?;
                }
                for (c, field) in b.damping_axes().into_iter().zip(dampers) {
                    non_negative(field, c, "N s/m")?;
                }
            }
        }
        Ok(())
    }
}

/// The three matrices of `M q̈ + Ω G q̇ + K q = 0` in a model's generalized coordinates `q`.
#[derive(Debug, Clone, PartialEq)]
pub struct RotorMatrices {
    /// Mass matrix `M` (symmetric positive definite) [kg, kg·m, kg·m² by DOF type].
    pub mass: DMatrix<f64>,
    /// Gyroscopic matrix `G` per unit spin speed (skew-symmetric) [kg·m²]; the equations use
    /// `Ω G` with `Ω` [rad/s] the spin about +z.
    pub gyroscopic: DMatrix<f64>,
    /// Stiffness matrix `K` (symmetric positive definite once supported) [N/m, N, N·m].
    pub stiffness: DMatrix<f64>,
    /// Damping matrix `C` (symmetric positive semi-definite; the bearings' dampers) [N·s/m];
    /// the equations become `M q̈ + (C + Ω G) q̇ + K q = 0`. All zero: the conservative rotor.
    pub damping: DMatrix<f64>,
}

/// Linear maps from the generalized coordinates `q` to the lateral displacement of the shaft
/// axis at a set of stations: `x(z_k) = (X q)_k`, `y(z_k) = (Y q)_k`.
#[derive(Debug, Clone, PartialEq)]
pub struct LateralMap {
    /// Station positions `z_k` \[m\], ascending, from 0 to L.
    pub z: Vec<f64>,
    /// `X` (stations × DOFs): x displacement \[m\] per unit of each coordinate.
    pub x: DMatrix<f64>,
    /// `Y` (stations × DOFs): y displacement \[m\] per unit of each coordinate.
    pub y: DMatrix<f64>,
    /// Index into `z` of the disc centre.
    pub disc: usize,
}

/// A linear (linearised about the straight, spinning shaft) rotor model.
pub trait LinearRotor {
    /// `M`, `G` (per unit spin) and `K`.
    fn matrices(&self) -> &RotorMatrices;
    /// The lateral displacement maps along the shaft (used for whirl sense and mode shapes).
    fn lateral_map(&self) -> &LateralMap;
    /// Number of generalized coordinates `n`.
    fn dof_count(&self) -> usize {
        self.matrices().mass.nrows()
    }
}

// ---------------------------------------------------------------------------------------------
// Helpers shared by the two models (crate-private to `modal`).

fn positive(field: &'static str, value: f64, unit: &'static str) -> ModalResult<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ModalError::OutOfRange {
            field,
            value,
            unit,
            allowed: "finite and > 0".to_string(),
        })
    }
}

fn non_negative(field: &'static str, value: f64, unit: &'static str) -> ModalResult<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ModalError::OutOfRange {
            field,
            value,
            unit,
            allowed: "finite and >= 0".to_string(),
        })
    }
}

/// A sparse row vector: `(index, coefficient)` pairs.
type SparseRow = [(usize, f64)];

/// `mat += coef · a bᵀ`.
fn add_outer(mat: &mut DMatrix<f64>, a: &SparseRow, b: &SparseRow, coef: f64) {
    for &(i, ai) in a {
        for &(j, bj) in b {
            mat[(i, j)] += coef * ai * bj;
        }
    }
}

/// `G += J (r_α r_βᵀ − r_β r_αᵀ)`: the gyroscopic term of a body of polar inertia `J` whose
/// tilt about x is `α = r_α·q` and about y is `β = r_β·q`.
fn add_gyroscopic(g: &mut DMatrix<f64>, r_alpha: &SparseRow, r_beta: &SparseRow, j: f64) {
    add_outer(g, r_alpha, r_beta, j);
    add_outer(g, r_beta, r_alpha, -j);
}

/// Keeps the rows and columns listed in `keep` (in that order).
fn select_square(mat: &DMatrix<f64>, keep: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(keep.len(), keep.len(), |i, j| mat[(keep[i], keep[j])])
}

/// Keeps the columns listed in `keep` (in that order).
fn select_columns(mat: &DMatrix<f64>, keep: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(mat.nrows(), keep.len(), |i, j| mat[(i, keep[j])])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bench_rig_disc_properties() {
        let s = ShaftSpec::bench_rig();
        assert!((s.disc.mass - 1.2138).abs() < 1e-3, "{}", s.disc.mass);
        assert!((s.disc.polar_inertia - 8.535e-4).abs() < 1e-6);
        assert!((s.disc.diametral_inertia - 5.506e-4).abs() < 1e-6);
        assert!((s.bending_stiffness() - 98.17).abs() < 0.01);
        assert!((s.shaft_mass() - 0.3453).abs() < 1e-3);
        s.validate().unwrap();
    }

    #[test]
    fn bad_spec_fields_are_named() {
        let mut s = ShaftSpec::bench_rig();
        s.length = -0.5;
        match s.validate() {
            Err(ModalError::OutOfRange { field, value, .. }) => {
                assert_eq!(field, "length");
                assert_eq!(value, -0.5);
            }
            other => panic!("{other:?}"),
        }
        let mut s = ShaftSpec::bench_rig();
        s.disc.station = 0.7;
        let e = s.validate().unwrap_err();
        assert!(matches!(
            e,
            ModalError::OutOfRange {
                field: "disc.station",
                ..
            }
        ));
        assert!(e.to_string().contains("0.56"), "{e}");
        let mut s = ShaftSpec::bench_rig();
        s.bearings = [
            None,
            Some(Bearing {
                kyy: 0.0,
                ..Bearing::isotropic(1e8)
            }),
        ];
        assert!(matches!(
            s.validate(),
            Err(ModalError::OutOfRange {
                field: "bearings[1].kyy",
                ..
            })
        ));
        let mut s = ShaftSpec::bench_rig();
        s.disc.mass = f64::NAN;
        assert!(matches!(
            s.validate(),
            Err(ModalError::OutOfRange {
                field: "disc.mass",
                ..
            })
        ));
    }
}

#[cfg(test)]
mod damped_tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
    use super::*;

    /// The bench's rotor made rigid (E and G × 1e6) on two equal damped bearings, disc at
    /// midspan: the cylindrical mode is m ẍ + 2c ẋ + 2k x = 0, unaffected by the spin; the
    /// conical one, in θ = θ_x + iθ_y, J θ̈ + (c_r ∓ iΩJ_p) θ̇ + k_r θ = 0 with k_r = 2k(L/2)²,
    /// c_r = 2c(L/2)², J and J_p the rigid rotor's diametral and polar inertia about its centre
    /// (disc, plus the shaft's ρAL³/12 + ρAL r²/4 and ρAL r²/2). Each root λ = −ζω_n + iω.
    #[test]
    fn a_rigid_rotor_on_damped_bearings_has_the_closed_form_roots() {
        let mut spec = ShaftSpec::bench_rig();
        spec.youngs_modulus *= 1e6;
        spec.shear_modulus *= 1e6;
        let (k, c) = (1e5, 40.0);
        spec.bearings = [Some(Bearing {
            kxx: k,
            kyy: k,
            cxx: c,
            cyy: c,
        }); 2];
        let (l, r) = (spec.length, 0.5 * spec.diameter);
        let m_shaft = spec.shaft_mass();
        let m = spec.disc.mass + m_shaft;
        let j = spec.disc.diametral_inertia + m_shaft * (l * l / 12.0 + r * r / 4.0);
        let jp = spec.disc.polar_inertia + m_shaft * r * r / 2.0;
        let (kr, cr) = (2.0 * k * (l / 2.0).powi(2), 2.0 * c * (l / 2.0).powi(2));
        // Roots of a λ² + b λ + k = 0 (complex b), the one with Im λ > 0 for each sign.
        let roots = |a: f64, b: C64, k: f64| -> Vec<C64> {
            let d = (b * b - C64::new(4.0 * a * k, 0.0)).sqrt();
            [(-b + d) / (2.0 * a), (-b - d) / (2.0 * a)]
                .into_iter()
                .filter(|z| z.im > 0.0)
                .collect()
        };
        for spin in [0.0, 1000.0] {
            let mut expected = roots(m, C64::new(2.0 * c, 0.0), 2.0 * k);
            for sign in [1.0, -1.0] {
                expected.extend(roots(j, C64::new(cr, -sign * spin * jp), kr));
            }
            let translation = expected[0];
            expected.sort_by(|p, q| p.im.total_cmp(&q.im));
            let fe = FeBeam::new(&spec, 16).unwrap();
            let chain = Segmented::new(&spec, 9).unwrap();
            let rotors: [(&str, &dyn LinearRotor); 2] = [("FE", &fe), ("chain", &chain)];
            for (name, rotor) in rotors {
                let got = modes(rotor, spin).unwrap();
                // The translation is a pair (x and y); the conical modes one each (forward and
                // backward), a pair at rest.
                let mut want = expected.clone();
                want.push(translation);
                want.sort_by(|p, q| p.im.total_cmp(&q.im));
                for (mode, lambda) in got.iter().zip(&want) {
                    let zeta = -lambda.re / lambda.norm();
                    let err_w = (mode.omega / lambda.im - 1.0).abs();
                    let err_z = (mode.damping_ratio / zeta - 1.0).abs();
                    println!(
                        "{name} at {spin} rad/s: {:.4} Hz ζ {:.5}, closed form {:.4} Hz ζ {:.5}: \
                         {err_w:.1e} / {err_z:.1e}",
                        mode.frequency_hz,
                        mode.damping_ratio,
                        lambda.im / std::f64::consts::TAU,
                        zeta
                    );
                    // Measured: 3.1e-6 (frequency) and 9.3e-6 (ζ) at most, the shaft's residual
                    // flexibility (its 48EI/L³ is 1.3e5 times the bearings' 2k).
                    assert!(err_w < 3e-5 && err_z < 9e-5, "{name} {spin}");
                }
            }
        }
    }
}
