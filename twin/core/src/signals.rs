//! Sampled signals of a run: the disc's and the motor's kinematics at a regular interval.

use crate::forces::{RubForce, RubPair};
use crate::stations::LumpedState;
use nalgebra::Vector3;

/// A sample in contact: where, and the force on the moving body.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactEvent {
    /// Index of the sample.
    pub sample: usize,
    /// Contact point, world \[m\].
    pub point: [f64; 3],
    /// Total contact force on the moving body, world \[N\].
    pub force: [f64; 3],
}

/// One rub pair's contact signals, sampled with the rest.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RubSignals {
    /// Signed gap \[m\].
    pub gap: Vec<f64>,
    /// Normal force F_N \[N\].
    pub normal_force: Vec<f64>,
    /// Friction force magnitude |F_T| \[N\].
    pub friction_force: Vec<f64>,
    /// Penetration p = δ_ax − gap of the (near) contact, zero when apart \[m\].
    pub penetration: Vec<f64>,
    /// The samples in contact, with their points and forces (`sample` indexes these signals).
    pub events: Vec<ContactEvent>,
}

impl RubSignals {
    fn with_capacity(n: usize) -> Self {
        RubSignals {
            gap: Vec::with_capacity(n),
            normal_force: Vec::with_capacity(n),
            friction_force: Vec::with_capacity(n),
            penetration: Vec::with_capacity(n),
            events: Vec::new(),
        }
    }

    fn append(&mut self, other: &RubSignals, offset: usize) {
        self.gap.extend_from_slice(&other.gap);
        self.normal_force.extend_from_slice(&other.normal_force);
        self.friction_force.extend_from_slice(&other.friction_force);
        self.penetration.extend_from_slice(&other.penetration);
        self.events
            .extend(other.events.iter().map(|e| ContactEvent {
                sample: e.sample + offset,
                ..*e
            }));
    }

    /// Largest penetration of the run \[m\].
    pub fn max_penetration(&self) -> f64 {
        self.penetration.iter().fold(0.0, |a, &b| a.max(b))
    }

    /// Fraction of samples in contact \[-\].
    pub fn contact_fraction(&self) -> f64 {
        if self.normal_force.is_empty() {
            return 0.0;
        }
        self.events.len() as f64 / self.normal_force.len() as f64
    }

    /// One sample of the contact `f` with the friction `friction` the dynamics applied to it \[N\].
    fn push(&mut self, f: &RubForce, friction: &Vector3<f64>) {
        let sample = self.gap.len();
        self.gap.push(f.gap);
        self.normal_force.push(f.normal_force);
        self.penetration.push(f.penetration);
        if f.in_contact() {
            self.friction_force.push(friction.norm());
            self.events.push(ContactEvent {
                sample,
                point: f.point.into(),
                force: (f.normal_load + friction).into(),
            });
        } else {
            self.friction_force.push(0.0);
        }
    }
}

/// The drive's and the bit's signals, sampled with the rest.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DriveSignals {
    /// T_M: torque the motor applies to the top [N m]: its law's for a torque-driven motor; for a
    /// prescribed speed the torque that holds the profile, J_M θ̈ − Q_θ.
    pub motor_torque: Vec<f64>,
    /// TOB: torque of the rock on the bit, positive when it resists the forward rotation [N m]
    /// (eq 12: dry friction and ξ_b ω).
    pub torque_on_bit: Vec<f64>,
    /// W: weight on bit \[N\].
    pub weight_on_bit: Vec<f64>,
    /// Whether the bit sticks to the rock.
    pub stuck: Vec<bool>,
    /// P(t): the compressive axial load of eq 4 \[N\].
    pub axial_load: Vec<f64>,
    /// T_Rb: the rub contacts' friction torque on the rotor about the axis, positive when it
    /// resists the forward rotation [N m] (eq 14's physical form).
    pub rub_torque: Vec<f64>,
}

/// One sample of the drive's signals.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriveSample {
    /// T_M [N m].
    pub motor_torque: f64,
    /// TOB [N m].
    pub torque_on_bit: f64,
    /// W \[N\].
    pub weight_on_bit: f64,
    /// Stuck.
    pub stuck: bool,
    /// P(t) \[N\].
    pub axial_load: f64,
    /// T_Rb [N m].
    pub rub_torque: f64,
}

impl DriveSignals {
    fn with_capacity(n: usize) -> Self {
        let v = || Vec::with_capacity(n);
        DriveSignals {
            motor_torque: v(),
            torque_on_bit: v(),
            weight_on_bit: v(),
            stuck: Vec::with_capacity(n),
            axial_load: v(),
            rub_torque: v(),
        }
    }

    fn append(&mut self, other: &DriveSignals) {
        self.motor_torque.extend_from_slice(&other.motor_torque);
        self.torque_on_bit.extend_from_slice(&other.torque_on_bit);
        self.weight_on_bit.extend_from_slice(&other.weight_on_bit);
        self.stuck.extend_from_slice(&other.stuck);
        self.axial_load.extend_from_slice(&other.axial_load);
        self.rub_torque.extend_from_slice(&other.rub_torque);
    }

    /// Fraction of samples with the bit stuck \[-\].
    pub fn stick_fraction(&self) -> f64 {
        if self.stuck.is_empty() {
            return 0.0;
        }
        self.stuck.iter().filter(|s| **s).count() as f64 / self.stuck.len() as f64
    }

    /// Fraction of samples with the bit on bottom (W > 0) \[-\].
    pub fn on_bottom_fraction(&self) -> f64 {
        if self.weight_on_bit.is_empty() {
            return 0.0;
        }
        self.weight_on_bit.iter().filter(|w| **w > 0.0).count() as f64
            / self.weight_on_bit.len() as f64
    }
}

/// The power balance at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Power {
    /// Power the drive and any external load put into the rig \[W\].
    pub input: f64,
    /// Power dissipated \[W\] (≥ 0 for a sound model).
    pub dissipated: f64,
}

/// The energy balance summed since a run's start.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Work {
    /// Work put in by the drive and any external load \[J\].
    pub input: f64,
    /// Energy dissipated \[J\].
    pub dissipated: f64,
}

impl Work {
    /// Adds `power` held over `dt` \[s\].
    pub fn add(&mut self, power: Power, dt: f64) {
        self.input += power.input * dt;
        self.dissipated += power.dissipated * dt;
    }
}

/// One channel per quantity, all sampled at `time`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Signals {
    /// Sample times \[s\].
    pub time: Vec<f64>,
    /// X: disc centre's lateral displacement along world x \[m\].
    pub x: Vec<f64>,
    /// Y: along world y \[m\].
    pub y: Vec<f64>,
    /// Z: axial displacement from the undeflected position \[m\].
    pub z: Vec<f64>,
    /// Ẋ [m/s].
    pub vx: Vec<f64>,
    /// Ẏ [m/s].
    pub vy: Vec<f64>,
    /// Ż [m/s].
    pub vz: Vec<f64>,
    /// θ: motor angle \[rad\].
    pub theta: Vec<f64>,
    /// θ̇: motor speed [rad/s].
    pub theta_rate: Vec<f64>,
    /// φ = θ + ψ: disc angle \[rad\].
    pub phi: Vec<f64>,
    /// φ̇: disc spin speed [rad/s].
    pub phi_rate: Vec<f64>,
    /// Total mechanical energy: kinetic + springs + gravity \[J\].
    pub energy: Vec<f64>,
    /// Power the drive puts into the rig, T_M θ̇ \[W\].
    pub drive_power: Vec<f64>,
    /// Power dissipated: dampers, contact damping, the contacts' and the bit's friction \[W\].
    pub dissipation: Vec<f64>,
    /// The work the drive (and any external load) has put into the rig since the run's start
    /// \[J\]: a fixed-step dynamics sums every step's power over its step, the reference model
    /// integrates its samples' power by the trapezoidal rule.
    pub drive_work: Vec<f64>,
    /// The energy dissipated since the run's start \[J\], summed like `drive_work`.
    pub dissipated: Vec<f64>,
    /// The disc–casing contact.
    pub casing: RubSignals,
    /// The shaft–rub-screw contact.
    pub rub_screw: RubSignals,
    /// The drive, the bit and the axial load.
    pub drive: DriveSignals,
    /// Sloshing: each mode's displacement relative to the disc, channels (x_1, y_1, x_2, y_2, …)
    /// \[m\]; empty without the `sloshing` fluid model.
    pub slosh: Vec<Vec<f64>>,
    /// The segmented shaft's node positions, bottom to top, per sample (world, \[m\]); empty for
    /// the lumped dynamics.
    pub shaft_nodes: Vec<Vec<[f64; 3]>>,
}

impl Signals {
    /// Empty signals with room for `n` samples.
    pub fn with_capacity(n: usize) -> Self {
        let v = || Vec::with_capacity(n);
        Signals {
            time: v(),
            x: v(),
            y: v(),
            z: v(),
            vx: v(),
            vy: v(),
            vz: v(),
            theta: v(),
            theta_rate: v(),
            phi: v(),
            phi_rate: v(),
            energy: v(),
            drive_power: v(),
            dissipation: v(),
            drive_work: v(),
            dissipated: v(),
            casing: RubSignals::with_capacity(n),
            rub_screw: RubSignals::with_capacity(n),
            drive: DriveSignals::with_capacity(n),
            slosh: Vec::new(),
            shaft_nodes: Vec::new(),
        }
    }

    /// Appends the samples of `other`, which follow these in time (a run's next chunk).
    pub fn append(&mut self, other: &Signals) {
        let offset = self.len();
        for (a, b) in [
            (&mut self.time, &other.time),
            (&mut self.x, &other.x),
            (&mut self.y, &other.y),
            (&mut self.z, &other.z),
            (&mut self.vx, &other.vx),
            (&mut self.vy, &other.vy),
            (&mut self.vz, &other.vz),
            (&mut self.theta, &other.theta),
            (&mut self.theta_rate, &other.theta_rate),
            (&mut self.phi, &other.phi),
            (&mut self.phi_rate, &other.phi_rate),
            (&mut self.energy, &other.energy),
            (&mut self.drive_power, &other.drive_power),
            (&mut self.dissipation, &other.dissipation),
            (&mut self.drive_work, &other.drive_work),
            (&mut self.dissipated, &other.dissipated),
        ] {
            a.extend_from_slice(b);
        }
        self.casing.append(&other.casing, offset);
        self.rub_screw.append(&other.rub_screw, offset);
        self.drive.append(&other.drive);
        if self.slosh.is_empty() {
            self.slosh = vec![Vec::new(); other.slosh.len()];
        }
        for (a, b) in self.slosh.iter_mut().zip(&other.slosh) {
            a.extend_from_slice(b);
        }
        self.shaft_nodes.extend(other.shaft_nodes.iter().cloned());
    }

    /// Appends the latest sample's powers \[W\] and the work summed so far \[J\].
    pub fn push_power(&mut self, power: Power, work: Work) {
        self.drive_power.push(power.input);
        self.dissipation.push(power.dissipated);
        self.drive_work.push(work.input);
        self.dissipated.push(work.dissipated);
    }

    /// The energy balance over the samples: (the drive's work, the energy dissipated) \[J\],
    /// between the first sample and the last.
    pub fn work(&self) -> (f64, f64) {
        let span = |w: &[f64]| match (w.first(), w.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        };
        (span(&self.drive_work), span(&self.dissipated))
    }

    /// Appends the rub pairs' contacts of the latest sample, each with the friction the dynamics
    /// applied to it \[N\].
    pub fn push_rubs(&mut self, rubs: impl IntoIterator<Item = (RubPair, RubForce, Vector3<f64>)>) {
        for (pair, f, friction) in rubs {
            match pair {
                RubPair::Casing => self.casing.push(&f, &friction),
                RubPair::RubScrew => self.rub_screw.push(&f, &friction),
            }
        }
    }

    /// Appends one sample.
    pub fn push(&mut self, t: f64, q: &LumpedState, energy: f64) {
        self.time.push(t);
        self.x.push(q.disc.x);
        self.y.push(q.disc.y);
        self.z.push(q.disc.z);
        self.vx.push(q.disc_velocity.x);
        self.vy.push(q.disc_velocity.y);
        self.vz.push(q.disc_velocity.z);
        self.theta.push(q.theta);
        self.theta_rate.push(q.theta_rate);
        self.phi.push(q.phi);
        self.phi_rate.push(q.phi_rate);
        self.energy.push(energy);
    }

    /// Appends the drive's signals of the latest sample.
    pub fn push_drive(&mut self, d: &DriveSample) {
        let s = &mut self.drive;
        s.motor_torque.push(d.motor_torque);
        s.torque_on_bit.push(d.torque_on_bit);
        s.weight_on_bit.push(d.weight_on_bit);
        s.stuck.push(d.stuck);
        s.axial_load.push(d.axial_load);
        s.rub_torque.push(d.rub_torque);
    }

    /// Appends the segmented shaft's node positions of the latest sample \[m\].
    pub fn push_shaft_nodes(&mut self, nodes: &[[f64; 3]]) {
        self.shaft_nodes.push(nodes.to_vec());
    }

    /// Appends the sloshing modes' relative displacements of the latest sample.
    pub fn push_slosh(&mut self, modes: &[[f64; 2]]) {
        if self.slosh.is_empty() {
            self.slosh = vec![Vec::with_capacity(self.time.capacity()); 2 * modes.len()];
        }
        for (i, q) in modes.iter().enumerate() {
            self.slosh[2 * i].push(q[0]);
            self.slosh[2 * i + 1].push(q[1]);
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// ψ = φ − θ: torsional deflection \[rad\].
    pub fn psi(&self) -> Vec<f64> {
        self.phi
            .iter()
            .zip(&self.theta)
            .map(|(p, t)| p - t)
            .collect()
    }

    /// The motor's keyphasor: 1 at the first sample of each revolution of θ (θ passing a multiple
    /// of 2π), 0 elsewhere — the tachometer's once-per-revolution pulse train.
    pub fn keyphasor(&self) -> Vec<f64> {
        let turn = |theta: f64| (theta / std::f64::consts::TAU).floor();
        let mut out = vec![0.0; self.theta.len()];
        for (k, w) in self.theta.windows(2).enumerate() {
            if turn(w[1]) != turn(w[0]) {
                out[k + 1] = 1.0;
            }
        }
        out
    }

    /// √(X² + Y²): orbit radius \[m\].
    pub fn orbit_radius(&self) -> Vec<f64> {
        self.x
            .iter()
            .zip(&self.y)
            .map(|(x, y)| x.hypot(*y))
            .collect()
    }

    /// Sampling interval \[s\] (from the first two samples; 0 with fewer).
    pub fn dt(&self) -> f64 {
        if self.time.len() < 2 {
            0.0
        } else {
            self.time[1] - self.time[0]
        }
    }
}
/// X and Y \[m\] of the segmented shaft's nodes ((x, y, z), z increasing, as
/// [`Signals::shaft_nodes`] holds them) at height `z` \[m\]: linear between the two nodes around
/// it, the end node's beyond the ends.
pub fn shaft_station_xy(nodes: &[[f64; 3]], z: f64) -> [f64; 2] {
    match nodes.windows(2).find(|w| z <= w[1][2]) {
        Some(w) if w[1][2] > w[0][2] => {
            let f = ((z - w[0][2]) / (w[1][2] - w[0][2])).clamp(0.0, 1.0);
            [
                w[0][0] + f * (w[1][0] - w[0][0]),
                w[0][1] + f * (w[1][1] - w[0][1]),
            ]
        }
        Some(w) => [w[0][0], w[0][1]],
        None => nodes.last().map_or([0.0, 0.0], |n| [n[0], n[1]]),
    }
}
