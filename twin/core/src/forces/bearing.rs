//! The segmented shaft's bottom bearing: a lateral spring k_b and damper c_b holding the bottom
//! node (the bit station, z = 0) on the axis. The lumped shaft's map pins its ends exactly and
//! needs none; the segmented multibody, a tree hanging from the motor, cannot close that loop.

use super::ForceElement;
use crate::model::RigModel;
use crate::stations::{Station, StationSet, WrenchSet};
use nalgebra::Vector3;

/// The bottom bearing, along the fixed axes x and y.
pub struct Bearing {
    /// [k_b,xx, k_b,yy] [N/m].
    stiffness: [f64; 2],
    /// [c_b,xx, c_b,yy] [N s/m].
    damping: [f64; 2],
}

impl Bearing {
    /// The bottom bearing of a rig (`shaft.bearing_stiffness`, `shaft.bearing_damping` and
    /// their `_y`).
    pub fn new(model: &RigModel) -> Self {
        let b = model.params().shaft.bottom_bearing();
        Bearing {
            stiffness: b.stiffness,
            damping: b.damping,
        }
    }
}

impl ForceElement for Bearing {
    fn name(&self) -> &'static str {
        "bearing"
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
        let k = &stations[Station::Bit as usize];
        let ([kx, ky], [cx, cy]) = (self.stiffness, self.damping);
        wrenches[Station::Bit as usize].force += Vector3::new(
            -kx * k.position.x - cx * k.velocity.x,
            -ky * k.position.y - cy * k.velocity.y,
            0.0,
        );
    }

    fn dissipation(&self, _t: f64, stations: &StationSet, _: &[f64]) -> f64 {
        let v = stations[Station::Bit as usize].velocity;
        self.damping[0] * v.x * v.x + self.damping[1] * v.y * v.y
    }

    fn potential_energy(&self, _t: f64, stations: &StationSet, _: &[f64]) -> f64 {
        let p = stations[Station::Bit as usize].position;
        0.5 * (self.stiffness[0] * p.x * p.x + self.stiffness[1] * p.y * p.y)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
    use super::*;
    use crate::model::RunSpec;
    use crate::stations::{StationKinematics, WrenchSet};
    use crate::{ModelKind, Scenario};

    /// A bearing that differs along x and y: its force is −∇ of its potential energy (central
    /// differences, measured 5.9e-12 relative) plus the damping, whose power is −`dissipation`
    /// (to round-off); along x the x figures, along y the y ones.
    #[test]
    fn an_anisotropic_bearing_pushes_down_its_own_potential() {
        let text =
            "preset = \"bench\"\n[shaft]\nbearing_stiffness = 3e7\nbearing_stiffness_y = 7e7\n\
                    bearing_damping = 20.0\nbearing_damping_y = 50.0\n\
                    [simulation]\nmodel = \"segmented\"\ndt = 1e-5\n";
        let scenario = Scenario::from_toml(text, "test", "test").unwrap();
        let spec = RunSpec::new(&scenario, Some(ModelKind::Segmented)).unwrap();
        let bearing = Bearing::new(spec.rig());
        let bit = Station::Bit as usize;
        let at = |x: f64, y: f64, vx: f64, vy: f64| {
            let mut s = StationSet::default();
            s[bit] = StationKinematics {
                position: Vector3::new(x, y, 0.0),
                velocity: Vector3::new(vx, vy, 0.0),
                ..StationKinematics::default()
            };
            s
        };
        let force = |s: &StationSet| {
            let mut w = WrenchSet::default();
            bearing.apply(0.0, s, &[], &mut w, &mut Vec::new(), &mut []);
            w[bit].force
        };
        let (x, y, h) = (2e-5, -3e-5, 1e-9);
        let still = force(&at(x, y, 0.0, 0.0));
        let energy = |x, y| bearing.potential_energy(0.0, &at(x, y, 0.0, 0.0), &[]);
        let gradient = [
            (energy(x + h, y) - energy(x - h, y)) / (2.0 * h),
            (energy(x, y + h) - energy(x, y - h)) / (2.0 * h),
        ];
        assert!(
            (still.x + gradient[0]).abs() < 6e-11 * still.x.abs(),
            "{still} {gradient:?}"
        );
        assert!(
            (still.y + gradient[1]).abs() < 6e-11 * still.y.abs(),
            "{still} {gradient:?}"
        );
        assert!((still.x + 3e7 * x).abs() < 1e-9 && (still.y + 7e7 * y).abs() < 1e-9);
        let (vx, vy) = (0.4, -0.7);
        let moving = at(x, y, vx, vy);
        let damping = force(&moving) - still;
        let power = damping.x * vx + damping.y * vy;
        let dissipation = bearing.dissipation(0.0, &moving, &[]);
        assert!(
            (power + dissipation).abs() < 1e-12 * dissipation,
            "{power} {dissipation}"
        );
        assert!((dissipation - (20.0 * vx * vx + 50.0 * vy * vy)).abs() < 1e-12 * dissipation);
    }
}
