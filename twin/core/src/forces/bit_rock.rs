//! The bit on the rock: weight on bit, the bit torque of eq 12 and eq 15's on/off-bottom switch.
//!
//! Weight on bit W:
//! - `rock` (default): the bit's rounded end against the rock sample (parry contact, `geometry`),
//!   W = k_f p + clamp(c_f ṗ, ±k_f p) while it penetrates by p > 0; W pushes the bit up (+z) and
//!   stores ½ k_f p²;
//! - `paper`: W = W0 + W1(t), W1 = k_f χ0 (1 − sin 2π f_b t) (eq 12), always on bottom, no axial force.
//!
//! Bit torque on bottom (eq 12, signed so that it resists the bit's rotation):
//! T_bit = −sgn(ω) (η_cb + (η_sb − η_cb) e^{−λ|ω|}) W R_Rb − ξ_b ω, ω = ω_Rb the bit speed.
//! The viscous part is applied here; the dry part is offered as a `SpinFriction` with the static
//! limit η_sb W R_Rb (eq 12 at ω = 0) and resolved by the dynamics with an exact stick phase
//! (`spin_friction`). Off bottom (W = 0) the bit carries no torque: eq 15's T_Tb = T_M.

use super::spin_friction::SpinFriction;
use super::{contact_force, ForceElement};
use crate::model::RigModel;
use crate::params::{BitParams, ContactParams, FrictionModel, WeightModel};
use crate::stations::{Station, StationKinematics, StationSet, WrenchSet};
use geometry::{BodyState, RigGeometry};
use nalgebra::Vector3;
use parry3d_f64::math::Vector as GVector;
use std::f64::consts::PI;

/// The bit's state on the rock at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BitContact {
    /// W: weight on bit \[N\] (≥ 0).
    pub weight: f64,
    /// Penetration of the bit into the rock \[m\] (`rock` model; 0 otherwise).
    pub penetration: f64,
    /// Axial force of the rock on the bit, world \[N\] (`rock` model).
    pub force: Vector3<f64>,
    /// Viscous bit torque −ξ_b ω about +z [N m] (on bottom only).
    pub viscous_torque: f64,
}

impl BitContact {
    /// Whether the bit is on bottom (eq 15's second case).
    pub fn on_bottom(&self) -> bool {
        self.weight > 0.0
    }
}

/// The bit–rock element.
pub struct BitRock {
    params: BitParams,
    geometry: RigGeometry,
    law: ContactParams,
    /// Height of the rock's top face \[m\].
    rock_top: f64,
}

/// Margin of the quick separation test \[m\].
const APART_MARGIN: f64 = 1.0e-9;

impl BitRock {
    /// The bit–rock interaction of a rig (`None` when its weight model is `none`).
    pub fn new(model: &RigModel, geometry: &RigGeometry) -> Option<Self> {
        let params = model.params().bit.clone();
        if params.weight_model == WeightModel::None {
            return None;
        }
        let law = ContactParams {
            stiffness: params.rock_stiffness,
            friction: 0.0,
            damping: params.rock_damping,
            slip_velocity: 1.0,
            friction_model: FrictionModel::Coulomb,
        };
        Some(BitRock {
            rock_top: -model.params().rock.gap,
            params,
            geometry: geometry.clone(),
            law,
        })
    }

    /// The bit's contact with the rock at time `t` \[s\].
    pub fn contact(&self, t: f64, stations: &StationSet) -> BitContact {
        let bit = &stations[Station::Bit as usize];
        let p = &self.params;
        let (weight, penetration, force) = match p.weight_model {
            WeightModel::None => (0.0, 0.0, Vector3::zeros()),
            WeightModel::Paper => {
                let w1 =
                    p.rock_stiffness * p.cut_depth * (1.0 - (2.0 * PI * p.cut_frequency * t).sin());
                ((p.weight + w1).max(0.0), 0.0, Vector3::zeros())
            }
            WeightModel::Rock => match self.rock_force(bit) {
                Some(f) => (f.normal_force, f.penetration, f.normal_load),
                None => (0.0, 0.0, Vector3::zeros()),
            },
        };
        let viscous_torque = if weight > 0.0 {
            -p.damping * bit.spin_rate
        } else {
            0.0
        };
        BitContact {
            weight,
            penetration,
            force,
            viscous_torque,
        }
    }

    fn rock_force(&self, bit: &StationKinematics) -> Option<super::RubForce> {
        // The bit's lowest point is its station (the rounded end's bottom) whatever its lateral
        // offset: above the rock's top face it cannot touch, and parry need not be asked.
        if bit.position.z > self.rock_top + APART_MARGIN {
            return None;
        }
        let body = BodyState::spinning(
            GVector::new(bit.position.x, bit.position.y, bit.position.z),
            GVector::new(bit.velocity.x, bit.velocity.y, bit.velocity.z),
            bit.angle,
            bit.spin_rate,
        );
        let c = self.geometry.rock_contact(&body)?;
        let f = contact_force(&self.law, 0.0, &c);
        f.in_contact().then_some(f)
    }

    /// The dry part of eq 12 at bit speed ω [rad/s] under weight W \[N\]: the magnitude
    /// (η_cb + (η_sb − η_cb) e^{−λ|ω|}) W R_Rb [N m].
    pub fn dry_torque(&self, weight: f64, omega: f64) -> f64 {
        let p = &self.params;
        let eta = p.kinetic_friction
            + (p.static_friction - p.kinetic_friction) * (-p.decay * omega.abs()).exp();
        eta * weight * p.radius
    }
}

impl ForceElement for BitRock {
    fn name(&self) -> &'static str {
        "bit_rock"
    }

    fn apply(
        &self,
        t: f64,
        stations: &StationSet,
        _: &[f64],
        wrenches: &mut WrenchSet,
        _: &mut Vec<super::SlipFriction>,
        _: &mut [f64],
    ) {
        let c = self.contact(t, stations);
        if !c.on_bottom() {
            return;
        }
        let w = &mut wrenches[Station::Bit as usize];
        w.force += c.force;
        w.torque.z += c.viscous_torque;
    }

    fn dissipation(&self, t: f64, stations: &StationSet, _: &[f64]) -> f64 {
        let c = self.contact(t, stations);
        let bit = &stations[Station::Bit as usize];
        let rock = match self.params.weight_model {
            WeightModel::Rock => self.rock_force(bit).map_or(0.0, |f| f.damping_power),
            _ => 0.0,
        };
        rock - c.viscous_torque * bit.spin_rate
    }

    fn potential_energy(&self, t: f64, stations: &StationSet, _: &[f64]) -> f64 {
        let c = self.contact(t, stations);
        0.5 * self.params.rock_stiffness * c.penetration * c.penetration
    }

    fn spin_friction(&self, t: f64, stations: &StationSet) -> Option<SpinFriction> {
        let c = self.contact(t, stations);
        if !c.on_bottom() {
            return None;
        }
        let omega = stations[Station::Bit as usize].spin_rate;
        Some(SpinFriction {
            station: Station::Bit,
            static_limit: self.params.static_friction * c.weight * self.params.radius,
            sliding: self.dry_torque(c.weight, omega),
            stick_speed: self.params.stick_speed,
        })
    }

    fn observe(&self, t: f64, stations: &StationSet, _: &[f64], out: &mut super::Observation) {
        out.bit = Some(self.contact(t, stations));
    }
}
