//! Named stations on the shaft: where force elements read kinematics and apply wrenches.
//!
//! Every dynamics (the multibody, the reference model, later the segmented shaft) fills the
//! stations' kinematics from its own coordinates and maps the stations' wrenches back to its own
//! generalized forces, so one force element serves all of them.
//!
//! Frame: world, origin on the shaft axis at the bottom support, z up along the undeflected shaft.

use crate::model::RigModel;
pub use crate::state::LumpedState;
use nalgebra::Vector3;

/// The stations of the rig.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Station {
    /// The motor coupling at the top of the shaft.
    Motor = 0,
    /// The disc's centre on the shaft axis.
    Disc = 1,
    /// The shaft section at the rub screw's height.
    RubScrew = 2,
    /// The bit at the shaft's bottom end.
    Bit = 3,
}

/// Number of stations.
pub const STATION_COUNT: usize = 4;

impl Station {
    /// All stations, in index order.
    pub const ALL: [Station; STATION_COUNT] = [
        Station::Motor,
        Station::Disc,
        Station::RubScrew,
        Station::Bit,
    ];

    /// Lower-case name (entity paths, summaries).
    pub fn name(self) -> &'static str {
        match self {
            Station::Motor => "motor",
            Station::Disc => "disc",
            Station::RubScrew => "rub_screw",
            Station::Bit => "bit",
        }
    }
}

/// Kinematics of one station, in the world frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StationKinematics {
    /// Position of the shaft axis at the station \[m\].
    pub position: Vector3<f64>,
    /// Velocity of that point [m/s].
    pub velocity: Vector3<f64>,
    /// Rotation angle of the shaft section about the world z axis \[rad\] (unwrapped).
    pub angle: f64,
    /// Spin rate about the world z axis [rad/s].
    pub spin_rate: f64,
    /// Tilt of the shaft section: the horizontal part (x, y) of its unit axis in the world frame
    /// \[-\] (zero for the lumped shaft, whose sections stay upright; the segmented shaft's
    /// sections tilt with its bending).
    pub tilt: [f64; 2],
    /// The horizontal part (x, y) of the section's angular velocity in the world frame [rad/s]:
    /// its tilting rate (zero for the lumped shaft).
    pub tilt_rate: [f64; 2],
}

impl StationKinematics {
    /// Whether the section is tilted (a segmented shaft's bending; the lumped shaft's never is).
    #[inline]
    pub fn is_tilted(&self) -> bool {
        self.tilt[0] != 0.0 || self.tilt[1] != 0.0
    }

    /// The section's unit axis in the world frame.
    pub fn axis(&self) -> Vector3<f64> {
        let [x, y] = self.tilt;
        Vector3::new(x, y, (1.0 - x * x - y * y).max(0.0).sqrt())
    }

    /// The section's angular velocity in the world frame [rad/s]: the tilting rate and the spin
    /// rate about its axis (ω·axis = `spin_rate`).
    pub fn angular_velocity(&self) -> Vector3<f64> {
        let axis = self.axis();
        let [wx, wy] = self.tilt_rate;
        if axis.z <= 0.0 {
            return axis * self.spin_rate + Vector3::new(wx, wy, 0.0);
        }
        let wz = (self.spin_rate - wx * axis.x - wy * axis.y) / axis.z;
        Vector3::new(wx, wy, wz)
    }
}

impl StationKinematics {
    /// The section moved along its velocities for `dt` \[s\], the velocities held: the point by
    /// v dt, the spin angle by its rate, the axis turned by the angular velocity (first order).
    pub fn advanced(&self, dt: f64) -> Self {
        let axis = self.axis();
        let turned = axis + self.angular_velocity().cross(&axis) * dt;
        StationKinematics {
            position: self.position + self.velocity * dt,
            angle: self.angle + self.spin_rate * dt,
            tilt: if self.tilt == [0.0; 2] && self.tilt_rate == [0.0; 2] {
                self.tilt
            } else {
                [turned.x, turned.y]
            },
            ..*self
        }
    }
}

/// A force and a torque acting at a station, in the world frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench {
    /// Force at the station's axis point \[N\].
    pub force: Vector3<f64>,
    /// Torque about the station's axis point [N m].
    pub torque: Vector3<f64>,
}

impl Wrench {
    /// Adds a force `force` \[N\] acting at the world point `point` \[m\] to a wrench about the
    /// station's point `origin` \[m\].
    pub fn add_force_at(
        &mut self,
        origin: &Vector3<f64>,
        point: &Vector3<f64>,
        force: &Vector3<f64>,
    ) {
        self.force += force;
        self.torque += (point - origin).cross(force);
    }
}

/// Kinematics of all stations, indexed by `Station`.
pub type StationSet = [StationKinematics; STATION_COUNT];
/// Wrenches at all stations, indexed by `Station`.
pub type WrenchSet = [Wrench; STATION_COUNT];

/// Generalized forces of the lumped model, in the multibody's natural split:
/// a force on the disc centre, a torque on the disc's angle φ and a torque on the motor angle θ.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LumpedForces {
    /// Q_X, Q_Y, Q_Z \[N\].
    pub disc_force: Vector3<f64>,
    /// Q_φ [N m].
    pub disc_torque: f64,
    /// Q_θ at fixed φ [N m].
    pub motor_torque: f64,
}

/// The lumped shaft's kinematic map: the 5 coordinates → station kinematics, and its transpose.
///
/// Lateral: the static deflection shape of a pinned–pinned shaft under a load at the disc
/// (1 at the disc, `rub_screw_shape` at the rub screw, 0 at the bit and the motor). Axial and
/// torsional: everything below the disc moves with the disc (the bottom support holds the shaft
/// laterally only), the motor coupling with the motor.
#[derive(Clone, Copy, Debug)]
pub struct LumpedShaft {
    disc_height: f64,
    length: f64,
    rub_screw_height: f64,
    rub_screw_shape: f64,
}

impl LumpedShaft {
    /// The map for a rig.
    pub fn new(model: &RigModel) -> Self {
        let p = model.params();
        LumpedShaft {
            disc_height: p.disc.height,
            length: p.shaft.length,
            rub_screw_height: p.rub_screw.height,
            rub_screw_shape: model.rub_screw_shape,
        }
    }

    /// Station kinematics from the lumped coordinates.
    pub fn kinematics(&self, q: &LumpedState, out: &mut StationSet) {
        let ez = Vector3::z();
        out[Station::Motor as usize] = StationKinematics {
            position: ez * self.length,
            velocity: Vector3::zeros(),
            angle: q.theta,
            spin_rate: q.theta_rate,
            tilt: [0.0; 2],
            tilt_rate: [0.0; 2],
        };
        out[Station::Disc as usize] = StationKinematics {
            position: ez * self.disc_height + q.disc,
            velocity: q.disc_velocity,
            angle: q.phi,
            spin_rate: q.phi_rate,
            tilt: [0.0; 2],
            tilt_rate: [0.0; 2],
        };
        let s = self.rub_screw_shape;
        out[Station::RubScrew as usize] = StationKinematics {
            position: Vector3::new(s * q.disc.x, s * q.disc.y, self.rub_screw_height + q.disc.z),
            velocity: Vector3::new(
                s * q.disc_velocity.x,
                s * q.disc_velocity.y,
                q.disc_velocity.z,
            ),
            angle: q.phi,
            spin_rate: q.phi_rate,
            tilt: [0.0; 2],
            tilt_rate: [0.0; 2],
        };
        out[Station::Bit as usize] = StationKinematics {
            position: Vector3::new(0.0, 0.0, q.disc.z),
            velocity: Vector3::new(0.0, 0.0, q.disc_velocity.z),
            angle: q.phi,
            spin_rate: q.phi_rate,
            tilt: [0.0; 2],
            tilt_rate: [0.0; 2],
        };
    }

    /// Generalized forces from station wrenches (the transpose of `kinematics`, by virtual work).
    /// Lateral torques (tilting moments) have no lumped coordinate and do no work here.
    pub fn generalized_forces(&self, w: &WrenchSet) -> LumpedForces {
        let motor = &w[Station::Motor as usize];
        let disc = &w[Station::Disc as usize];
        let screw = &w[Station::RubScrew as usize];
        let bit = &w[Station::Bit as usize];
        let s = self.rub_screw_shape;
        LumpedForces {
            disc_force: disc.force
                + Vector3::new(s * screw.force.x, s * screw.force.y, screw.force.z)
                + Vector3::new(0.0, 0.0, bit.force.z),
            disc_torque: disc.torque.z + screw.torque.z + bit.torque.z,
            motor_torque: motor.torque.z,
        }
    }
}

/// Adds `b` to `a`, station by station.
pub fn add_wrenches(a: &mut WrenchSet, b: &WrenchSet) {
    for (w, e) in a.iter_mut().zip(b) {
        w.force += e.force;
        w.torque += e.torque;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets;

    /// Virtual work: Σ wrench·(station velocity) equals Q·q̇ for any state and wrenches.
    #[test]
    fn generalized_forces_are_the_transpose_of_the_kinematics() {
        let model = RigModel::new(presets::bench()).unwrap();
        let shaft = LumpedShaft::new(&model);
        let q = LumpedState {
            disc: Vector3::new(1e-4, -2e-4, 3e-5),
            disc_velocity: Vector3::new(0.3, -0.7, 0.11),
            theta: 1.0,
            theta_rate: 13.0,
            phi: 1.1,
            phi_rate: 17.0,
        };
        let mut st = StationSet::default();
        shaft.kinematics(&q, &mut st);
        let mut w = WrenchSet::default();
        for (i, wr) in w.iter_mut().enumerate() {
            let f = i as f64 + 1.0;
            wr.force = Vector3::new(1.5 * f, -0.5 * f, 0.25 * f);
            wr.torque = Vector3::new(0.1, 0.2, 0.7 * f);
        }
        let power_stations: f64 = st
            .iter()
            .zip(&w)
            .map(|(k, wr)| wr.force.dot(&k.velocity) + wr.torque.z * k.spin_rate)
            .sum();
        let g = shaft.generalized_forces(&w);
        let power_q = g.disc_force.dot(&q.disc_velocity)
            + g.disc_torque * q.phi_rate
            + g.motor_torque * q.theta_rate;
        assert!((power_stations - power_q).abs() < 1e-12 * power_q.abs().max(1.0));
    }
}
