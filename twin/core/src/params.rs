//! The rig's parameters as a scenario writes them: plain data in SI units, one table per part.
//!
//! A preset (`presets.rs`) fills every field; a scenario overrides any of them; `RigModel::new`
//! validates the result. Symbols are the paper's (Table 1, eq 1–15).

use serde::{Deserialize, Serialize};

/// All physical parameters of the rig.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigParams {
    pub shaft: ShaftParams,
    pub disc: DiscParams,
    pub imbalance: ImbalanceParams,
    pub motor: MotorParams,
    pub damping: DampingParams,
    pub axial_load: AxialLoadParams,
    pub casing: CasingParams,
    pub rub_screw: RubScrewParams,
    pub tank: TankParams,
    pub rock: RockParams,
    pub bit: BitParams,
    pub fluid: FluidParams,
    pub environment: EnvironmentParams,
    /// A hammer tap (modal testing): a half-sine lateral force pulse at a station; none by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hammer: Option<HammerParams>,
}

/// The shaft and its lumped (5-DOF) elasticity.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShaftParams {
    /// L: length between the bottom support (z = 0) and the motor coupling at the top \[m\].
    pub length: f64,
    /// D: diameter \[m\].
    pub diameter: f64,
    /// K0: lateral stiffness at the disc station with no axial load [N/m] (eq 3).
    pub lateral_stiffness: f64,
    /// K_ZZ: axial stiffness at the disc station [N/m] (eq 2; the paper sets it to K0, eq 3).
    pub axial_stiffness: f64,
    /// K_T (K_ψψ): torsional stiffness between the motor and the disc [N m/rad] (eq 2).
    pub torsional_stiffness: f64,
    /// E: Young's modulus of the shaft \[Pa\] (the flexible shaft's modal analysis, `rig modes`).
    pub youngs_modulus: f64,
    /// G: shear modulus of the shaft \[Pa\].
    pub shear_modulus: f64,
    /// ρ: density of the shaft [kg/m³].
    pub density: f64,
    /// k_b: lateral stiffness of the bottom bearing [N/m]: a force element of the segmented
    /// shaft (the top end is pinned to the motor by a joint), and in series with the shaft in the
    /// derived K0 (`derived`: 1.3e-4 of the bench's at the default). The default 5e7 N/m is pinned for
    /// the bench (1e7 N/m at both ends of the linear chain lowers the first three frequencies by
    /// 0.07 / 0.28 / 0.68 %, 1e8 N/m by 0.007 / 0.03 / 0.07 %), and its mode stays below the
    /// chain's highest, which sets the step.
    #[serde(default = "default_bearing_stiffness")]
    pub bearing_stiffness: f64,
    /// k_c: axial stiffness of the motor coupling, in series with the shaft's upper span in the
    /// derived K_ZZ [N/m] (default 1e6: the bench's small helical-beam coupling, not measured).
    #[serde(default = "default_coupling_axial_stiffness")]
    pub coupling_axial_stiffness: f64,
    /// c_b: lateral damping of the bottom bearing of the segmented shaft [N s/m]. Default 0.
    #[serde(default)]
    pub bearing_damping: f64,
    /// k_b,yy: the bottom bearing's stiffness along y where it differs from x [N/m]; then
    /// `bearing_stiffness` is k_b,xx. Absent (the default): isotropic.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bearing_stiffness_y: Option<f64>,
    /// c_b,yy: the bottom bearing's damping along y where it differs from x [N s/m]; then
    /// `bearing_damping` is c_b,xx. Absent (the default): isotropic.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bearing_damping_y: Option<f64>,
    /// k_t: lateral stiffness of a bearing at the top (z = L, the motor coupling) [N/m], k_t,xx
    /// where `top_bearing_stiffness_y` is set. Absent (the default): the top is pinned exactly.
    /// In series with the shaft in the derived K0, in the modal models, and the segmented
    /// shaft's top joint's lateral spring (implicit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub top_bearing_stiffness: Option<f64>,
    /// k_t,yy: the top bearing's stiffness along y where it differs from x [N/m].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub top_bearing_stiffness_y: Option<f64>,
    /// c_t: the top bearing's lateral damping [N s/m], c_t,xx where `top_bearing_damping_y` is
    /// set (segmented shaft). Absent: 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub top_bearing_damping: Option<f64>,
    /// c_t,yy: the top bearing's damping along y where it differs from x [N s/m].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub top_bearing_damping_y: Option<f64>,
    /// β: the segmented shaft's material (internal, stiffness-proportional) damping \[s\]: each
    /// bending joint damps its relative rotation rate with β EI/ℓ, a damping ratio βω/2 in a mode
    /// of ω. The default 1e-6 s gives the bench's first three modes 7e-5 / 6e-4 / 1.3e-3 (steel's
    /// loss factor is 1e-4 to 1e-3) and the chain's unresolved top mode (1.1e5 rad/s) 0.06, so
    /// that what a sharp blow puts into it dies away.
    #[serde(default = "default_material_damping")]
    pub material_damping: f64,
    /// The sections' beam theory, in the modal models and the segmented shaft:
    /// `"timoshenko"` (the default: sections shear, κGA with Cowper's κ) or
    /// `"euler_bernoulli"`.
    #[serde(default)]
    pub beam: BeamTheory,
}

/// The shaft sections' beam theory (`shaft.beam`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BeamTheory {
    /// Sections shear (w′ = ψ + V/(κGA)): the default.
    #[default]
    Timoshenko,
    /// Sections stay normal to the centreline.
    EulerBernoulli,
}

impl BeamTheory {
    /// The modal crate's name for it.
    pub fn modal(self) -> twin_modal::BeamTheory {
        match self {
            BeamTheory::Timoshenko => twin_modal::BeamTheory::Timoshenko,
            BeamTheory::EulerBernoulli => twin_modal::BeamTheory::EulerBernoulli,
        }
    }
}

/// A bearing's lateral springs and dampers along the fixed axes x and y (no moment).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BearingAxes {
    /// [k_xx, k_yy] [N/m].
    pub stiffness: [f64; 2],
    /// [c_xx, c_yy] [N s/m].
    pub damping: [f64; 2],
}

impl BearingAxes {
    /// The compliance along x and y averaged, as one isotropic stiffness [N/m]: what the
    /// isotropic lumped shaft takes (its K0 in series with the bearing).
    pub fn mean_stiffness(&self) -> f64 {
        let [x, y] = self.stiffness;
        if x == y {
            return x;
        }
        2.0 / (1.0 / x + 1.0 / y)
    }

    /// Whether x and y differ.
    pub fn is_anisotropic(&self) -> bool {
        self.stiffness[0] != self.stiffness[1] || self.damping[0] != self.damping[1]
    }
}

impl ShaftParams {
    /// The bottom bearing (z = 0): `bearing_stiffness`, `bearing_damping` and their `_y`.
    pub fn bottom_bearing(&self) -> BearingAxes {
        BearingAxes {
            stiffness: [
                self.bearing_stiffness,
                self.bearing_stiffness_y.unwrap_or(self.bearing_stiffness),
            ],
            damping: [
                self.bearing_damping,
                self.bearing_damping_y.unwrap_or(self.bearing_damping),
            ],
        }
    }

    /// The top bearing (z = L), `None` when the top is pinned exactly (no
    /// `top_bearing_stiffness`).
    pub fn top_bearing(&self) -> Option<BearingAxes> {
        self.top_bearing_stiffness.map(|k| {
            let c = self.top_bearing_damping.unwrap_or(0.0);
            BearingAxes {
                stiffness: [k, self.top_bearing_stiffness_y.unwrap_or(k)],
                damping: [c, self.top_bearing_damping_y.unwrap_or(c)],
            }
        })
    }
}

/// k_c of the bench's coupling [N/m] (`presets::BENCH_COUPLING_AXIAL_STIFFNESS`).
pub const DEFAULT_COUPLING_AXIAL_STIFFNESS: f64 = 1.0e6;

fn default_coupling_axial_stiffness() -> f64 {
    DEFAULT_COUPLING_AXIAL_STIFFNESS
}

fn default_material_damping() -> f64 {
    1.0e-6
}

/// k_b of a pinned bottom bearing [N/m].
pub const DEFAULT_BEARING_STIFFNESS: f64 = 5.0e7;

fn default_bearing_stiffness() -> f64 {
    DEFAULT_BEARING_STIFFNESS
}

/// The disc (the lumped moving mass of the 5-DOF model).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiscParams {
    /// M: lumped moving mass at the disc station, disc plus the shaft's participating mass \[kg\] (eq 1).
    pub mass: f64,
    /// J_D: polar moment of inertia of the disc about the shaft axis [kg m²] (eq 1).
    pub polar_inertia: f64,
    /// R_d: outer radius of the disc \[m\].
    pub radius: f64,
    /// Thickness of the disc along the shaft \[m\].
    pub thickness: f64,
    /// Height of the disc's mid-plane above the bottom support \[m\].
    pub height: f64,
    /// ρ: density of the disc [kg/m³] (its true mass ρπ(R² − r_b²)t and inertia in the modal
    /// analysis and the derived lumped quantities).
    pub density: f64,
    /// d_b = 2r_b: diameter of the disc's bore, through which the shaft passes \[m\] (0, the
    /// default: a solid disc, whose mass over the shaft's own counts the shaft there twice).
    #[serde(default)]
    pub bore_diameter: f64,
}

/// The imbalance m_u at e, fixed in the disc.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImbalanceParams {
    /// m_u: imbalance mass \[kg\] (eq 1).
    pub mass: f64,
    /// |e|: radius of the imbalance mass from the shaft axis \[m\] (eq 1).
    pub radius: f64,
    /// Direction of e in the disc frame, from the disc's x axis \[rad\]: e = |e|(cos, sin).
    pub angle: f64,
}

/// The top drive.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorParams {
    /// J_M: moment of inertia of the top rotary system about the shaft axis [kg m²] (eq 1).
    pub inertia: f64,
}

/// Viscous damping (eq 5). Ratios are the physical default; coefficients, when given, win.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingParams {
    /// ξ_l: lateral damping ratio \[-\]; C_XX = C_YY = 2ξ_l √(K0 (M + m_u)).
    pub lateral_ratio: f64,
    /// Axial damping ratio \[-\]; C_ZZ = 2ξ √(K_ZZ (M + m_u)).
    pub axial_ratio: f64,
    /// ξ_T: torsional damping ratio \[-\] of the two-inertia torsion mode; C_T = 2ξ_T √(K_T J_eff).
    pub torsional_ratio: f64,
    /// C_0: lateral damping coefficient [N s/m]; overrides `lateral_ratio` when set
    /// (Table 1 prints 100.44 kg/s, which is ξ_l √(K0 m), half of 2ξ_l √(K0 m)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lateral_coefficient: Option<f64>,
    /// C_T: torsional damping coefficient [N m s/rad]; overrides `torsional_ratio` when set
    /// (Table 1 prints 90, a damping ratio near 10 with its own inertias and K_T).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torsional_coefficient: Option<f64>,
}

/// How the axial load changes the springs (eq 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AxialStiffnessModel {
    /// Physical default: compression softens the lateral springs only, K_XX = K_YY = K0 − Pπ²/(2L);
    /// the axial spring keeps K_ZZ.
    Lateral,
    /// The paper's eq 3 as printed: K_XX = K_YY = K_ZZ = K0 − Pπ²/(2L) (the axial spring softens too).
    Paper,
}

/// The axial compressive load P(t) of eq 4: P(t) = P0 + Pf sin(n θ(t)), θ the motor angle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxialLoadParams {
    /// P0: mean compressive load \[N\] (Table 1: static weight component).
    pub mean: f64,
    /// Pf: amplitude of the fluctuating load \[N\] (Table 1: axial force magnitude).
    pub amplitude: f64,
    /// n: bit factor, Ω_f = nΩ \[-\] (eq 4); the phase is n times the motor angle.
    pub bit_factor: f64,
    /// Which springs the load softens (eq 3).
    pub stiffness_model: AxialStiffnessModel,
    /// Whether the softening carries eq 41's torque term.
    #[serde(default)]
    pub torque_term: TorqueTerm,
}

/// The torque term of eq 41's ΔP.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TorqueTerm {
    /// Physical default: the springs soften by ΔP = Pπ²/(2L) (eq 3).
    #[default]
    None,
    /// After eq 41: ΔP = Pπ²/(2L) − F_ψ π³/(2L²). The paper calls F_ψ "the fluctuating axial force",
    /// which makes the term N/m²; the twin reads F_ψ as the torque the shaft transmits, K_T ψ [N m],
    /// the only reading under which ΔP is a stiffness [N/m]. A twisted shaft then stiffens, which is
    /// the opposite of the known torque–buckling interaction; it is kept for reproduction only.
    Paper,
}

/// How friction splits at a contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionModel {
    /// Physical default: one Coulomb force μF_N opposing the sliding velocity in the contact's
    /// tangent plane (circumferential and axial together).
    Coulomb,
    /// The paper's eq 9 as printed: μF_N against the circumferential sliding and another μF_N
    /// against the axial sliding (up to √2 μF_N in all).
    Paper,
}

/// The contact law of one pair (eq 6–11).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactParams {
    /// K_s: contact stiffness along the normal [N/m] (eq 6).
    pub stiffness: f64,
    /// μ: Coulomb friction coefficient \[-\] (eq 6).
    pub friction: f64,
    /// Contact damping along the normal [N s/m] (off in the paper's model).
    pub damping: f64,
    /// Sliding speed below which friction is smoothed, F = μF_N v/√(v² + v_s²) [m/s].
    pub slip_velocity: f64,
    /// How friction splits between the circumferential and axial directions.
    pub friction_model: FrictionModel,
}

/// The casing bore around the disc.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CasingParams {
    /// δ: radial clearance between the disc rim and the bore at rest \[m\] (eq 6).
    pub clearance: f64,
    /// δ_ax: preload, the reduction of the clearance (eq 9–11): contact when Δ > δ − δ_ax \[m\].
    pub preload: f64,
    /// Axial length of the casing ring, centred on the disc \[m\].
    pub length: f64,
    /// The contact law.
    pub contact: ContactParams,
}

/// The rub screw that touches the shaft.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RubScrewParams {
    /// Height of the screw axis above the bottom support \[m\] (Section 4.1: 240 mm).
    pub height: f64,
    /// Radial clearance between the screw tip and the shaft surface at rest \[m\]. Negative when the
    /// screw is turned in past the shaft's undeflected surface: then the shaft is pressed at rest,
    /// and `preload` must cover the overlap.
    pub clearance: f64,
    /// δ_ax of the screw's contact \[m\], as the casing's (eq 10 applied at the screw): contact when
    /// the gap falls below δ_ax. A screw turned in (clearance < 0) needs δ_ax ≥ −clearance: the
    /// drawn shapes may overlap at rest by at most the preload. Default 0.
    #[serde(default)]
    pub preload: f64,
    /// Direction of the screw from the shaft axis in the world x–y plane \[rad\].
    pub angle: f64,
    /// The contact law.
    pub contact: ContactParams,
}

/// Shape of the water tank.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TankShape {
    /// Upright cylinder (the paper's model, eq 17–37); `width` is its radius W.
    Cylindrical,
    /// Rectangular box (the bench's 84.5 × 25 × 25 cm container).
    Rectangular,
}

/// The tank the rig turns in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TankParams {
    /// Tank shape.
    pub shape: TankShape,
    /// Cylindrical: radius W; rectangular: length along world x \[m\].
    pub width: f64,
    /// Rectangular: length along world y \[m\]; ignored for a cylinder.
    pub breadth: f64,
    /// Inner height of the tank \[m\].
    pub height: f64,
    /// Height of the tank floor above (negative: below) the bottom support \[m\].
    pub floor: f64,
}

/// The rock sample under the bit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RockParams {
    /// Side of the square sample \[m\].
    pub side: f64,
    /// Height of the sample \[m\].
    pub height: f64,
    /// Gap between the bit (the shaft's bottom end) and the rock's top face at rest \[m\].
    pub gap: f64,
}

/// Where the weight on bit W comes from (eq 12).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WeightModel {
    /// No bit–rock interaction: the bit is always off bottom (eq 15's first case).
    None,
    /// Physical default: the rock pushes on the bit with W = k_f p + c_f ṗ while the bit penetrates
    /// the rock's top by p > 0 (parry contact of the bit's rounded end with the rock sample); the bit
    /// is on bottom exactly while W > 0. W acts on the rig along +z as well as in eq 12.
    Rock,
    /// The paper's eq 12: W = W0 + W1(t), W1 = k_f χ0 (1 − sin 2π f_b t), the bit always on bottom;
    /// W enters only the bit torque (the paper's axial excitation is P(t) of eq 4).
    Paper,
}

/// The bit–rock interaction (eq 12, 15).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BitParams {
    /// Where the weight on bit comes from.
    pub weight_model: WeightModel,
    /// R_Rb: bit radius, the lever arm of the bit–rock friction \[m\] (eq 12, 14).
    pub radius: f64,
    /// η_sb: static bit–rock friction coefficient, eq 12 at zero bit speed \[-\].
    pub static_friction: f64,
    /// η_cb: kinetic bit–rock friction coefficient, eq 12 at high bit speed \[-\].
    pub kinetic_friction: f64,
    /// λ: decay of the friction from η_sb to η_cb with the bit speed [s/rad] (eq 12: 0.9).
    pub decay: f64,
    /// ξ_b: viscous damping torque coefficient at the bit [N m s/rad] (eq 12).
    pub damping: f64,
    /// k_f: the rock's contact stiffness [N/m] (eq 12: W1 = k_f χ0 (…); `rock`: W = k_f p).
    pub rock_stiffness: f64,
    /// c_f: the rock contact's normal damping [N s/m] (`rock` model only).
    pub rock_damping: f64,
    /// W0: mean weight on bit \[N\] (`paper` model, eq 12).
    pub weight: f64,
    /// χ0: depth of cut per turn \[m\] (`paper` model, eq 12).
    pub cut_depth: f64,
    /// f_b: frequency of the weight-on-bit fluctuation \[Hz\] (`paper` model, eq 12).
    pub cut_frequency: f64,
    /// The bit sticks when its speed is below this and the static friction can hold it [rad/s]:
    /// the stick phase's largest creep speed (the stick itself is exact, see `forces::bit_rock`).
    pub stick_speed: f64,
}

/// The medium the rig turns in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Medium {
    /// Air: no fluid forces.
    Air,
    /// The tank is filled with liquid up to `fluid.level`.
    Water,
}

/// How the liquid acts on the rig (Section 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FluidModel {
    /// None, even in water.
    None,
    /// The paper's eq 39–40: M_fl = m_f X0 {1/W + 2/(ξ11² − 1) Ω²/(ω11² − Ω²) tanh(ξ11 h/W)/(ξ11 h)}
    /// on the lateral DOFs, from the excitation amplitude X0 and frequency Ω (cylindrical tank).
    Paper,
    /// Physical default: strip theory over the wetted shaft and disc, each strip a cylinder of
    /// radius R in a rigid cylinder of radius W (Fritz 1972): ρπR²(W² + R²)/(W² − R²) per metre,
    /// weighted by the lateral shape squared.
    Confined,
    /// Strip theory in unbounded fluid: ρπR² per metre.
    Unbounded,
    /// Eq 28 in the time domain: N sloshing modes of a cylindrical tank as oscillators driven by
    /// the disc's lateral motion, with the tank's rigid liquid fraction as added mass (the paper's
    /// framing: the tank's liquid is excited as if the tank moved with the shaft).
    Sloshing,
}

/// The liquid in the tank.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidParams {
    /// Medium: `air` (no fluid forces) or `water`.
    pub medium: Medium,
    /// Fluid model in water.
    pub model: FluidModel,
    /// ρ: liquid density [kg/m³] (Table 1: 1004).
    pub density: f64,
    /// Height of the free surface above the bottom support \[m\]; the depth is h = level − tank.floor.
    pub level: f64,
    /// N: number of sloshing modes (`sloshing` model) \[-\].
    pub modes: usize,
    /// X0: excitation amplitude of eq 39 \[m\] (`paper` model; Table 1: X0/W = 0.166).
    pub excitation_amplitude: f64,
    /// Ω: excitation frequency of eq 39 [rad/s] (`paper` model; Table 1: 4.8522).
    pub excitation_frequency: f64,
    /// Half-width of the band around ω11 where eq 39 is refused, relative to ω11 \[-\].
    pub resonance_band: f64,
}

/// Surroundings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentParams {
    /// g: gravitational acceleration, acting along −z (down the shaft) [m/s²].
    pub gravity: f64,
}

/// Unit and meaning of each rig field, by its scenario path (for annotated output and docs).
pub const FIELD_UNITS: &[(&str, &str)] = &[
    ("shaft.length", "m — L, bottom support to motor coupling"),
    ("shaft.diameter", "m — D"),
    ("shaft.lateral_stiffness", "N/m — K0 at the disc (eq 3)"),
    ("shaft.axial_stiffness", "N/m — K_ZZ (eq 2)"),
    ("shaft.torsional_stiffness", "N m/rad — K_T (eq 2)"),
    ("shaft.youngs_modulus", "Pa — E (modal analysis)"),
    ("shaft.shear_modulus", "Pa — G"),
    ("shaft.density", "kg/m³ — ρ of the shaft"),
    (
        "shaft.bearing_stiffness",
        "N/m — k_b, bottom bearing (the segmented shaft's; in series in the derived K0; default 5e7)",
    ),
    (
        "shaft.material_damping",
        "s — β, segmented shaft's stiffness-proportional bending damping (default 1e-6)",
    ),
    (
        "shaft.beam",
        "\"timoshenko\" (default: the sections shear, κGA) or \"euler_bernoulli\"",
    ),
    (
        "shaft.coupling_axial_stiffness",
        "N/m — k_c, motor coupling in series with the upper span in the derived K_ZZ (default 1e6)",
    ),
    (
        "shaft.bearing_damping",
        "N s/m — c_b, bottom bearing damping of the segmented shaft (default 0)",
    ),
    (
        "shaft.bearing_stiffness_y",
        "N/m — k_b,yy where it differs from k_b,xx = shaft.bearing_stiffness (default: isotropic)",
    ),
    (
        "shaft.bearing_damping_y",
        "N s/m — c_b,yy where it differs from c_b,xx = shaft.bearing_damping (default: isotropic)",
    ),
    (
        "shaft.top_bearing_stiffness",
        "N/m — k_t, top bearing at the motor coupling: in series in the derived K0, the modal models, the segmented shaft's top joint (default: pinned)",
    ),
    (
        "shaft.top_bearing_stiffness_y",
        "N/m — k_t,yy where it differs from k_t,xx = shaft.top_bearing_stiffness (default: isotropic)",
    ),
    (
        "shaft.top_bearing_damping",
        "N s/m — c_t, top bearing damping of the segmented shaft (default 0)",
    ),
    (
        "shaft.top_bearing_damping_y",
        "N s/m — c_t,yy where it differs from c_t,xx = shaft.top_bearing_damping (default: isotropic)",
    ),
    (
        "disc.mass",
        "kg — M, lumped moving mass (disc + shaft's participating mass)",
    ),
    ("disc.polar_inertia", "kg m² — J_D"),
    ("disc.radius", "m — R_d"),
    ("disc.thickness", "m — t, thickness of the disc along the shaft"),
    ("disc.height", "m — disc mid-plane above the bottom support"),
    ("disc.density", "kg/m³ — ρ of the disc (modal analysis)"),
    (
        "disc.bore_diameter",
        "m — d_b, the disc's bore for the shaft (0: solid)",
    ),
    ("imbalance.mass", "kg — m_u"),
    ("imbalance.radius", "m — |e|"),
    ("imbalance.angle", "rad — direction of e in the disc frame"),
    ("motor.inertia", "kg m² — J_M"),
    (
        "damping.lateral_ratio",
        "- — ξ_l: C_XX = 2ξ_l √(K0 (M + m_u))",
    ),
    ("damping.axial_ratio", "- — C_ZZ = 2ξ √(K_ZZ (M + m_u))"),
    (
        "damping.torsional_ratio",
        "- — ξ_T: C_T = 2ξ_T √(K_T J_eff)",
    ),
    (
        "damping.lateral_coefficient",
        "N s/m — C_0, overrides lateral_ratio (optional)",
    ),
    (
        "damping.torsional_coefficient",
        "N m s/rad — C_T, overrides torsional_ratio (optional)",
    ),
    ("axial_load.mean", "N — P0, compressive (eq 4)"),
    ("axial_load.amplitude", "N — Pf (eq 4)"),
    ("axial_load.bit_factor", "- — n, Ω_f = nΩ (eq 4)"),
    (
        "axial_load.torque_term",
        "\"none\" (default) or \"paper\" (ΔP's torque term after eq 41)",
    ),
    (
        "axial_load.stiffness_model",
        "\"lateral\" (default) or \"paper\" (eq 3 as printed)",
    ),
    (
        "casing.clearance",
        "m — δ, radial clearance disc–bore (eq 6)",
    ),
    (
        "casing.preload",
        "m — δ_ax: contact when Δ > δ − δ_ax (eq 9–11)",
    ),
    ("casing.length", "m — axial length of the casing ring"),
    ("casing.contact.stiffness", "N/m — K_s (eq 6)"),
    ("casing.contact.friction", "- — μ (eq 6)"),
    ("casing.contact.damping", "N s/m — normal contact damping"),
    (
        "casing.contact.slip_velocity",
        "m/s — friction smoothing scale v_s",
    ),
    (
        "casing.contact.friction_model",
        "\"coulomb\" (default) or \"paper\" (eq 9 as printed)",
    ),
    ("rub_screw.contact.stiffness", "N/m — K_s at the screw tip"),
    ("rub_screw.contact.friction", "- — μ"),
    (
        "rub_screw.contact.damping",
        "N s/m — normal contact damping",
    ),
    (
        "rub_screw.contact.slip_velocity",
        "m/s — friction smoothing scale v_s",
    ),
    (
        "rub_screw.contact.friction_model",
        "\"coulomb\" (default) or \"paper\"",
    ),
    ("rub_screw.height", "m — above the bottom support"),
    (
        "hammer.station",
        "\"rub_screw\" (default) or \"disc\": where a hammer tap hits",
    ),
    ("hammer.impulse", "N s — J of the tap"),
    ("hammer.angle", "rad — direction of the tap in the x–y plane"),
    ("hammer.time", "s — start of the tap"),
    ("hammer.duration", "s — τ of the half-sine pulse (default 2e-4)"),
    (
        "rub_screw.clearance",
        "m — tip to shaft surface at rest (< 0: turned in, needs a preload)",
    ),
    (
        "rub_screw.preload",
        "m — δ_ax at the screw: contact when the gap < δ_ax (default 0)",
    ),
    ("rub_screw.angle", "rad — direction from the shaft axis"),
    ("tank.shape", "\"cylindrical\" or \"rectangular\""),
    ("tank.width", "m — cylinder radius W, or box length along x"),
    ("tank.breadth", "m — box length along y"),
    ("tank.height", "m — inner height"),
    (
        "tank.floor",
        "m — floor height relative to the bottom support",
    ),
    ("rock.side", "m — square sample's side"),
    ("rock.height", "m — height of the rock sample"),
    ("rock.gap", "m — bit to rock top face at rest"),
    (
        "bit.weight_model",
        "\"none\", \"rock\" (default: W from the rock contact) or \"paper\" (W0 + W1(t), eq 12)",
    ),
    ("bit.radius", "m — R_Rb, bit radius (eq 12, 14)"),
    ("bit.static_friction", "- — η_sb (eq 12)"),
    ("bit.kinetic_friction", "- — η_cb (eq 12)"),
    ("bit.decay", "s/rad — λ (eq 12)"),
    ("bit.damping", "N m s/rad — ξ_b (eq 12)"),
    ("bit.rock_stiffness", "N/m — k_f (eq 12)"),
    ("bit.rock_damping", "N s/m — rock contact damping"),
    ("bit.weight", "N — W0 (eq 12, paper model)"),
    ("bit.cut_depth", "m — χ0, depth of cut per turn (eq 12, paper model)"),
    ("bit.cut_frequency", "Hz — f_b (eq 12, paper model)"),
    ("bit.stick_speed", "rad/s — stick band: largest creep speed while stuck"),
    ("fluid.medium", "\"air\" (no fluid forces) or \"water\""),
    (
        "fluid.model",
        "\"confined\" (default), \"unbounded\", \"paper\" (eq 39), \"sloshing\" (eq 28) or \"none\"",
    ),
    ("fluid.density", "kg/m³ — ρ"),
    ("fluid.level", "m — free surface above the bottom support"),
    ("fluid.modes", "- — N sloshing modes"),
    ("fluid.excitation_amplitude", "m — X0 of eq 39 (paper model)"),
    ("fluid.excitation_frequency", "rad/s — Ω of eq 39 (paper model)"),
    (
        "fluid.resonance_band",
        "- — refused band |Ω − ω11| < band·ω11 (paper model)",
    ),
    ("environment.gravity", "m/s² — g, along −z"),
];

/// The unit and meaning of a rig field, `section.key`.
pub fn field_unit(path: &str) -> Option<&'static str> {
    FIELD_UNITS
        .iter()
        .find(|(p, _)| *p == path)
        .map(|(_, u)| *u)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every field of a preset has its unit listed.
    #[test]
    fn every_field_has_a_unit() {
        let mut p = crate::presets::paper();
        p.damping.lateral_coefficient = Some(1.0);
        p.damping.torsional_coefficient = Some(1.0);
        p.shaft.bearing_stiffness_y = Some(1.0);
        p.shaft.bearing_damping_y = Some(1.0);
        p.shaft.top_bearing_stiffness = Some(1.0);
        p.shaft.top_bearing_stiffness_y = Some(1.0);
        p.shaft.top_bearing_damping = Some(1.0);
        p.shaft.top_bearing_damping_y = Some(1.0);
        p.hammer = Some(HammerParams {
            station: HammerStation::Disc,
            impulse: 1.0,
            angle: 0.0,
            time: 0.0,
            duration: 1e-4,
        });
        let table = toml::Table::try_from(&p).unwrap();
        fn walk(prefix: &str, table: &toml::Table, count: &mut usize) {
            for (key, value) in table {
                let path = if prefix.is_empty() {
                    key.clone()
                } else {
                    format!("{prefix}.{key}")
                };
                match value.as_table() {
                    Some(t) => walk(&path, t, count),
                    None => {
                        assert!(field_unit(&path).is_some(), "{path}");
                        *count += 1;
                    }
                }
            }
        }
        let mut count = 0;
        walk("", &table, &mut count);
        assert_eq!(count, FIELD_UNITS.len());
    }
}

/// Where the hammer hits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HammerStation {
    /// The disc's centre.
    Disc,
    /// The shaft at the rub screw's height.
    RubScrew,
}

/// A hammer tap: F(t) = (π J / 2τ) sin(π (t − t0)/τ) for t0 ≤ t ≤ t0 + τ, lateral, along
/// (cos angle, sin angle, 0); its impulse is J.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HammerParams {
    /// The station hit.
    #[serde(default = "default_hammer_station")]
    pub station: HammerStation,
    /// J: impulse [N s].
    pub impulse: f64,
    /// Direction of the force in the world x–y plane \[rad\].
    #[serde(default)]
    pub angle: f64,
    /// t0: start of the pulse \[s\].
    #[serde(default)]
    pub time: f64,
    /// τ: duration of the pulse \[s\] (0.2 ms: flat to a few kHz).
    #[serde(default = "default_hammer_duration")]
    pub duration: f64,
}

fn default_hammer_station() -> HammerStation {
    HammerStation::RubScrew
}

fn default_hammer_duration() -> f64 {
    2.0e-4
}
