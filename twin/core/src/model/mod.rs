//! The validated, immutable rig model built once from a scenario.
//!
//! `RigModel` holds the parameters (checked for range) and the quantities derived from them: the
//! moving mass M + m_u, the spin inertia J_D + m_u e², the damping coefficients, the stations'
//! places on the shaft and the linearised natural frequencies. `Drive` and `SimSettings` are the
//! validated drive and simulation. The dynamics (`multibody`, `reference`) only read them.

use crate::derived::{check_bearings, check_bore, pinned_static_shape};
use crate::error::{Result, TwinError};
use crate::params::*;
use crate::scenario::{InitialSpec, ModelKind, Scenario};
use crate::state::LumpedState;
use geometry::{RigDimensions, RigGeometry, TankKind};
use std::f64::consts::PI;
mod checks;
mod drive;
mod spec;

pub use drive::{Drive, Knot, MotorLaw};
pub use spec::{RunSpec, SimSettings};

use checks::{clearance_within_preload, finite, non_negative, positive, within};

/// Revolutions per minute to radians per second.
pub const RPM: f64 = 2.0 * PI / 60.0;

/// The largest ω·dt the multibody's symplectic Euler step accepts for the stiffest element.
///
/// Symplectic Euler is stable for ω·dt < 2 and its frequency error is ≈ (ω·dt)²/24: 1 % at 0.5.
pub const MAX_OMEGA_DT: f64 = 0.5;

/// Largest ω·dt of the segmented shaft's highest (unresolved) chain mode \[-\]: symplectic Euler's
/// stability limit is 2.
pub const SEGMENTED_OMEGA_DT: f64 = 1.6;

/// The validated rig.
#[derive(Clone, Debug)]
pub struct RigModel {
    params: RigParams,
    /// m = M + m_u: the translating mass \[kg\] (eq 40, 48 without fluid).
    pub(crate) moving_mass: f64,
    /// J = J_D + m_u e²: the disc's moment of inertia about the shaft axis [kg m²] (eq 42).
    pub(crate) spin_inertia: f64,
    /// e = (e_x, e_y): the imbalance offset in the disc frame \[m\] (eq 1).
    pub(crate) imbalance_offset: [f64; 2],
    /// C_XX = C_YY: lateral damping coefficient [N s/m] (eq 5).
    pub(crate) lateral_damping: f64,
    /// C_ZZ: axial damping coefficient [N s/m] (eq 5).
    pub(crate) axial_damping: f64,
    /// C_T: torsional damping coefficient [N m s/rad] (eq 5).
    pub(crate) torsional_damping: f64,
    /// Lateral shape-function value at the rub screw's height \[-\].
    pub(crate) rub_screw_shape: f64,
    /// m_a: the liquid's added mass on the lateral DOFs \[kg\] (eq 40's M_fl; 0 in air).
    pub(crate) lateral_added_mass: f64,
    /// The sloshing modes of the `sloshing` fluid model.
    pub(crate) slosh: Option<crate::fluid::hydro::SloshModes>,
}

impl RigModel {
    /// m = M + m_u: the translating mass \[kg\] (eq 40, 48 without fluid).
    pub fn moving_mass(&self) -> f64 {
        self.moving_mass
    }

    /// J = J_D + m_u e²: the disc's moment of inertia about the shaft axis [kg m²] (eq 42).
    pub fn spin_inertia(&self) -> f64 {
        self.spin_inertia
    }

    /// e = (e_x, e_y): the imbalance offset in the disc frame \[m\] (eq 1).
    pub fn imbalance_offset(&self) -> [f64; 2] {
        self.imbalance_offset
    }

    /// C_XX = C_YY: lateral damping coefficient [N s/m] (eq 5).
    pub fn lateral_damping(&self) -> f64 {
        self.lateral_damping
    }

    /// C_ZZ: axial damping coefficient [N s/m] (eq 5).
    pub fn axial_damping(&self) -> f64 {
        self.axial_damping
    }

    /// C_T: torsional damping coefficient [N m s/rad] (eq 5).
    pub fn torsional_damping(&self) -> f64 {
        self.torsional_damping
    }

    /// Lateral shape-function value at the rub screw's height \[-\].
    pub fn rub_screw_shape(&self) -> f64 {
        self.rub_screw_shape
    }

    /// m_a: the liquid's added mass on the lateral DOFs \[kg\] (eq 40's M_fl; 0 in air).
    pub fn lateral_added_mass(&self) -> f64 {
        self.lateral_added_mass
    }

    /// The sloshing modes of the `sloshing` fluid model.
    pub fn slosh(&self) -> Option<&crate::fluid::hydro::SloshModes> {
        self.slosh.as_ref()
    }
}

/// Linearised natural frequencies at rest under the mean axial load P0 [rad/s].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NaturalFrequencies {
    /// √(K_XX(P0)/(M + m_u + m_a)).
    pub lateral: f64,
    /// √(K_ZZ(P0)/(M + m_u)).
    pub axial: f64,
    /// √(K_T/J): the disc against a motor held at constant speed.
    pub torsional_locked: f64,
    /// √(K_T (1/J_M + 1/J)): the two-inertia mode with a free motor.
    pub torsional_free: f64,
}

impl RigModel {
    /// Validates `params` and derives the model's constants.
    pub fn new(params: RigParams) -> Result<Self> {
        let p = &params;
        let length = positive("shaft.length", p.shaft.length, "m")?;
        let shaft_radius = 0.5 * positive("shaft.diameter", p.shaft.diameter, "m")?;
        let k0 = positive("shaft.lateral_stiffness", p.shaft.lateral_stiffness, "N/m")?;
        let kz = positive("shaft.axial_stiffness", p.shaft.axial_stiffness, "N/m")?;
        let kt = positive(
            "shaft.torsional_stiffness",
            p.shaft.torsional_stiffness,
            "N m/rad",
        )?;
        let disc_mass = positive("disc.mass", p.disc.mass, "kg")?;
        positive("shaft.youngs_modulus", p.shaft.youngs_modulus, "Pa")?;
        positive("shaft.shear_modulus", p.shaft.shear_modulus, "Pa")?;
        positive("shaft.density", p.shaft.density, "kg/m³")?;
        check_bearings(&p.shaft)?;
        if let Some(h) = &p.hammer {
            finite("hammer.impulse", h.impulse, "N s")?;
            finite("hammer.angle", h.angle, "rad")?;
            non_negative("hammer.time", h.time, "s")?;
            within("hammer.duration", h.duration, "s", 1.0e-6, 1.0)?;
        }
        within(
            "shaft.material_damping",
            p.shaft.material_damping,
            "s",
            0.0,
            1.0e-2,
        )?;
        positive("disc.density", p.disc.density, "kg/m³")?;
        positive("disc.polar_inertia", p.disc.polar_inertia, "kg m²")?;
        let disc_radius = positive("disc.radius", p.disc.radius, "m")?;
        check_bore(&p.disc)?;
        positive("disc.thickness", p.disc.thickness, "m")?;
        let disc_height = p.disc.height;
        if !(disc_height.is_finite() && disc_height > 0.0 && disc_height < length) {
            return Err(TwinError::OutOfRange {
                field: "disc.height".into(),
                value: disc_height,
                unit: "m",
                allowed: format!("must lie strictly between the supports, (0, {length})"),
            });
        }
        let m_u = non_negative("imbalance.mass", p.imbalance.mass, "kg")?;
        let e = within(
            "imbalance.radius",
            p.imbalance.radius,
            "m",
            0.0,
            disc_radius,
        )?;
        let angle = finite("imbalance.angle", p.imbalance.angle, "rad")?;
        positive("motor.inertia", p.motor.inertia, "kg m²")?;
        within(
            "damping.lateral_ratio",
            p.damping.lateral_ratio,
            "",
            0.0,
            10.0,
        )?;
        within("damping.axial_ratio", p.damping.axial_ratio, "", 0.0, 10.0)?;
        within(
            "damping.torsional_ratio",
            p.damping.torsional_ratio,
            "",
            0.0,
            10.0,
        )?;
        if let Some(c) = p.damping.lateral_coefficient {
            non_negative("damping.lateral_coefficient", c, "N s/m")?;
        }
        if let Some(c) = p.damping.torsional_coefficient {
            non_negative("damping.torsional_coefficient", c, "N m s/rad")?;
        }
        finite("axial_load.mean", p.axial_load.mean, "N")?;
        non_negative("axial_load.amplitude", p.axial_load.amplitude, "N")?;
        positive("axial_load.bit_factor", p.axial_load.bit_factor, "")?;
        // The springs must stay positive under the largest compressive load (eq 3).
        let p_max = p.axial_load.mean + p.axial_load.amplitude;
        let softening = p_max * PI * PI / (2.0 * length);
        if k0 - softening <= 0.0 {
            return Err(TwinError::OutOfRange {
                field: "axial_load.amplitude".into(),
                value: p.axial_load.amplitude,
                unit: "N",
                allowed: format!(
                    "P0 + Pf must stay below the buckling load 2 L K0/π² = {:.6e} N",
                    2.0 * length * k0 / (PI * PI)
                ),
            });
        }
        if p.axial_load.stiffness_model == AxialStiffnessModel::Paper && kz - softening <= 0.0 {
            return Err(TwinError::OutOfRange {
                field: "axial_load.amplitude".into(),
                value: p.axial_load.amplitude,
                unit: "N",
                allowed: format!(
                    "with stiffness_model = \"paper\", P0 + Pf must stay below 2 L K_ZZ/π² = {:.6e} N",
                    2.0 * length * kz / (PI * PI)
                ),
            });
        }
        let preload = non_negative("casing.preload", p.casing.preload, "m")?;
        clearance_within_preload("casing", p.casing.clearance, preload)?;
        // δ_ax > δ is eq 11's third case: a ring prestressed all around, modelled with the far
        // side's contact as well (`forces::rub`). The shapes themselves never overlap at rest
        // (δ > 0); the preload only shifts where contact starts.
        if preload > disc_radius {
            return Err(TwinError::OutOfRange {
                field: "casing.preload".into(),
                value: preload,
                unit: "m",
                allowed: format!("at most the disc radius, {disc_radius} m"),
            });
        }
        for (prefix, c) in [
            ("casing.contact", &p.casing.contact),
            ("rub_screw.contact", &p.rub_screw.contact),
        ] {
            positive(&format!("{prefix}.stiffness"), c.stiffness, "N/m")?;
            within(&format!("{prefix}.friction"), c.friction, "", 0.0, 10.0)?;
            non_negative(&format!("{prefix}.damping"), c.damping, "N s/m")?;
            positive(&format!("{prefix}.slip_velocity"), c.slip_velocity, "m/s")?;
        }
        positive("casing.length", p.casing.length, "m")?;
        within("rub_screw.height", p.rub_screw.height, "m", 0.0, length)?;
        let screw_preload = non_negative("rub_screw.preload", p.rub_screw.preload, "m")?;
        clearance_within_preload("rub_screw", p.rub_screw.clearance, screw_preload)?;
        if p.rub_screw.clearance <= -shaft_radius {
            return Err(TwinError::OutOfRange {
                field: "rub_screw.clearance".into(),
                value: p.rub_screw.clearance,
                unit: "m",
                allowed: format!(
                    "> −r_s = {} m: the screw cannot protrude past the shaft axis",
                    -shaft_radius
                ),
            });
        }
        if screw_preload > shaft_radius {
            return Err(TwinError::OutOfRange {
                field: "rub_screw.preload".into(),
                value: screw_preload,
                unit: "m",
                allowed: format!("at most the shaft radius, {shaft_radius} m"),
            });
        }
        finite("rub_screw.angle", p.rub_screw.angle, "rad")?;
        positive("tank.width", p.tank.width, "m")?;
        positive("tank.breadth", p.tank.breadth, "m")?;
        positive("tank.height", p.tank.height, "m")?;
        finite("tank.floor", p.tank.floor, "m")?;
        positive("rock.side", p.rock.side, "m")?;
        positive("rock.height", p.rock.height, "m")?;
        within("rock.gap", p.rock.gap, "m", -0.01, 1.0)?;
        let bit = &p.bit;
        positive("bit.radius", bit.radius, "m")?;
        within("bit.kinetic_friction", bit.kinetic_friction, "", 0.0, 10.0)?;
        if !(bit.static_friction.is_finite()
            && bit.static_friction >= bit.kinetic_friction
            && bit.static_friction <= 10.0)
        {
            return Err(TwinError::OutOfRange {
                field: "bit.static_friction".into(),
                value: bit.static_friction,
                unit: "",
                allowed: format!(
                    "η_sb must lie in [η_cb, 10] = [{}, 10]: static friction is at least the kinetic",
                    bit.kinetic_friction
                ),
            });
        }
        within("bit.decay", bit.decay, "s/rad", 0.0, 1.0e9)?;
        non_negative("bit.damping", bit.damping, "N m s/rad")?;
        if bit.weight_model == WeightModel::Rock {
            positive("bit.rock_stiffness", bit.rock_stiffness, "N/m")?;
        } else {
            non_negative("bit.rock_stiffness", bit.rock_stiffness, "N/m")?;
        }
        non_negative("bit.rock_damping", bit.rock_damping, "N s/m")?;
        non_negative("bit.weight", bit.weight, "N")?;
        non_negative("bit.cut_depth", bit.cut_depth, "m")?;
        non_negative("bit.cut_frequency", bit.cut_frequency, "Hz")?;
        positive("bit.stick_speed", bit.stick_speed, "rad/s")?;
        non_negative("environment.gravity", p.environment.gravity, "m/s²")?;

        let moving_mass = disc_mass + m_u;
        let spin_inertia = p.disc.polar_inertia + m_u * e * e;
        let j_m = p.motor.inertia;
        let j_eff = j_m * spin_inertia / (j_m + spin_inertia);
        let lateral_damping = p
            .damping
            .lateral_coefficient
            .unwrap_or(2.0 * p.damping.lateral_ratio * (k0 * moving_mass).sqrt());
        let axial_damping = 2.0 * p.damping.axial_ratio * (kz * moving_mass).sqrt();
        let torsional_damping = p
            .damping
            .torsional_coefficient
            .unwrap_or(2.0 * p.damping.torsional_ratio * (kt * j_eff).sqrt());
        let rub_screw_shape = pinned_static_shape(p.rub_screw.height, disc_height, length);
        let fluid = crate::fluid::fluid_load(p)?;

        Ok(RigModel {
            lateral_added_mass: fluid.lateral_added_mass,
            slosh: fluid.slosh,
            imbalance_offset: [e * angle.cos(), e * angle.sin()],
            moving_mass,
            spin_inertia,
            lateral_damping,
            axial_damping,
            torsional_damping,
            rub_screw_shape,
            params,
        })
    }

    /// The parameters the model was built from.
    pub fn params(&self) -> &RigParams {
        &self.params
    }

    /// m_u: imbalance mass \[kg\].
    pub fn imbalance_mass(&self) -> f64 {
        self.params.imbalance.mass
    }

    /// J_M: motor inertia [kg m²].
    pub fn motor_inertia(&self) -> f64 {
        self.params.motor.inertia
    }

    /// g [m/s²].
    pub fn gravity(&self) -> f64 {
        self.params.environment.gravity
    }

    /// M + m_u + m_a: the mass of the lateral DOFs X, Y \[kg\] (eq 40).
    pub fn lateral_mass(&self) -> f64 {
        self.moving_mass + self.lateral_added_mass
    }

    /// ε = m_u e/(M + m_u + m_a): the Jeffcott mass eccentricity of the lateral motion \[m\].
    pub fn mass_eccentricity(&self) -> f64 {
        self.params.imbalance.mass * self.params.imbalance.radius / self.lateral_mass()
    }

    /// P(t): compressive axial load at motor angle θ \[N\] (eq 4: −P = P0 + Pf sin(nΩt), with the
    /// phase n θ so that the excitation stays locked to the rotation on a run-up).
    pub fn axial_load(&self, theta: f64) -> f64 {
        let a = &self.params.axial_load;
        if a.amplitude == 0.0 {
            return a.mean;
        }
        a.mean + a.amplitude * (a.bit_factor * theta).sin()
    }

    /// ΔP: the springs' softening under the load P and the twist ψ [N/m]: Pπ²/(2L) (eq 3), less
    /// F_ψ π³/(2L²) with F_ψ = K_T ψ when `axial_load.torque_term = "paper"` (after eq 41).
    pub fn softening(&self, load: f64, psi: f64) -> f64 {
        let l = self.params.shaft.length;
        let from_load = load * PI * PI / (2.0 * l);
        match self.params.axial_load.torque_term {
            TorqueTerm::None => from_load,
            TorqueTerm::Paper => {
                from_load - self.params.shaft.torsional_stiffness * psi * PI.powi(3) / (2.0 * l * l)
            }
        }
    }

    /// K_XX = K_YY = K0 − ΔP at twist ψ = 0 [N/m] (eq 3).
    pub fn lateral_stiffness(&self, load: f64) -> f64 {
        self.lateral_stiffness_at(load, 0.0)
    }

    /// K_XX = K_YY = K0 − ΔP(P, ψ) [N/m] (eq 3, 41).
    pub fn lateral_stiffness_at(&self, load: f64, psi: f64) -> f64 {
        self.params.shaft.lateral_stiffness - self.softening(load, psi)
    }

    /// K_ZZ at twist ψ = 0 [N/m].
    pub fn axial_stiffness(&self, load: f64) -> f64 {
        self.axial_stiffness_at(load, 0.0)
    }

    /// K_ZZ [N/m]: constant (physical default) or softened like K_XX (the paper's eq 3).
    pub fn axial_stiffness_at(&self, load: f64, psi: f64) -> f64 {
        let kz = self.params.shaft.axial_stiffness;
        match self.params.axial_load.stiffness_model {
            AxialStiffnessModel::Lateral => kz,
            AxialStiffnessModel::Paper => kz - self.softening(load, psi),
        }
    }

    /// Static axial deflection of the disc under gravity, −(M + m_u) g / K_ZZ(P0) \[m\].
    pub fn static_sag(&self) -> f64 {
        -self.moving_mass * self.gravity() / self.axial_stiffness(self.params.axial_load.mean)
    }

    /// e rotated by the disc angle φ, a = R(φ) e, and its derivative a′ = da/dφ \[m\].
    pub fn imbalance_arm(&self, phi: f64) -> ([f64; 2], [f64; 2]) {
        let [ex, ey] = self.imbalance_offset;
        let (s, c) = phi.sin_cos();
        let a = [ex * c - ey * s, ex * s + ey * c];
        ([a[0], a[1]], [-a[1], a[0]])
    }

    /// T: kinetic energy of the lumped rig, eq 1 without the small-angle expansion in ψ, with the
    /// liquid's added mass m_a on X, Y (eq 40) \[J\]: ½(M + m_u)|Ẋ|² + ½m_a(Ẋ² + Ẏ²)
    /// + ½(J_D + m_u e²)φ̇² + ½J_M θ̇² + m_u φ̇ (Ẋ a′_x + Ẏ a′_y), φ = θ + ψ.
    pub fn kinetic_energy(&self, q: &LumpedState) -> f64 {
        let (_, da) = self.imbalance_arm(q.phi);
        let v = &q.disc_velocity;
        0.5 * self.moving_mass * v.norm_squared()
            + 0.5 * self.lateral_added_mass * (v.x * v.x + v.y * v.y)
            + 0.5 * self.spin_inertia * q.phi_rate * q.phi_rate
            + 0.5 * self.params.motor.inertia * q.theta_rate * q.theta_rate
            + self.params.imbalance.mass * q.phi_rate * (v.x * da[0] + v.y * da[1])
    }

    /// Gravity's potential (M + m_u) g Z \[J\].
    pub fn gravity_potential(&self, q: &LumpedState) -> f64 {
        self.moving_mass * self.gravity() * q.disc.z
    }

    /// The linearised natural frequencies at rest under the mean axial load P0 (eq 3 with P = P0).
    pub fn natural_frequencies(&self) -> NaturalFrequencies {
        let s = &self.params.shaft;
        let load = self.params.axial_load.mean;
        let j_m = self.params.motor.inertia;
        NaturalFrequencies {
            lateral: (self.lateral_stiffness(load) / self.lateral_mass()).sqrt(),
            axial: (self.axial_stiffness(load) / self.moving_mass).sqrt(),
            torsional_locked: (s.torsional_stiffness / self.spin_inertia).sqrt(),
            torsional_free: (s.torsional_stiffness * (1.0 / j_m + 1.0 / self.spin_inertia)).sqrt(),
        }
    }

    /// The stiffest elements' angular frequencies over the axial-load cycle, named with the body
    /// they act on \[rad/s\]; the torsion mode is the disc against a held motor when `motor_held`,
    /// the two-inertia one if not. The contacts push on the bodies of `bodies`.
    pub fn element_frequencies(
        &self,
        motor_held: bool,
        bodies: ContactBodies,
    ) -> Vec<(String, f64)> {
        let p_max = self.params.axial_load.mean + self.params.axial_load.amplitude.abs();
        let p_min = self.params.axial_load.mean - self.params.axial_load.amplitude.abs();
        let k_lat = self
            .lateral_stiffness(p_min)
            .max(self.lateral_stiffness(p_max));
        let k_ax = self.axial_stiffness(p_min).max(self.axial_stiffness(p_max));
        let nf = self.natural_frequencies();
        let p = &self.params;
        // A prestressed ring presses on both sides of the rim: twice the stiffness.
        let ring = if p.casing.preload > p.casing.clearance {
            2.0
        } else {
            1.0
        } * p.casing.contact.stiffness;
        let (casing, screw) = match bodies {
            // The contacts move the lumped rotor against the shaft's lateral spring; the screw's
            // station moves `rub_screw_shape` times as far as the disc.
            ContactBodies::Lumped => {
                let body = format!("the lumped rotor (M + m_u = {:.4} kg)", self.moving_mass);
                let s = self.rub_screw_shape;
                (
                    (body.clone(), ((k_lat + ring) / self.moving_mass).sqrt()),
                    (
                        body,
                        ((k_lat + s * s * p.rub_screw.contact.stiffness) / self.moving_mass).sqrt(),
                    ),
                )
            }
            // Each contact on its own rigid body; the bending springs to the neighbours are the
            // chain's modes, checked with the chain.
            ContactBodies::Segmented {
                disc_mass,
                segment_mass,
            } => (
                (
                    format!("the disc and its segment ({disc_mass:.4} kg)"),
                    (ring / disc_mass).sqrt(),
                ),
                (
                    format!("the shaft segment at the rub screw ({segment_mass:.4} kg)"),
                    (p.rub_screw.contact.stiffness / segment_mass).sqrt(),
                ),
            ),
        };
        // A contact stiffer than the shaft's spring it acts with is named; else the spring is,
        // which the user may have made the stiffer (`shaft.lateral_stiffness = 1e10`).
        let lateral = "the lateral shaft spring (shaft.lateral_stiffness)";
        let lumped = matches!(bodies, ContactBodies::Lumped);
        let casing_name = if lumped && k_lat >= ring {
            format!("{lateral}, with the casing contact on {}", casing.0)
        } else {
            format!(
                "the casing contact (casing.contact.stiffness) on {}",
                casing.0
            )
        };
        let s2 = self.rub_screw_shape * self.rub_screw_shape;
        let screw_name = if lumped && k_lat >= s2 * p.rub_screw.contact.stiffness {
            format!("{lateral}, with the rub-screw contact on {}", screw.0)
        } else {
            format!(
                "the rub-screw contact (rub_screw.contact.stiffness) on {}",
                screw.0
            )
        };
        let rock_name = if k_ax >= p.bit.rock_stiffness {
            "the axial shaft spring (shaft.axial_stiffness), with the rock contact under the bit"
        } else {
            "the rock contact under the bit (bit.rock_stiffness)"
        };
        vec![
            (casing_name, casing.1),
            (screw_name, screw.1),
            (
                "the lateral shaft spring (shaft.lateral_stiffness)".to_owned(),
                (k_lat / self.moving_mass).sqrt(),
            ),
            (
                "the axial shaft spring (shaft.axial_stiffness)".to_owned(),
                (k_ax / self.moving_mass).sqrt(),
            ),
            (
                rock_name.to_owned(),
                match p.bit.weight_model {
                    WeightModel::Rock => ((k_ax + p.bit.rock_stiffness) / self.moving_mass).sqrt(),
                    _ => 0.0,
                },
            ),
            (
                "the torsional spring (shaft.torsional_stiffness)".to_owned(),
                if motor_held {
                    nf.torsional_locked
                } else {
                    nf.torsional_free
                },
            ),
        ]
    }
}

/// The bodies the rig's contacts push on, for the step check
/// ([`RigModel::element_frequencies`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactBodies {
    /// The lumped rotor (M + m_u) carries every contact.
    Lumped,
    /// The segmented shaft: the casing pushes on the disc, welded to its segment, and the rub
    /// screw on the segment at its height.
    Segmented {
        /// The disc, its imbalance and the segment it sits on \[kg\].
        disc_mass: f64,
        /// One segment of the shaft \[kg\].
        segment_mass: f64,
    },
}

/// The flexible shaft of a rig for the modal analysis (`modal`): its length, diameter and material,
/// the disc (bored) at its height, the bottom bearing and the top one (pinned without
/// `shaft.top_bearing_stiffness`).
pub fn shaft_spec(rig: &RigModel) -> twin_modal::ShaftSpec {
    let p = rig.params();
    twin_modal::ShaftSpec {
        length: p.shaft.length,
        diameter: p.shaft.diameter,
        youngs_modulus: p.shaft.youngs_modulus,
        shear_modulus: p.shaft.shear_modulus,
        beam: p.shaft.beam.modal(),
        density: p.shaft.density,
        disc: twin_modal::DiscSpec::bored(
            p.disc.height,
            p.disc.radius,
            0.5 * p.disc.bore_diameter,
            p.disc.thickness,
            p.disc.density,
        ),
        bearings: [Some(p.shaft.bottom_bearing()), p.shaft.top_bearing()].map(|b| {
            b.map(|b| twin_modal::Bearing {
                kxx: b.stiffness[0],
                kyy: b.stiffness[1],
                cxx: b.damping[0],
                cyy: b.damping[1],
            })
        }),
    }
}

/// The rig's dimensions, for the geometry crate.
pub fn rig_dimensions(rig: &RigModel) -> RigDimensions {
    let p = rig.params();
    RigDimensions {
        shaft_length: p.shaft.length,
        shaft_radius: 0.5 * p.shaft.diameter,
        disc_radius: p.disc.radius,
        disc_thickness: p.disc.thickness,
        disc_height: p.disc.height,
        casing_clearance: p.casing.clearance,
        casing_length: p.casing.length,
        rub_screw_height: p.rub_screw.height,
        rub_screw_angle: p.rub_screw.angle,
        rub_screw_clearance: p.rub_screw.clearance,
        tank_kind: match p.tank.shape {
            TankShape::Cylindrical => TankKind::Cylindrical,
            TankShape::Rectangular => TankKind::Rectangular,
        },
        tank_width: p.tank.width,
        tank_breadth: p.tank.breadth,
        tank_height: p.tank.height,
        tank_floor: p.tank.floor,
        rock_side: p.rock.side,
        rock_height: p.rock.height,
        rock_gap: p.rock.gap,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets;
    use crate::scenario::DriveSpec;

    #[test]
    fn drive_ramp_is_continuous_and_integrates_its_speed() {
        let d = Drive::from_points(&[(1.0, 10.0), (3.0, 110.0)]);
        let (th1, w1, a1) = d.motion(1.0).unwrap();
        assert_eq!((th1, w1, a1), (10.0, 10.0, 0.0));
        let (th2, w2, _) = d.motion(2.0).unwrap();
        assert!((w2 - 60.0).abs() < 1e-12);
        assert!((th2 - (10.0 + 10.0 + 25.0)).abs() < 1e-12);
        let (th3, w3, _) = d.motion(3.0).unwrap();
        assert!((th3 - (10.0 + 20.0 + 100.0)).abs() < 1e-12 && (w3 - 110.0).abs() < 1e-12);
        let (th4, _, a4) = d.motion(4.0).unwrap();
        assert!((th4 - th3 - 110.0).abs() < 1e-9 && a4 == 0.0);
    }

    #[test]
    fn speed_points_integrate_exactly_and_hold_outside() {
        let spec = DriveSpec::Points {
            points: vec![[1.0, 600.0], [1.5, 900.0], [3.0, 300.0]],
        };
        let d = Drive::new(&spec).unwrap();
        let (w600, w900, w300) = (600.0 * RPM, 900.0 * RPM, 300.0 * RPM);
        // Held before the first point, then trapezoids.
        let (th1, w1, a1) = d.motion(1.0).unwrap();
        assert_eq!((th1, w1, a1), (w600, w600, 0.0));
        let (th2, w2, a2) = d.motion(1.5).unwrap();
        assert!((th2 - (w600 + 0.25 * (w600 + w900))).abs() < 1e-12);
        assert!((w2 - w900).abs() < 1e-12 && (a2 - (w300 - w900) / 1.5).abs() < 1e-12);
        let (th3, w3, _) = d.motion(3.0).unwrap();
        assert!((th3 - (th2 + 0.75 * (w900 + w300))).abs() < 1e-9 && (w3 - w300).abs() < 1e-12);
        let (th4, w4, a4) = d.motion(4.0).unwrap();
        assert!((th4 - th3 - w300).abs() < 1e-9 && w4 == w300 && a4 == 0.0);
        // Numerically, θ is the integral of θ̇.
        let n = 30_000;
        let h = 4.0 / n as f64;
        let integral: f64 = (0..n)
            .map(|i| d.motion((i as f64 + 0.5) * h).unwrap().1 * h)
            .sum();
        assert!((integral - th4).abs() < 1e-6 * th4);
    }

    #[test]
    fn paper_motor_law_is_eq_13_as_printed() {
        let law = MotorLaw::Paper {
            stiffness: 7.35e5,
            damping: 2.0,
        };
        // T_M = −K0 θ + c_r ω_Rb with ω_Rb the bit speed (not the motor's).
        assert_eq!(law.torque(0.5, 100.0, 3.0), -7.35e5 * 0.5 + 2.0 * 3.0);
        let linear = MotorLaw::Linear {
            stall_torque: 4.0,
            no_load_speed: 100.0,
        };
        assert_eq!(linear.torque(9.0, 25.0, 0.0), 3.0);
    }

    #[test]
    fn negative_mass_is_refused_with_its_field() {
        let mut p = presets::bench();
        p.disc.mass = -1.0;
        let e = RigModel::new(p).unwrap_err().to_string();
        assert!(
            e.contains("disc.mass") && e.contains("-1") && e.contains("> 0"),
            "{e}"
        );
        let mut p = presets::bench();
        p.shaft.lateral_stiffness = f64::NAN;
        let e = RigModel::new(p).unwrap_err().to_string();
        assert!(
            e.contains("shaft.lateral_stiffness") && e.contains("NaN"),
            "{e}"
        );
        let mut p = presets::bench();
        p.casing.clearance = 0.0;
        assert!(RigModel::new(p)
            .unwrap_err()
            .to_string()
            .contains("casing.clearance"));
    }

    #[test]
    fn contact_fields_are_checked() {
        let mut p = presets::paper();
        p.casing.preload = 6.0e-5; // Table 1's δ_ax above its δ = 20 µm: a prestressed ring
        assert!(RigModel::new(p).is_ok());
        let mut p = presets::paper();
        p.casing.preload = 1.0;
        let e = RigModel::new(p).unwrap_err().to_string();
        assert!(
            e.contains("casing.preload") && e.contains("disc radius"),
            "{e}"
        );
        let mut p = presets::paper();
        p.casing.preload = p.casing.clearance; // eq 11's flush case is allowed
        assert!(RigModel::new(p).is_ok());
        // A rub screw turned in past the shaft surface: needs a preload covering the overlap, and
        // must stay short of the shaft axis.
        let screw = |clearance: f64, preload: f64| {
            let mut p = presets::bench();
            p.rub_screw.clearance = clearance;
            p.rub_screw.preload = preload;
            RigModel::new(p).map(|_| ()).map_err(|e| e.to_string())
        };
        assert!(screw(-1e-4, 1e-4).is_ok());
        assert!(screw(-1e-4, 3e-4).is_ok());
        let e = screw(-1e-4, 0.0).unwrap_err();
        assert!(
            e.contains("rub_screw.clearance") && e.contains("without a preload"),
            "{e}"
        );
        let e = screw(0.0, 0.0).unwrap_err();
        assert!(e.contains("rub_screw.clearance"), "{e}");
        let e = screw(-2e-4, 1e-4).unwrap_err();
        assert!(
            e.contains("rub_screw.clearance") && e.contains("at most the preload"),
            "{e}"
        );
        let e = screw(-6e-3, 8e-3).unwrap_err();
        assert!(
            e.contains("rub_screw.clearance") && e.contains("past the shaft axis"),
            "{e}"
        );
        let e = screw(1e-3, -1e-4).unwrap_err();
        assert!(e.contains("rub_screw.preload"), "{e}");
        // The casing follows the same rule: a bore at or inside the rim needs a preload.
        let mut p = presets::paper();
        p.casing.clearance = -1e-5;
        p.casing.preload = 2e-5;
        assert!(RigModel::new(p).is_ok());
        let mut p = presets::paper();
        p.casing.clearance = -3e-5;
        p.casing.preload = 2e-5;
        let e = RigModel::new(p).unwrap_err().to_string();
        assert!(
            e.contains("casing.clearance") && e.contains("at most the preload"),
            "{e}"
        );
        let mut p = presets::bench();
        p.rub_screw.contact.friction = -0.1;
        assert!(RigModel::new(p)
            .unwrap_err()
            .to_string()
            .contains("rub_screw.contact.friction"));
        let mut p = presets::bench();
        p.casing.contact.stiffness = 0.0;
        assert!(RigModel::new(p)
            .unwrap_err()
            .to_string()
            .contains("casing.contact.stiffness"));
    }

    #[test]
    fn paper_natural_frequencies_follow_the_inputs() {
        // physics-notes §2: f_X = 33.0 Hz (not the stated 53 Hz), f02 = 4.0756 Hz; P0 = 100 N
        // lowers f_X by 0.06 %.
        let m = RigModel::new(presets::paper()).unwrap();
        let f = m.natural_frequencies();
        assert!(
            (f.lateral / (2.0 * PI) - 33.0).abs() < 0.05,
            "{}",
            f.lateral / (2.0 * PI)
        );
        assert!((f.torsional_free / (2.0 * PI) - 4.0756).abs() < 1e-3);
    }

    #[test]
    fn coarse_step_names_the_element() {
        let s = Scenario::from_toml(
            "preset = \"paper\"\n[simulation]\ndt = 5e-3\n",
            "t.toml",
            "t",
        )
        .unwrap();
        let e = RunSpec::new(&s, None).unwrap_err().to_string();
        assert!(
            e.contains("simulation.dt") && e.contains("casing contact"),
            "{e}"
        );
    }

    /// A contact is checked on the body it pushes: a stiff rub screw that the lumped rotor
    /// (1.4 kg) carries at 1.25e-5 s is refused on the segmented shaft, whose 16 g segment
    /// takes it, with the largest step 0.5/√(K/m_segment), m_segment = ρ (π d²/4) L/N.
    #[test]
    fn coarse_step_names_the_contact_and_its_body() {
        let text = |model: &str| {
            format!(
                "preset = \"bench\"\n[rub_screw.contact]\nstiffness = 1e9\n\
                 [simulation]\nmodel = \"{model}\"\ndt = 1.25e-5\n"
            )
        };
        let parse = |model: &str| Scenario::from_toml(&text(model), "t.toml", "t").unwrap();
        assert!(RunSpec::new(&parse("multibody"), None).is_ok());
        let e = RunSpec::new(&parse("segmented"), None).unwrap_err();
        let message = e.report();
        assert!(
            message.contains("rub-screw contact")
                && message.contains("on the shaft segment at the rub screw"),
            "{message}"
        );
        let TwinError::StepTooCoarse { dt_max, .. } = e else {
            panic!("{message}");
        };
        let s = presets::bench().shaft;
        let segment_mass = s.density * PI * s.diameter * s.diameter / 4.0 * s.length / 21.0;
        let expected = MAX_OMEGA_DT / (1e9 / segment_mass).sqrt();
        assert!(
            (dt_max / expected - 1.0).abs() < 1e-12,
            "{dt_max:e} against {expected:e}"
        );
    }
}
