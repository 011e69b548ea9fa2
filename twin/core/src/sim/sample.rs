//! What every dynamics shares per step: the loop's buffers, the sample it appends to the signals,
//! the divergence check, and what a run produced.

use crate::error::{Divergence, Result, TwinError};
use crate::forces::{ForceSet, FrictionOutcome, Observation, SlipFriction, SlipOutcome};
use crate::model::{RigModel, RunSpec};
use crate::scenario::ModelKind;
use crate::signals::{DriveSample, Power, Signals, Work};
use crate::stations::{LumpedState, Station, StationSet, WrenchSet};
use geometry::BodyState;
use nalgebra::Vector3;
use parry3d_f64::math::Vector as GVector;

/// What a run produced. A diverged run keeps its signals up to the failure.
#[derive(Debug)]
pub struct RunOutput {
    /// The sampled signals: every sample ([`crate::Simulator::run_to_end`]), the ones not yet
    /// taken ([`crate::Simulator::finish`]) or none ([`crate::Simulator::run_streaming`]).
    pub signals: Signals,
    /// Time of the run's last sample \[s\].
    pub t_end: f64,
    /// Whether the caller stopped the run before its end (an interrupt).
    pub stopped: bool,
    /// Which dynamics ran.
    pub model: ModelKind,
    /// Integration steps taken (fixed-step dynamics: steps; reference: accepted adaptive steps).
    pub steps: u64,
    /// Reference model: rejected steps; fixed-step dynamics: 0.
    pub rejected_steps: u64,
    /// Wall-clock time of the integration \[s\].
    pub wall_s: f64,
    /// Why the run stopped early, if it did.
    pub failure: Option<TwinError>,
}

impl RunOutput {
    /// Simulated time covered \[s\].
    pub fn simulated_s(&self) -> f64 {
        self.t_end
    }

    /// Simulated seconds per wall-clock second.
    pub fn real_time_factor(&self) -> f64 {
        if self.wall_s > 0.0 {
            self.simulated_s() / self.wall_s
        } else {
            f64::INFINITY
        }
    }
}

/// The starting state: the static equilibrium (or the unloaded springs) plus the scenario's offsets.
pub fn initial_state(spec: &RunSpec) -> LumpedState {
    let i = &spec.sim.initial;
    let z0 = if spec.sim.start_at_equilibrium {
        spec.rig.static_sag()
    } else {
        0.0
    };
    let omega = spec.drive.initial_speed();
    LumpedState {
        disc: Vector3::new(i.x, i.y, z0 + i.z),
        disc_velocity: Vector3::new(i.vx, i.vy, i.vz),
        theta: 0.0,
        theta_rate: omega,
        phi: i.psi,
        phi_rate: omega + i.psi_rate,
    }
}

/// The run loop's buffers: the force elements' states and rates, the stations' kinematics, the
/// wrenches, the contacts' friction offered and resolved.
#[derive(Default)]
pub(crate) struct LoopState {
    pub element_state: Vec<f64>,
    pub element_rate: Vec<f64>,
    pub stations: StationSet,
    pub wrenches: WrenchSet,
    pub slips: Vec<SlipFriction>,
    pub slip_outcomes: Vec<SlipOutcome>,
    /// What the elements report at the sample (`ForceSet::observe`).
    pub observation: Observation,
}

impl LoopState {
    /// Buffers for `forces`, their states initialised at `stations`.
    pub fn new(forces: &ForceSet, stations: StationSet) -> Self {
        let mut element_state = vec![0.0; forces.state_len()];
        forces.init_state(&stations, &mut element_state);
        LoopState {
            element_rate: vec![0.0; forces.state_len()],
            element_state,
            stations,
            ..LoopState::default()
        }
    }
}

/// One sample's figures that the dynamics computed.
pub(crate) struct Sample<'a> {
    /// Time \[s\].
    pub t: f64,
    /// The lumped view of the state.
    pub q: &'a LumpedState,
    /// Total mechanical energy \[J\].
    pub energy: f64,
    /// T_M \[N m\].
    pub motor_torque: f64,
    /// The bit's spin friction, resolved.
    pub friction: Option<FrictionOutcome>,
    /// The power balance now (`power`).
    pub power: Power,
    /// The energy balance summed up to now.
    pub work: Work,
}

/// The power balance of the present loads: `input` \[W\] in (the drive's T_M θ̇ and any external
/// load's); out the dynamics' own dampers (`internal` \[W\]), the force elements' dissipation, the
/// contacts' friction as the dynamics resolved it and the bit's.
pub(crate) fn power(
    forces: &ForceSet,
    buffers: &LoopState,
    t: f64,
    input: f64,
    friction: Option<FrictionOutcome>,
    internal: f64,
) -> Power {
    let stations = &buffers.stations;
    let friction = friction.unwrap_or_default();
    let dissipated = internal
        + forces.dissipation(t, stations, &buffers.element_state)
        + buffers
            .slip_outcomes
            .iter()
            .map(SlipOutcome::dissipation)
            .sum::<f64>()
        - friction.torque * stations[Station::Bit as usize].spin_rate;
    Power { input, dissipated }
}

/// Appends one sample: the lumped state and energy, the rub pairs' contact forces with the
/// friction the dynamics applied, the sloshing modes, the power and energy balance and the
/// drive's signals (the elements' reports from `buffers.observation`, filled at the sample).
pub(crate) fn push_sample(signals: &mut Signals, rig: &RigModel, buffers: &LoopState, s: Sample) {
    let (t, q, stations) = (s.t, s.q, &buffers.stations);
    let slips = &buffers.slip_outcomes;
    signals.push(t, q, s.energy);
    let mut rub_torque = 0.0;
    let observed = &buffers.observation;
    for &(pair, f) in &observed.rubs {
        // The friction the dynamics applied, each contact's force at its own point.
        let origin = stations[pair.station() as usize].position;
        rub_torque -= (f.point - origin).cross(&f.normal_load).z;
        let mut friction = Vector3::zeros();
        for o in slips.iter().filter(|o| o.contact.pair == pair) {
            friction += o.force;
            rub_torque -= (o.contact.point - origin).cross(&o.force).z;
        }
        signals.push_rubs([(pair, f, friction)]);
    }
    if let Some(modes) = &observed.slosh {
        signals.push_slosh(modes);
    }
    let bit = observed.bit.unwrap_or_default();
    let friction = s.friction.unwrap_or_default();
    signals.push_power(s.power, s.work);
    signals.push_drive(&DriveSample {
        motor_torque: s.motor_torque,
        torque_on_bit: -(friction.torque + bit.viscous_torque),
        weight_on_bit: bit.weight,
        stuck: friction.stuck,
        axial_load: rig.axial_load(q.theta),
        rub_torque,
    });
}

/// T_M at a sample: a torque-driven motor's (`observed`); for a prescribed one what holds its
/// profile, `hold(θ̈)` \[N m\].
pub(crate) fn motor_torque(
    observed: Option<f64>,
    motion: Option<(f64, f64, f64)>,
    hold: impl FnOnce(f64) -> f64,
) -> f64 {
    match (observed, motion) {
        (Some(torque), _) => torque,
        (None, Some((_, _, alpha))) => hold(alpha),
        (None, None) => 0.0,
    }
}

/// Checks a sample for divergence: non-finite values, a runaway amplitude, or the disc striking
/// the tank's wall (the parry tank query; a rig can only get there by running away).
pub(crate) fn check_sample(
    spec: &RunSpec,
    t: f64,
    q: &LumpedState,
    stations: &StationSet,
) -> Result<()> {
    let finite = q
        .disc
        .iter()
        .chain(q.disc_velocity.iter())
        .all(|v| v.is_finite())
        && [q.theta, q.theta_rate, q.phi, q.phi_rate]
            .iter()
            .all(|v| v.is_finite());
    if !finite {
        return Err(TwinError::Diverged {
            t,
            reason: Divergence::NotFinite,
        });
    }
    // The lateral orbit radius and the axial excursion, each against the limit.
    let r = q.disc.x.hypot(q.disc.y).max(q.disc.z.abs());
    if r > spec.sim.max_displacement {
        return Err(TwinError::Diverged {
            t,
            reason: Divergence::Runaway {
                distance: r,
                limit: spec.sim.max_displacement,
            },
        });
    }
    let disc = &stations[Station::Disc as usize];
    let body = BodyState::spinning(
        GVector::new(disc.position.x, disc.position.y, disc.position.z),
        GVector::new(disc.velocity.x, disc.velocity.y, disc.velocity.z),
        disc.angle,
        disc.spin_rate,
    );
    if let Some(wall) = spec.geometry.tank_wall_contact(&body) {
        if wall.gap <= 0.0 {
            return Err(TwinError::Diverged {
                t,
                reason: Divergence::TankWall {
                    world_from_contact: [wall.point.x, wall.point.y, wall.point.z],
                    gap: wall.gap,
                },
            });
        }
    }
    Ok(())
}
