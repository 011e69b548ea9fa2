//! The contacts, chunk by chunk: forces, state, and the contact points with force arrows.

use crate::common::{f32x3, rgb, send_scalars, style_series, time_column, RecResult};
use crate::run::FRAME_RATE;
use rerun::RecordingStream;
use twin::model::RunSpec;
use twin::signals::{RubSignals, Signals};

/// Longest contact-force arrow drawn \[m\]: an arrow of force F is `ARROW_LENGTH · F/(F + F_u)`
/// long, F_u = m_u e Ω² the imbalance's force at the drive's top speed (at least 1 N), so that
/// arrows grow with the force and never leave the view.
pub const ARROW_LENGTH: f64 = 0.05;

/// What the contacts need between chunks.
pub(super) struct Contacts {
    /// Samples per 3-D frame: at most one arrow per frame.
    every: usize,
    /// F_u \[N\].
    reference_force: f64,
    scale: f64,
    /// The radii about which each pair's contact points are magnified (disc, shaft) \[m\].
    base_radius: [f64; 2],
    /// The frame of each pair's last arrow.
    last_frame: [Option<usize>; 2],
    /// Index of the next sample.
    next: usize,
    styled: [bool; 2],
}

const PAIRS: [(&str, [u8; 3]); 2] = [("casing", [230, 80, 40]), ("rub_screw", [240, 180, 30])];

impl Contacts {
    pub fn new(spec: &RunSpec, sample_dt: f64, scale: f64) -> Self {
        let every = if sample_dt > 0.0 {
            ((1.0 / FRAME_RATE) / sample_dt).round().max(1.0) as usize
        } else {
            1
        };
        let rig = spec.rig();
        let [ex, ey] = rig.imbalance_offset();
        let omega = spec.drive().max_speed();
        let dims = &spec.geometry().dims;
        Contacts {
            every,
            reference_force: (rig.imbalance_mass() * ex.hypot(ey) * omega * omega).max(1.0),
            scale,
            base_radius: [dims.disc_radius, dims.shaft_radius],
            last_frame: [None; 2],
            next: 0,
            styled: [false; 2],
        }
    }

    pub fn log(&mut self, rec: &RecordingStream, s: &Signals) -> RecResult {
        for (i, (rub, (name, [r, g, b]))) in
            [&s.casing, &s.rub_screw].into_iter().zip(PAIRS).enumerate()
        {
            if rub.normal_force.len() != s.len() || s.is_empty() {
                continue;
            }
            self.log_pair(rec, i, name, rgb(r, g, b), &s.time, rub)?;
        }
        self.next += s.len();
        Ok(())
    }

    fn log_pair(
        &mut self,
        rec: &RecordingStream,
        i: usize,
        name: &str,
        color: rerun::Color,
        t: &[f64],
        rub: &RubSignals,
    ) -> RecResult {
        let base = format!("/contacts/{name}");
        if !self.styled[i] {
            self.styled[i] = true;
            style_series(
                rec,
                &format!("{base}/normal_force"),
                &format!("{name} F_N [N]"),
                color,
            )?;
            style_series(
                rec,
                &format!("{base}/friction_force"),
                &format!("{name} |F_T| [N]"),
                rgb(120, 120, 120),
            )?;
            style_series(
                rec,
                &format!("{base}/state"),
                &format!("{name} in contact [0/1]"),
                color,
            )?;
            rec.log_static(
                format!("{base}/arrow"),
                &rerun::Arrows3D::update_fields().with_colors([color]),
            )?;
        }
        let state: Vec<f64> = rub
            .normal_force
            .iter()
            .map(|f| if *f > 0.0 { 1.0 } else { 0.0 })
            .collect();
        send_scalars(rec, &format!("{base}/normal_force"), t, &rub.normal_force)?;
        send_scalars(
            rec,
            &format!("{base}/friction_force"),
            t,
            &rub.friction_force,
        )?;
        send_scalars(rec, &format!("{base}/state"), t, &state)?;
        // At most one arrow per displayed frame: the first contact sample of each frame's span.
        let mut shown = Vec::new();
        for e in &rub.events {
            let frame = (self.next + e.sample) / self.every;
            if self.last_frame[i] != Some(frame) {
                shown.push(*e);
                self.last_frame[i] = Some(frame);
            }
        }
        if shown.is_empty() {
            return Ok(());
        }
        let norm = |f: &[f64; 3]| (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        let times: Vec<f64> = shown.iter().map(|e| t[e.sample]).collect();
        let origins: Vec<[f32; 3]> = shown
            .iter()
            .map(|e| f32x3(magnified(e.point, self.base_radius[i], self.scale)))
            .collect();
        let vectors: Vec<[f32; 3]> = shown
            .iter()
            .map(|e| {
                let f = norm(&e.force);
                let k = if f > 0.0 {
                    ARROW_LENGTH / (f + self.reference_force)
                } else {
                    0.0
                };
                f32x3([k * e.force[0], k * e.force[1], k * e.force[2]])
            })
            .collect();
        rec.send_columns(
            format!("{base}/arrow"),
            [time_column(times.iter().copied())],
            rerun::Arrows3D::update_fields()
                .with_vectors(vectors)
                .with_origins(origins.clone())
                .columns(std::iter::repeat_n(1, shown.len()))?,
        )?;
        rec.send_columns(
            format!("{base}/point"),
            [time_column(times.iter().copied())],
            rerun::Points3D::update_fields()
                .with_positions(origins)
                .columns(std::iter::repeat_n(1, shown.len()))?,
        )?;
        Ok(())
    }
}

/// A point of the rig view with its distance from the axis beyond `base` magnified by `scale`
/// (world \[m\]): a contact point on the disc's rim (base R_disc) or the shaft's surface (base its
/// radius), drawn where the magnified disc or shaft touches the magnified gap.
pub(super) fn magnified(p: [f64; 3], base: f64, scale: f64) -> [f64; 3] {
    let rho = p[0].hypot(p[1]);
    if rho <= 0.0 || scale == 1.0 {
        return p;
    }
    let drawn = base + scale * (rho - base);
    [p[0] * drawn / rho, p[1] * drawn / rho, p[2]]
}
