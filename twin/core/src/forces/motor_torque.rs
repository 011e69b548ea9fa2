//! The torque of a torque-driven motor on the motor station (a linear characteristic, or eq 13).

use super::ForceElement;
use crate::model::MotorLaw;
use crate::stations::{Station, StationSet, WrenchSet};

/// T_M(θ, θ̇, ω_Rb) on the motor about +z.
pub struct MotorTorque {
    law: MotorLaw,
}

impl MotorTorque {
    /// The element of a motor law.
    pub fn new(law: MotorLaw) -> Self {
        MotorTorque { law }
    }

    /// T_M at the stations' kinematics [N m].
    pub fn torque(&self, stations: &StationSet) -> f64 {
        let motor = &stations[Station::Motor as usize];
        let bit = &stations[Station::Bit as usize];
        self.law.torque(motor.angle, motor.spin_rate, bit.spin_rate)
    }
}

impl ForceElement for MotorTorque {
    fn name(&self) -> &'static str {
        "motor_torque"
    }

    fn apply(
        &self,
        _t: f64,
        stations: &StationSet,
        _: &[f64],
        wrenches: &mut WrenchSet,
        _: &mut Vec<super::SlipFriction>,
        _: &mut [f64],
    ) {
        wrenches[Station::Motor as usize].torque.z += self.torque(stations);
    }

    /// Eq 13's −K0 θ is a spring from the motor to the ground: it stores ½ K0 θ².
    fn potential_energy(&self, _t: f64, stations: &StationSet, _: &[f64]) -> f64 {
        match self.law {
            MotorLaw::Paper { stiffness, .. } => {
                let theta = stations[Station::Motor as usize].angle;
                0.5 * stiffness * theta * theta
            }
            _ => 0.0,
        }
    }

    fn drive_torque(&self, stations: &StationSet) -> Option<f64> {
        Some(self.torque(stations))
    }

    fn observe(&self, _t: f64, stations: &StationSet, _: &[f64], out: &mut super::Observation) {
        out.motor_torque = Some(self.torque(stations));
    }
}
