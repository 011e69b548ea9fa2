//! Contact geometry of the drill-string rig, in parry3d-f64: the shapes built from the rig's
//! dimensions and their poses in the world frame.
//!
//! World frame: origin on the shaft axis at the bottom support, z up along the undeflected shaft.
//! parry's `Cylinder` has its axis along its local y: shapes whose axis is the shaft's are turned
//! by π/2 about x (`world_from_*` poses include that turn).
//!
//! This crate knows nothing of dynamics: the twin hands it dimensions and poses and reads shapes
//! (for drawing and, with the contact issue, for contact queries).

pub mod contact;
pub use contact::{BodyState, Contact};

use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::shape::{Ball, Cuboid, Cylinder};
use std::f64::consts::FRAC_PI_2;

/// Radius of the rub screw's rounded tip \[m\] (an M6 screw).
pub const RUB_SCREW_TIP_RADIUS: f64 = 3.0e-3;
/// Length of the rub screw's body drawn behind the tip \[m\].
pub const RUB_SCREW_LENGTH: f64 = 0.03;

/// Shape of the tank.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TankKind {
    /// Upright cylinder of radius `width`.
    Cylindrical,
    /// Box of `width` (x) × `breadth` (y).
    Rectangular,
}

/// The dimensions the geometry is built from [m, rad].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigDimensions {
    /// Shaft length between the supports \[m\].
    pub shaft_length: f64,
    /// Shaft radius \[m\].
    pub shaft_radius: f64,
    /// Disc outer radius \[m\].
    pub disc_radius: f64,
    /// Disc thickness \[m\].
    pub disc_thickness: f64,
    /// Height of the disc's mid-plane \[m\].
    pub disc_height: f64,
    /// Radial clearance of the casing bore around the disc \[m\].
    pub casing_clearance: f64,
    /// Axial length of the casing ring \[m\].
    pub casing_length: f64,
    /// Height of the rub screw's axis \[m\].
    pub rub_screw_height: f64,
    /// Direction of the rub screw from the shaft axis in the x–y plane \[rad\].
    pub rub_screw_angle: f64,
    /// Clearance between the screw tip and the shaft surface at rest \[m\]; negative when the screw
    /// is turned in past the shaft's undeflected surface (it must stay short of the axis).
    pub rub_screw_clearance: f64,
    /// Tank shape.
    pub tank_kind: TankKind,
    /// Tank radius (cylinder) or x length (box) \[m\].
    pub tank_width: f64,
    /// Tank y length (box) \[m\].
    pub tank_breadth: f64,
    /// Tank inner height \[m\].
    pub tank_height: f64,
    /// Height of the tank floor \[m\].
    pub tank_floor: f64,
    /// Side of the square rock sample \[m\].
    pub rock_side: f64,
    /// Height of the rock sample \[m\].
    pub rock_height: f64,
    /// Gap between the bit and the rock's top face at rest \[m\].
    pub rock_gap: f64,
}

/// Geometry that does not fit together.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum GeometryError {
    /// A part lies outside, or cuts through, another.
    #[error("scenario field `{field}` = {value} m: {allowed}")]
    DoesNotFit {
        field: &'static str,
        value: f64,
        allowed: String,
        /// The other fields of the relation, with their values \[m\]: the one a scenario wrote
        /// is the one to name.
        also: Vec<(&'static str, f64)>,
    },
}

/// The rig's shapes.
#[derive(Clone, Debug)]
pub struct RigGeometry {
    /// The dimensions.
    pub dims: RigDimensions,
    /// The disc (axis along its local y).
    pub disc: Cylinder,
    /// The casing bore's radius \[m\]: R_disc + δ. A bore has no parry primitive; its contact query
    /// (the contact issue) works on this radius exactly.
    pub casing_bore_radius: f64,
    /// The rub screw's rounded tip.
    pub rub_screw_tip: Ball,
    /// The rock sample.
    pub rock: Cuboid,
}

/// Thickness of the tank's walls as drawn and as parry shapes \[m\].
pub const TANK_WALL_THICKNESS: f64 = 0.01;

/// The tank's side walls as parry shapes: for a rectangular tank, four plates (`Cuboid`s of
/// `TANK_WALL_THICKNESS`, their inner faces at x = ±width/2 and y = ±breadth/2, over the tank's
/// height) with their poses; a cylindrical tank has none (its wall is a bore of radius W, which
/// parry cannot represent as a convex shape; [`RigGeometry::tank_wall_contact`] queries it
/// exactly).
pub fn tank_wall_plates(dims: &RigDimensions) -> Vec<(Pose, Cuboid)> {
    match dims.tank_kind {
        TankKind::Cylindrical => Vec::new(),
        TankKind::Rectangular => {
            let (hx, hy) = (0.5 * dims.tank_width, 0.5 * dims.tank_breadth);
            let t = 0.5 * TANK_WALL_THICKNESS;
            let (hz, zc) = (
                0.5 * dims.tank_height,
                dims.tank_floor + 0.5 * dims.tank_height,
            );
            let along_y = Cuboid::new(Vector::new(t, hy + 2.0 * t, hz));
            let along_x = Cuboid::new(Vector::new(hx + 2.0 * t, t, hz));
            [
                (Vector::new(hx + t, 0.0, zc), along_y),
                (Vector::new(-hx - t, 0.0, zc), along_y),
                (Vector::new(0.0, hy + t, zc), along_x),
                (Vector::new(0.0, -hy - t, zc), along_x),
            ]
            .into_iter()
            .map(|(centre, plate)| (Pose::from_translation(centre), plate))
            .collect()
        }
    }
}

impl RigGeometry {
    /// Builds and checks the geometry.
    pub fn new(dims: RigDimensions) -> Result<Self, GeometryError> {
        let d = &dims;
        let tank_half_x = match d.tank_kind {
            TankKind::Cylindrical => d.tank_width,
            TankKind::Rectangular => 0.5 * d.tank_width.min(d.tank_breadth),
        };
        let casing_outer = d.disc_radius + d.casing_clearance;
        if casing_outer >= tank_half_x {
            return Err(GeometryError::DoesNotFit {
                field: "casing.clearance",
                value: d.casing_clearance,
                allowed: format!(
                    "the casing bore (R_disc + δ = {casing_outer:.6} m) must fit in the tank ({tank_half_x:.6} m from the axis)"
                ),
                also: vec![
                    ("tank.width", d.tank_width),
                    ("tank.breadth", d.tank_breadth),
                    ("disc.radius", d.disc_radius),
                ],
            });
        }
        if d.shaft_radius + d.rub_screw_clearance <= 0.0 {
            return Err(GeometryError::DoesNotFit {
                field: "rub_screw.clearance",
                value: d.rub_screw_clearance,
                allowed: format!(
                    "the screw tip must not pass the shaft axis: clearance > −r_s = {} m",
                    -d.shaft_radius
                ),
                also: vec![],
            });
        }
        let screw_reach =
            d.shaft_radius + d.rub_screw_clearance + 2.0 * RUB_SCREW_TIP_RADIUS + RUB_SCREW_LENGTH;
        if screw_reach >= tank_half_x {
            return Err(GeometryError::DoesNotFit {
                field: "rub_screw.clearance",
                value: d.rub_screw_clearance,
                allowed: format!(
                    "the rub screw (reaching {screw_reach:.6} m from the axis) must fit in the tank ({tank_half_x:.6} m from the axis)"
                ),
                also: vec![("tank.width", d.tank_width), ("tank.breadth", d.tank_breadth)],
            });
        }
        let disc_low = d.disc_height - 0.5 * d.disc_thickness;
        let disc_high = d.disc_height + 0.5 * d.disc_thickness;
        if disc_low <= 0.0 || disc_high >= d.shaft_length {
            return Err(GeometryError::DoesNotFit {
                field: "disc.height",
                value: d.disc_height,
                allowed: format!(
                    "the disc ({} m thick) must lie between the supports (0, {} m)",
                    d.disc_thickness, d.shaft_length
                ),
                also: vec![
                    ("shaft.length", d.shaft_length),
                    ("disc.thickness", d.disc_thickness),
                ],
            });
        }
        let rock_bottom = -d.rock_gap - d.rock_height;
        if rock_bottom < d.tank_floor {
            return Err(GeometryError::DoesNotFit {
                field: "rock.height",
                value: d.rock_height,
                allowed: format!(
                    "the rock (gap + height = {} m) must stand on or above the tank floor at {} m",
                    d.rock_gap + d.rock_height,
                    d.tank_floor
                ),
                also: vec![("rock.gap", d.rock_gap), ("tank.floor", d.tank_floor)],
            });
        }
        Ok(RigGeometry {
            disc: Cylinder::new(0.5 * d.disc_thickness, d.disc_radius),
            casing_bore_radius: casing_outer,
            rub_screw_tip: Ball::new(RUB_SCREW_TIP_RADIUS),
            rock: Cuboid::new(Vector::new(
                0.5 * d.rock_side,
                0.5 * d.rock_side,
                0.5 * d.rock_height,
            )),
            dims,
        })
    }

    /// Pose of the disc shape for a disc centre at `centre_in_world` turned by `angle` about z.
    pub fn world_from_disc(&self, centre_in_world: Vector, angle: f64) -> Pose {
        Pose::from_parts(
            centre_in_world,
            Rotation::from_rotation_z(angle) * Rotation::from_rotation_x(FRAC_PI_2),
        )
    }

    /// Centre of the rub screw's tip ball at rest \[m\].
    pub fn rub_screw_tip_in_world(&self) -> Vector {
        let d = &self.dims;
        let r = d.shaft_radius + d.rub_screw_clearance + RUB_SCREW_TIP_RADIUS;
        Vector::new(
            r * d.rub_screw_angle.cos(),
            r * d.rub_screw_angle.sin(),
            d.rub_screw_height,
        )
    }

    /// Centre of the rock sample \[m\].
    pub fn rock_in_world(&self) -> Vector {
        let d = &self.dims;
        Vector::new(0.0, 0.0, -d.rock_gap - 0.5 * d.rock_height)
    }

    /// Centre of the tank's volume \[m\].
    pub fn tank_centre_in_world(&self) -> Vector {
        let d = &self.dims;
        Vector::new(0.0, 0.0, d.tank_floor + 0.5 * d.tank_height)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dims() -> RigDimensions {
        RigDimensions {
            shaft_length: 0.56,
            shaft_radius: 0.005,
            disc_radius: 0.0375,
            disc_thickness: 0.035,
            disc_height: 0.28,
            casing_clearance: 5e-3,
            casing_length: 0.045,
            rub_screw_height: 0.24,
            rub_screw_angle: 0.0,
            rub_screw_clearance: 1e-3,
            tank_kind: TankKind::Rectangular,
            tank_width: 0.845,
            tank_breadth: 0.25,
            tank_height: 0.25,
            tank_floor: -0.06,
            rock_side: 0.08,
            rock_height: 0.04,
            rock_gap: 0.002,
        }
    }

    #[test]
    fn disc_pose_turns_the_cylinder_axis_onto_the_shaft() {
        let g = RigGeometry::new(dims()).unwrap();
        let pose = g.world_from_disc(Vector::new(0.0, 0.0, 0.28), 0.3);
        let axis = pose.rotation * Vector::Y;
        assert!((axis - Vector::Z).length() < 1e-15);
    }

    #[test]
    fn tip_sits_at_its_clearance_from_the_shaft() {
        let g = RigGeometry::new(dims()).unwrap();
        let tip = g.rub_screw_tip_in_world();
        let gap = tip.truncate().length() - RUB_SCREW_TIP_RADIUS - 0.005;
        assert!((gap - 1e-3).abs() < 1e-15);
    }

    #[test]
    fn parts_that_do_not_fit_are_named() {
        let mut d = dims();
        d.rock_height = 0.1;
        let e = RigGeometry::new(d).unwrap_err();
        assert!(e.to_string().contains("rock.height"));
        let mut d = dims();
        d.casing_clearance = 0.2;
        assert!(RigGeometry::new(d)
            .unwrap_err()
            .to_string()
            .contains("casing.clearance"));
    }
}
