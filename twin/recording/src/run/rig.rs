//! The rig in 3-D: the static parts, the shaft and disc in motion, the water and its sloshing surface.

use crate::common::{f32x3, rgb, RecResult};
use geometry::{RigGeometry, TankKind, RUB_SCREW_LENGTH, RUB_SCREW_TIP_RADIUS};
use rerun::RecordingStream;
use twin::model::RunSpec;

/// The rig at rest; the casing's clearance and the rub screw's gap drawn magnified by `scale`
/// like the deflections.
pub(super) fn log_rig_static(
    rec: &RecordingStream,
    spec: &RunSpec,
    g: &RigGeometry,
    scale: f64,
) -> RecResult {
    let d = &g.dims;
    let tank_centre = g.tank_centre_in_world();
    let water_blue = rgb(90, 150, 220);
    match d.tank_kind {
        TankKind::Rectangular => rec.log_static(
            "/rig/tank",
            &rerun::Boxes3D::from_centers_and_half_sizes(
                [f32x3(tank_centre.to_array())],
                [[
                    0.5 * d.tank_width as f32,
                    0.5 * d.tank_breadth as f32,
                    0.5 * d.tank_height as f32,
                ]],
            )
            .with_colors([water_blue])
            .with_fill_mode(rerun::FillMode::MajorWireframe),
        )?,
        TankKind::Cylindrical => rec.log_static(
            "/rig/tank",
            &rerun::Cylinders3D::from_lengths_and_radii(
                [d.tank_height as f32],
                [d.tank_width as f32],
            )
            .with_centers([f32x3(tank_centre.to_array())])
            .with_colors([water_blue])
            .with_fill_mode(rerun::FillMode::MajorWireframe),
        )?,
    }
    let fluid = &spec.rig().params().fluid;
    if fluid.medium == twin::params::Medium::Water {
        // The liquid from the tank floor to the free surface, translucent.
        let depth = (fluid.level - d.tank_floor) as f32;
        let centre = [
            tank_centre.x as f32,
            tank_centre.y as f32,
            d.tank_floor as f32 + 0.5 * depth,
        ];
        let water = rerun::Color::from_unmultiplied_rgba(90, 150, 220, 50);
        match d.tank_kind {
            TankKind::Rectangular => rec.log_static(
                "/rig/water",
                &rerun::Boxes3D::from_centers_and_half_sizes(
                    [centre],
                    [[
                        0.5 * d.tank_width as f32,
                        0.5 * d.tank_breadth as f32,
                        0.5 * depth,
                    ]],
                )
                .with_colors([water])
                .with_fill_mode(rerun::FillMode::Solid),
            )?,
            TankKind::Cylindrical => rec.log_static(
                "/rig/water",
                &rerun::Cylinders3D::from_lengths_and_radii([depth], [d.tank_width as f32])
                    .with_centers([centre])
                    .with_colors([water])
                    .with_fill_mode(rerun::FillMode::Solid),
            )?,
        }
    }
    let rock = g.rock_in_world();
    let h = g.rock.half_extents;
    rec.log_static(
        "/rig/rock",
        &rerun::Boxes3D::from_centers_and_half_sizes(
            [f32x3(rock.to_array())],
            [f32x3(h.to_array())],
        )
        .with_colors([rgb(140, 130, 120)])
        .with_fill_mode(rerun::FillMode::Solid),
    )?;
    rec.log_static(
        "/rig/casing",
        &rerun::Cylinders3D::from_lengths_and_radii(
            [d.casing_length as f32],
            [(d.disc_radius + scale * d.casing_clearance) as f32],
        )
        .with_centers([[0.0, 0.0, d.disc_height as f32]])
        .with_colors([rgb(200, 200, 200)])
        .with_fill_mode(rerun::FillMode::MajorWireframe),
    )?;
    // The rub screw: its body along the radial direction behind the tip.
    let tip = g.rub_screw_tip_in_world();
    let [tip_x, tip_y, tip_z] = super::contacts::magnified(
        [tip.x, tip.y, tip.z],
        d.shaft_radius + RUB_SCREW_TIP_RADIUS,
        scale,
    );
    let dir = [d.rub_screw_angle.cos(), d.rub_screw_angle.sin()];
    let body_centre = [
        tip_x + dir[0] * (RUB_SCREW_TIP_RADIUS + 0.5 * RUB_SCREW_LENGTH),
        tip_y + dir[1] * (RUB_SCREW_TIP_RADIUS + 0.5 * RUB_SCREW_LENGTH),
        tip_z,
    ];
    rec.log_static(
        "/rig/rub_screw",
        &rerun::Capsules3D::from_lengths_and_radii(
            [RUB_SCREW_LENGTH as f32],
            [RUB_SCREW_TIP_RADIUS as f32],
        )
        .with_translations([f32x3([
            body_centre[0] - dir[0] * 0.5 * RUB_SCREW_LENGTH,
            body_centre[1] - dir[1] * 0.5 * RUB_SCREW_LENGTH,
            body_centre[2],
        ])])
        .with_rotation_axis_angles([rerun::RotationAxisAngle::new(
            [-(dir[1] as f32), dir[0] as f32, 0.0],
            rerun::Angle::from_radians(std::f32::consts::FRAC_PI_2),
        )])
        .with_colors([rgb(220, 170, 60)]),
    )?;
    rec.log_static(
        "/rig/supports",
        &rerun::Points3D::new([[0.0, 0.0, 0.0], [0.0, 0.0, d.shaft_length as f32]])
            .with_radii([0.006])
            .with_colors([rgb(60, 60, 60)])
            .with_labels(["bottom support", "motor coupling"]),
    )?;
    rec.log_static(
        "/rig/disc/body",
        &rerun::Cylinders3D::from_lengths_and_radii(
            [d.disc_thickness as f32],
            [d.disc_radius as f32],
        )
        .with_colors([rgb(120, 140, 170)])
        .with_fill_mode(rerun::FillMode::Solid),
    )?;
    let [ex, ey] = spec.rig().imbalance_offset();
    let marker = if ex.hypot(ey) > 0.0 {
        let r = d.disc_radius * 0.8 / ex.hypot(ey);
        [ex * r, ey * r, 0.5 * d.disc_thickness]
    } else {
        [0.8 * d.disc_radius, 0.0, 0.5 * d.disc_thickness]
    };
    rec.log_static(
        "/rig/disc/imbalance",
        &rerun::Points3D::new([f32x3(marker)])
            .with_radii([(0.1 * d.disc_radius) as f32])
            .with_colors([rgb(220, 50, 50)])
            .with_labels(["m_u"]),
    )?;
    Ok(())
}
