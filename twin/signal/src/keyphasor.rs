//! Shaft speed from a keyphasor: a once-per-revolution mark (a notch or a key seen by a proximity
//! probe, an optical tape) whose signal rises through a level once per turn. Sample by sample,
//! with no look-ahead, for a twin in lockstep.
//!
//! # Method
//!
//! A rising crossing of the level is an edge; its time `e_n` is interpolated linearly between the
//! two samples around it (exact for a signal that is linear over a sample interval, as a probe's
//! notch profile is at any speed where the notch spans several samples). The level is the one
//! given (`rig live --keyphasor-level`), else the middle of the signal's range so far, with a hysteresis of
//! a tenth of that range: an edge is armed once the signal has been below `level − h` and fires
//! when it reaches `level`, so noise at the level does not make two edges.
//!
//! Revolution `n` lasts `T_n = e_n − e_(n−1)`: its mean speed `ω_n = 2π / T_n` is the speed at
//! about its middle `m_n = (e_(n−1) + e_n)/2` (exactly, for a constant acceleration).
//! Between edges the speed is the line through the last two such points, evaluated at the middle
//! of the sample interval that ends at the sample (the convention of a speed column: the mean over
//! the interval that ends at the sample); there is no speed until two revolutions (three edges)
//! give that line. A line through more revolutions damps the jitter of edges quantised to the
//! samples (a square pulse) but follows a change of the acceleration later: on the bench's
//! run-up, whose ramp ends abruptly at 1600 rpm, a twin following the line through four
//! revolutions strayed by 21 µm after the ramp's end, through two by 8 µm. A rotor that
//! slows down or stops makes no edge: once the time since the last edge exceeds the last period,
//! the speed is at most `2π / (t − e_n)` (the rotor has not turned once since), which goes to 0.

use std::f64::consts::TAU;

/// Revolutions the speed's line goes through.
const REVOLUTIONS: usize = 2;

/// The keyphasor signal of a mark on the disc, as `rig run --csv` writes it: a triangular pulse
/// from 0 to 1 and back, a twentieth of a turn wide, that rises through ½ where the disc angle
/// `phi` \[rad\] is a whole number of turns (the mark at φ = 0: `live.keyphasor_angle = 0`).
pub fn notch_signal(phi: f64) -> f64 {
    let half_base = std::f64::consts::PI / 20.0;
    let from_peak =
        (phi - 0.5 * half_base + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI;
    (1.0 - from_peak.abs() / half_base).max(0.0)
}

/// The speed of a shaft from its keyphasor signal.
#[derive(Debug, Clone)]
pub struct KeyphasorSpeed {
    level: Option<f64>,
    lo: f64,
    hi: f64,
    armed: bool,
    prev: Option<(f64, f64)>,
    /// The last two edges \[s\].
    edges: [Option<f64>; 2],
    /// The last revolutions, oldest first: (middle time \[s\], mean speed [rad/s]).
    revolutions: [Option<(f64, f64)>; REVOLUTIONS],
    count: u64,
}

impl KeyphasorSpeed {
    /// A keyphasor crossing `level` (the signal's unit) on its rising edge; `None`: the middle of
    /// its range so far.
    pub fn new(level: Option<f64>) -> Self {
        Self {
            level,
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
            armed: false,
            prev: None,
            edges: [None, None],
            revolutions: [None; REVOLUTIONS],
            count: 0,
        }
    }

    /// Edges seen so far.
    pub fn edges(&self) -> u64 {
        self.count
    }

    /// The time of the last edge \[s\].
    pub fn last_edge(&self) -> Option<f64> {
        self.edges[1]
    }

    /// Takes the sample `value` at time `t` \[s\] (increasing) and returns the shaft speed: the mean
    /// over the interval since the previous sample [rad/s], once a whole revolution has been seen
    /// (two edges), else `None`.
    pub fn push(&mut self, t: f64, value: f64) -> Option<f64> {
        self.lo = self.lo.min(value);
        self.hi = self.hi.max(value);
        let (level, h) = match self.level {
            Some(l) => (l, 0.0),
            None => (0.5 * (self.lo + self.hi), 0.1 * (self.hi - self.lo)),
        };
        let previous = self.prev.replace((t, value));
        if value < level - h || (self.level.is_some() && value < level) {
            self.armed = true;
        }
        if let Some((t0, v0)) = previous {
            if self.armed && value >= level && v0 < level && self.hi > self.lo {
                self.armed = false;
                let edge = t0 + (level - v0) / (value - v0) * (t - t0);
                self.edge(edge);
            }
        }
        let dt = previous.map_or(0.0, |(t0, _)| t - t0);
        self.speed_at(t - 0.5 * dt, t)
    }

    fn edge(&mut self, e: f64) {
        self.count += 1;
        if let Some(last) = self.edges[1] {
            if e > last {
                let revolution = (0.5 * (last + e), TAU / (e - last));
                self.revolutions.rotate_left(1);
                self.revolutions[REVOLUTIONS - 1] = Some(revolution);
            }
        }
        self.edges = [self.edges[1], Some(e)];
    }

    /// The speed at `s` \[s\] at the sample time `t` \[s\].
    fn speed_at(&self, s: f64, t: f64) -> Option<f64> {
        let (_, w1) = self.revolutions[REVOLUTIONS - 1]?;
        // Two revolutions at least: one alone gives no acceleration.
        self.revolutions[REVOLUTIONS - 2]?;
        let points = self.revolutions.iter().flatten();
        let n = points.clone().count() as f64;
        let (mm, wm) = points
            .clone()
            .fold((0.0, 0.0), |(a, b), &(m, w)| (a + m / n, b + w / n));
        let (sxy, sxx) = points.fold((0.0, 0.0), |(a, b), &(m, w)| {
            (a + (m - mm) * (w - wm), b + (m - mm) * (m - mm))
        });
        let w = if sxx > 0.0 {
            wm + sxy / sxx * (s - mm)
        } else {
            w1
        };
        let since = t - self.edges[1]?;
        let bound = if since > TAU / w1 {
            TAU / since
        } else {
            f64::INFINITY
        };
        Some(w.min(bound).max(0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn notch(phi: f64) -> f64 {
        notch_signal(phi)
    }

    /// The notch rises through ½ at whole turns, peaks an eightieth of a turn later and is 0
    /// from three eightieths on.
    #[test]
    fn the_notch_rises_through_a_half_at_whole_turns() {
        let turn = TAU;
        for n in [-2.0, 0.0, 1.0, 7.0] {
            assert!((notch_signal(n * turn) - 0.5).abs() < 1e-12);
            assert!((notch_signal(n * turn + turn / 80.0) - 1.0).abs() < 1e-12);
            assert!(notch_signal(n * turn + 3.0 * turn / 80.0).abs() < 1e-12);
            assert!(notch_signal(n * turn + 0.5 * turn) == 0.0);
            assert!(notch_signal(n * turn - 1e-3) < 0.5);
        }
    }

    /// A run-up at constant acceleration: once the signal's range is known (its largest sample
    /// near the notch's peak), the speed comes back to the rounding of the edge interpolation,
    /// and the angle it integrates does not drift.
    #[test]
    fn a_constant_acceleration_comes_back() {
        let dt = 1e-4;
        let (w0, a) = (20.0, 30.0); // rad/s, rad/s²
        let mut k = KeyphasorSpeed::new(None);
        let (mut worst, mut worst_drift) = (0.0f64, 0.0f64);
        let (mut integral, mut start) = (0.0, None::<f64>);
        for i in 0..60_000 {
            let t = i as f64 * dt;
            let phi = w0 * t + 0.5 * a * t * t + 0.3;
            if let Some(w) = k.push(t, notch(phi)) {
                integral += w * dt;
                if t >= 1.5 {
                    // the mean speed over the interval that ends at t
                    let truth = w0 + a * (t - 0.5 * dt);
                    worst = worst.max((w - truth).abs() / truth);
                    let offset = integral - phi;
                    let start = *start.get_or_insert(offset);
                    worst_drift = worst_drift.max((offset - start).abs());
                }
            }
        }
        println!(
            "largest relative speed error {worst:.3e}, angle drift {worst_drift:.3e} rad, {} edges",
            k.edges()
        );
        // measured 1.2e-5 and 6.2e-5 rad: after 1.5 s, samples nearer the notch's peak still
        // raise the signal's largest value (by about 1e-4) and so the middle level and the edge
        // angle (4e-8 and 3e-8 rad between such changes)
        assert!(worst < 1.7e-5, "{worst}");
        assert!(worst_drift < 1.4e-4, "{worst_drift}");
        assert!(k.edges() > 100);
    }

    /// A fixed level, a square pulse (the edge time quantised to the samples), and a rotor that
    /// stops: the speed jitters by the quantisation, the angle does not drift, and the speed falls
    /// to zero after the stop.
    #[test]
    fn a_square_pulse_and_a_stop() {
        let dt = 1e-4;
        let mut k = KeyphasorSpeed::new(Some(2.5));
        let w = 100.0;
        let (mut last, mut worst, mut angle) = (None, 0.0f64, None::<(f64, f64)>);
        let mut worst_angle = 0.0f64;
        for i in 0..20_000 {
            let t = i as f64 * dt;
            let phi = if t < 1.0 { w * t } else { w * 1.0 };
            let v = if phi.rem_euclid(TAU) < 0.3 { 5.0 } else { 0.0 };
            if let Some(s) = k.push(t, v) {
                let (start, integral) = angle.get_or_insert((phi, 0.0));
                *integral += s * dt;
                if t < 1.0 && t > 0.3 {
                    worst = worst.max((s - w).abs() / w);
                    worst_angle = worst_angle.max((*integral - (phi - *start)).abs());
                }
                last = Some(s);
            }
        }
        println!("square pulse: speed error {worst:.3e}, angle error {worst_angle:.3e} rad");
        // measured 3.5e-3 (a period of 628.3 samples read as 628 or 629) and 1.3e-2 rad
        assert!(worst < 2e-2, "{worst}");
        assert!(worst_angle < 4e-2, "{worst_angle}");
        // 1 s after the stop: at most 2π/1 s
        let s = last.unwrap();
        assert!(s <= TAU / 0.99, "{s}");
    }

    /// A flat signal gives no speed; spikes 0.3 s apart do once three of them have been seen after
    /// the signal's range is known (the first rise sets it and is not an edge).
    #[test]
    fn no_revolution_no_speed() {
        let mut k = KeyphasorSpeed::new(None);
        for i in 0..1000 {
            assert!(k.push(i as f64 * 1e-3, 1.0).is_none());
        }
        let mut k = KeyphasorSpeed::new(None);
        let mut got = Vec::new();
        for i in 0..1300 {
            let v = if i % 300 == 200 { 1.0 } else { 0.0 };
            got.push(k.push(i as f64 * 1e-3, v));
        }
        assert_eq!(k.edges(), 3);
        assert!(got[..1100].iter().all(Option::is_none));
        let w = got[1150].unwrap();
        assert!((w - TAU / 0.3).abs() < 1e-9, "{w}");
    }
}
