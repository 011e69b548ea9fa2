//! The 3-D frames of a run, chunk by chunk: the disc's pose, the shaft, the sloshing surface and
//! the orbit trail, at `FRAME_RATE` frames per simulated second (and the run's last sample).

use crate::common::{f32x3, log_orbit_origin, rgb, time_column, RecResult};
use crate::run::{FRAME_RATE, TRAIL_S};
use rerun::RecordingStream;
use std::collections::VecDeque;
use twin::model::RunSpec;
use twin::signals::Signals;

/// One frame's drawing.
struct Frame {
    t: f64,
    world_from_disc: [f32; 3],
    spin: rerun::Quaternion,
    shaft: Vec<[f32; 3]>,
    trail: Vec<[f32; 3]>,
    now: [f32; 3],
    surface: Option<Vec<Vec<[f32; 3]>>>,
}

/// The sloshing free surface's drawing: rings and diameters on the cylindrical tank.
struct Surface {
    shape: twin::fluid::SurfaceShape,
    level: f64,
    /// Lines of (r, angle) points.
    lines: Vec<Vec<(f64, f64)>>,
}

impl Surface {
    /// Rings at a third, two thirds and the whole tank radius `w`, and four diameters.
    fn new(w: f64, depth: f64, level: f64, modes: usize) -> Self {
        let tau = std::f64::consts::TAU;
        let mut lines: Vec<Vec<(f64, f64)>> = [1.0 / 3.0, 2.0 / 3.0, 1.0]
            .iter()
            .map(|&f| (0..=48).map(|j| (f * w, tau * j as f64 / 48.0)).collect())
            .collect();
        for k in 0..4 {
            let t = tau * k as f64 / 8.0;
            lines.push(
                (0..=24)
                    .map(|j| {
                        let u = -1.0 + 2.0 * j as f64 / 24.0;
                        (u.abs() * w, if u < 0.0 { t + 0.5 * tau } else { t })
                    })
                    .collect(),
            );
        }
        Surface {
            shape: twin::fluid::SurfaceShape::new(w, depth, modes),
            level,
            lines,
        }
    }
}

/// What the frames need between chunks: the magnification, the trail of the last `TRAIL_S`.
pub(super) struct Frames {
    /// A frame every this many samples.
    every: usize,
    trail_samples: usize,
    stride: usize,
    scale: f64,
    disc_height: f64,
    rub_screw_height: f64,
    rub_screw_shape: f64,
    shaft_length: f64,
    /// The first sample's Z \[m\]: the magnification applies to the motion about it.
    z0: Option<f64>,
    /// Index of the next sample.
    next: usize,
    /// The orbit's last `trail_samples + 1` points (X, Y, Z − Z₀) \[m\].
    trail: VecDeque<[f64; 3]>,
    /// The run's last sample when it is not on the frame grid, drawn at the end.
    last: Option<Frame>,
    /// A cylindrical tank's radius, liquid depth and free-surface height \[m\].
    tank: Option<(f64, f64, f64)>,
    /// Its surface's drawing, made at the first sample with sloshing modes.
    surface: Option<Surface>,
    shaft_radius: f64,
    styled: bool,
}

impl Frames {
    pub fn new(spec: &RunSpec, sample_dt: f64, scale: f64) -> Self {
        let every = if sample_dt > 0.0 {
            ((1.0 / FRAME_RATE) / sample_dt).round().max(1.0) as usize
        } else {
            1
        };
        let trail_samples = ((TRAIL_S / sample_dt.max(f64::MIN_POSITIVE)).round() as usize).max(1);
        let p = spec.rig().params();
        let cylindrical = p.tank.shape == twin::params::TankShape::Cylindrical;
        let tank = cylindrical.then(|| (p.tank.width, twin::fluid::depth(p), p.fluid.level));
        Frames {
            every,
            trail_samples,
            // The trail is drawn from at most ~400 points per frame.
            stride: (trail_samples / 400).max(1),
            scale,
            disc_height: p.disc.height,
            rub_screw_height: p.rub_screw.height,
            rub_screw_shape: spec.rig().rub_screw_shape(),
            shaft_length: p.shaft.length,
            z0: None,
            next: 0,
            trail: VecDeque::with_capacity(trail_samples + 1),
            last: None,
            tank,
            surface: None,
            shaft_radius: 0.5 * p.shaft.diameter,
            styled: false,
        }
    }

    /// Draws the frames among the chunk's samples.
    pub fn log(&mut self, rec: &RecordingStream, s: &Signals) -> RecResult {
        if s.is_empty() {
            return Ok(());
        }
        if !self.styled {
            self.style(rec)?;
        }
        let z0 = *self.z0.get_or_insert(s.z[0]);
        if self.surface.is_none() && !s.slosh.is_empty() {
            if let Some((w, h, level)) = self.tank {
                self.surface = Some(Surface::new(w, h, level, s.slosh.len() / 2));
                rec.log_static(
                    "/rig/water/surface",
                    &rerun::LineStrips3D::update_fields()
                        .with_radii([0.003f32])
                        .with_colors([rgb(170, 220, 255)]),
                )?;
            }
        }
        let mut frames = Vec::new();
        for k in 0..s.len() {
            if self.trail.len() == self.trail_samples + 1 {
                self.trail.pop_front();
            }
            self.trail.push_back([s.x[k], s.y[k], s.z[k] - z0]);
            let index = self.next + k;
            let on_grid = index.is_multiple_of(self.every);
            if on_grid {
                frames.push(self.frame(s, k, z0));
            }
            if k + 1 == s.len() {
                self.last = (!on_grid).then(|| self.frame(s, k, z0));
            }
        }
        self.next += s.len();
        send(rec, &frames)
    }

    /// Draws the run's last sample when it fell between frames.
    pub fn log_last(&mut self, rec: &RecordingStream) -> RecResult {
        match self.last.take() {
            Some(frame) => send(rec, &[frame]),
            None => Ok(()),
        }
    }

    fn style(&mut self, rec: &RecordingStream) -> RecResult {
        self.styled = true;
        rec.log_static(
            "/orbit/disc",
            &rerun::LineStrips3D::update_fields()
                .with_colors([rgb(40, 120, 220)])
                .with_radii([rerun::Radius::new_ui_points(1.5)]),
        )?;
        rec.log_static(
            "/orbit/disc/now",
            &rerun::Points3D::update_fields()
                .with_colors([rgb(220, 50, 50)])
                .with_radii([rerun::Radius::new_ui_points(5.0)]),
        )?;
        log_orbit_origin(rec, "rest")?;
        rec.log_static(
            "/rig/shaft",
            &rerun::LineStrips3D::update_fields()
                .with_radii([self.shaft_radius as f32])
                .with_colors([rgb(80, 80, 90)]),
        )?;
        Ok(())
    }

    /// Sample `k`'s frame; the trail ends at it.
    fn frame(&self, s: &Signals, k: usize, z0: f64) -> Frame {
        let scale = self.scale;
        // Drawn in millimetres (the view says so): a 3-D view frames a metre-scale scene better
        // than a micrometre one. The signals stay in metres.
        let mm = |p: &[f64; 3]| f32x3([1e3 * p[0], 1e3 * p[1], 1e3 * p[2]]);
        let n = self.trail.len();
        let first = n.saturating_sub(self.trail_samples + 1);
        let mut trail: Vec<[f32; 3]> = (first..n)
            .step_by(self.stride)
            .map(|i| mm(&self.trail[i]))
            .collect();
        if !(n - 1 - first).is_multiple_of(self.stride) {
            trail.push(mm(&self.trail[n - 1]));
        }
        // Axially, the magnification applies to the motion about the start (the static sag is
        // drawn at true scale): a ×1000 view must not move the disc by a thousand times its sag.
        let dz = s.z[k] - z0;
        let z_drawn = z0 + scale * dz;
        let (x, y) = (scale * s.x[k], scale * s.y[k]);
        let half = 0.5 * s.phi[k];
        let shaft = match s.shaft_nodes.get(k) {
            // The segmented shaft's nodes, deflections magnified like the disc's; node heights
            // follow the axial motion like the disc's.
            Some(nodes) => nodes
                .iter()
                .map(|n| f32x3([scale * n[0], scale * n[1], n[2] - dz + z_drawn - z0]))
                .collect(),
            // The lumped shaft's static shape through the rub screw's station and the disc.
            None => vec![
                [0.0, 0.0, z_drawn as f32],
                f32x3([
                    self.rub_screw_shape * x,
                    self.rub_screw_shape * y,
                    self.rub_screw_height + z_drawn,
                ]),
                f32x3([x, y, self.disc_height + z_drawn]),
                [0.0, 0.0, self.shaft_length as f32],
            ],
        };
        let surface = self
            .surface
            .as_ref()
            .filter(|_| !s.slosh.is_empty())
            .map(|w| {
                let q: Vec<[f64; 2]> = (0..s.slosh.len() / 2)
                    .map(|m| [s.slosh[2 * m][k], s.slosh[2 * m + 1][k]])
                    .collect();
                w.lines
                    .iter()
                    .map(|line| {
                        line.iter()
                            .map(|&(r, a)| {
                                let eta = w.shape.elevation(&q, r, a);
                                f32x3([r * a.cos(), r * a.sin(), w.level + scale * eta])
                            })
                            .collect()
                    })
                    .collect()
            });
        Frame {
            t: s.time[k],
            world_from_disc: f32x3([x, y, self.disc_height + z_drawn]),
            spin: rerun::Quaternion::from_xyzw([0.0, 0.0, half.sin() as f32, half.cos() as f32]),
            shaft,
            now: mm(&[s.x[k], s.y[k], dz]),
            trail,
            surface,
        }
    }
}

/// Sends frames as columns, one row per frame.
fn send(rec: &RecordingStream, frames: &[Frame]) -> RecResult {
    if frames.is_empty() {
        return Ok(());
    }
    let times = || time_column(frames.iter().map(|f| f.t));
    let n = frames.len();
    rec.send_columns(
        "/rig/disc",
        [times()],
        rerun::Transform3D::update_fields()
            .with_many_translation(frames.iter().map(|f| f.world_from_disc))
            .with_many_quaternion(frames.iter().map(|f| f.spin))
            .columns_of_unit_batches()?,
    )?;
    rec.send_columns(
        "/rig/shaft",
        [times()],
        rerun::LineStrips3D::update_fields()
            .with_strips(frames.iter().map(|f| f.shaft.clone()))
            .columns(std::iter::repeat_n(1, n))?,
    )?;
    rec.send_columns(
        "/orbit/disc",
        [times()],
        rerun::LineStrips3D::update_fields()
            .with_strips(frames.iter().map(|f| f.trail.clone()))
            .columns(std::iter::repeat_n(1, n))?,
    )?;
    rec.send_columns(
        "/orbit/disc/now",
        [times()],
        rerun::Points3D::update_fields()
            .with_positions(frames.iter().map(|f| f.now))
            .columns(std::iter::repeat_n(1, n))?,
    )?;
    let surfaces: Vec<&Vec<Vec<[f32; 3]>>> =
        frames.iter().filter_map(|f| f.surface.as_ref()).collect();
    if surfaces.len() == n {
        let per_frame = surfaces[0].len();
        rec.send_columns(
            "/rig/water/surface",
            [times()],
            rerun::LineStrips3D::update_fields()
                .with_strips(surfaces.into_iter().flatten().cloned())
                .columns(std::iter::repeat_n(per_frame, n))?,
        )?;
    }
    Ok(())
}
