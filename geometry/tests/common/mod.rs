//! The presets' dimensions, shared by the geometry tests (twin/src/presets.rs;
//! `twin/tests/contact_forces.rs` checks that they still agree).

use geometry::{RigDimensions, TankKind};

/// The bench rig's dimensions.
pub fn bench() -> RigDimensions {
    RigDimensions {
        shaft_length: 0.56,
        shaft_radius: 0.005,
        disc_radius: 0.0375,
        disc_thickness: 0.035,
        disc_height: 0.28,
        casing_clearance: 5.0e-3,
        casing_length: 0.045,
        rub_screw_height: 0.24,
        rub_screw_angle: 0.0,
        rub_screw_clearance: 1.5e-3,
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

/// The paper's rig's dimensions.
pub fn paper() -> RigDimensions {
    RigDimensions {
        shaft_length: 0.57,
        shaft_radius: 0.005,
        disc_radius: 0.15,
        disc_thickness: 0.025,
        disc_height: 0.285,
        casing_clearance: 20.0e-6,
        casing_length: 0.05,
        rub_screw_height: 0.24,
        rub_screw_angle: 0.0,
        rub_screw_clearance: 1.0e-3,
        tank_kind: TankKind::Cylindrical,
        tank_width: 0.3,
        tank_breadth: 0.3,
        tank_height: 0.30,
        tank_floor: -0.06,
        rock_side: 0.08,
        rock_height: 0.04,
        rock_gap: 0.002,
    }
}
