//! The one fixed-step run loop, shared by the lumped rapier multibody and both solvers of the
//! segmented shaft through [`FixedStepDynamics`].
//!
//! A step at t_k = k·dt: the stations' kinematics; the force elements' loads (plus the external
//! inputs); the dynamics resolve the step's friction at velocity level (the contacts, then the
//! bit's stick) and take the loads; a sample every `steps_per_sample` steps; the elements' states
//! and the dynamics advance to t_{k+1}.

use super::sample::LoopState;
use crate::error::{AssemblyError, Result};
use crate::forces::{slip_friction, spin_friction, ForceSet, FrictionOutcome, SpinFriction};
use crate::model::{RigModel, RunSpec};
use crate::multibody::{LumpedImpulse, RigMultibody};
use crate::segmented::{self, lumped_state, SegmentedDynamics, BIT_SLIP_SPEED};
use crate::signals::Signals;
use crate::stations::{LumpedForces, LumpedShaft, LumpedState, Station, StationSet, WrenchSet};

/// What the step's resolution needs besides the loads.
pub(crate) struct StepContext<'a> {
    /// t_k \[s\].
    pub t: f64,
    /// The step \[s\].
    pub dt: f64,
    /// The prescribed motor's θ at t_{k+1} \[rad\].
    pub theta_next: Option<f64>,
    pub forces: &'a ForceSet,
}

/// A dynamics advanced at a fixed step: what the run loop asks of it.
pub(crate) trait FixedStepDynamics {
    /// The stations' kinematics now, and the lumped view of the state.
    fn kinematics(&self, stations: &mut StationSet) -> LumpedState;
    /// Resolves the step's friction against the loads in `buffers.wrenches` (the contacts' into
    /// `buffers.slip_outcomes`, then the bit's, returned) and takes the loads into the step.
    fn resolve(
        &mut self,
        ctx: &StepContext,
        q: &LumpedState,
        buffers: &mut LoopState,
    ) -> Result<Option<FrictionOutcome>>;
    /// Mechanical energy without the force elements' \[J\].
    fn energy(&self, rig: &RigModel, q: &LumpedState) -> f64;
    /// The torque a prescribed motor applies to follow θ̈ = `alpha` under the step's loads, as
    /// `resolve` took them \[N m\].
    fn motor_torque_to_hold(&self, rig: &RigModel, alpha: f64) -> f64;
    /// A prescribed motor's work over the last step \[J\], if the dynamics accounts for it
    /// exactly; otherwise the caller takes T_M θ̇ at the step's start over the step.
    fn step_drive_work(&self) -> Option<f64> {
        None
    }
    /// Power the dynamics' own dampers dissipate \[W\].
    fn dissipation(&self) -> f64 {
        0.0
    }
    /// Adds what only this dynamics records (the segmented shaft's nodes).
    fn record(&mut self, _signals: &mut Signals) {}
    /// Advances to t_{k+1} (a prescribed motor lands on `theta_next` \[rad\]).
    fn advance(&mut self, theta_next: Option<f64>, dt: f64) -> Result<()>;
}

/// The lumped rapier multibody with its station map. The contacts' friction and the bit's stick
/// are resolved through the engine's joint-space inertia (`LumpedImpulse`, `hold_spin`): nothing
/// of the reference model's.
pub(crate) struct LumpedMultibody {
    mb: RigMultibody,
    shaft: LumpedShaft,
    /// The generalized forces of the step being prepared.
    pending: LumpedForces,
}

impl LumpedMultibody {
    pub fn new(spec: &RunSpec, q0: &LumpedState) -> Result<Self> {
        let mut mb = RigMultibody::new(&spec.rig, &spec.drive, spec.sim.dt)?;
        mb.set_state(q0)?;
        Ok(LumpedMultibody {
            mb,
            shaft: LumpedShaft::new(&spec.rig),
            pending: LumpedForces::default(),
        })
    }
}

impl LumpedMultibody {
    /// The bit's dry friction for the step of `dt` \[s\], resolved with an exact stop
    /// (`spin_friction::resolve`) against the engine's joint-space inertia: the free spin
    /// acceleration from the loads so far and the centripetal term, and the response to a unit
    /// torque at the station.
    fn hold_spin(
        &mut self,
        friction: &SpinFriction,
        stations: &StationSet,
        wrenches: &WrenchSet,
        dt: f64,
    ) -> Result<FrictionOutcome> {
        let station = friction.station;
        let spin = |dv: &LumpedState| match station {
            Station::Motor => dv.theta_rate,
            _ => dv.phi_rate,
        };
        let mut loads = self.shaft.generalized_forces(wrenches);
        loads.disc_force += self.mb.bias_forces().disc_force;
        let mut unit = WrenchSet::default();
        unit[station as usize].torque.z = 1.0;
        let unit = self.shaft.generalized_forces(&unit);
        let free = self
            .mb
            .velocity_change(&loads, dt)
            .ok_or(AssemblyError::NoJointSpaceInertia)?;
        let pushed = self
            .mb
            .velocity_change(&unit, dt)
            .ok_or(AssemblyError::NoJointSpaceInertia)?;
        Ok(spin_friction::resolve(
            friction,
            stations[station as usize].spin_rate,
            spin(&free) / dt,
            spin(&pushed) / dt,
            Some(dt),
        ))
    }
}

impl FixedStepDynamics for LumpedMultibody {
    fn kinematics(&self, stations: &mut StationSet) -> LumpedState {
        let q = self.mb.state();
        self.shaft.kinematics(&q, stations);
        q
    }

    fn resolve(
        &mut self,
        ctx: &StepContext,
        q: &LumpedState,
        buffers: &mut LoopState,
    ) -> Result<Option<FrictionOutcome>> {
        let LoopState {
            stations,
            wrenches,
            slips,
            slip_outcomes,
            ..
        } = buffers;
        slip_outcomes.clear();
        let spin = ctx.forces.spin_friction(ctx.t, stations);
        if spin.is_some() {
            // An exact stop needs the inertia where the step starts.
            self.mb.refresh_inertia();
        }
        // The contacts' friction at velocity level, then the bit's stick against the rest.
        let mut impulse =
            LumpedImpulse::new(&mut self.mb, &self.shaft, *q, stations, wrenches, ctx.dt);
        slip_friction::resolve_all(slips, &mut impulse, slip_outcomes);
        let friction = match spin {
            None => None,
            Some(f) => {
                let outcome = self.hold_spin(&f, stations, wrenches, ctx.dt)?;
                wrenches[f.station as usize].torque.z += outcome.torque;
                Some(outcome)
            }
        };
        self.pending = self.shaft.generalized_forces(wrenches);
        Ok(friction)
    }

    fn energy(&self, rig: &RigModel, q: &LumpedState) -> f64 {
        rig.kinetic_energy(q) + rig.gravity_potential(q)
    }

    fn motor_torque_to_hold(&self, rig: &RigModel, alpha: f64) -> f64 {
        // The kinematic motor applies what holds its profile: J_M θ̈ = T + Q_θ, with Q_θ of the
        // step's loads as `resolve` took them.
        rig.motor_inertia() * alpha - self.pending.motor_torque
    }

    fn advance(&mut self, theta_next: Option<f64>, dt: f64) -> Result<()> {
        self.mb.apply(&self.pending);
        self.mb.step(theta_next, dt)
    }
}

/// The segmented shaft (`segmented/`, the solver `simulation.segmented_solver`). The bit's dry
/// friction is resolved with an exact stop by a solver that can (`SegmentedDynamics::hold_spin`,
/// the articulated one) and regularised otherwise (`segmented::BIT_SLIP_SPEED`).
pub(crate) struct SegmentedShaft {
    shaft: Box<dyn SegmentedDynamics>,
    disc_height: f64,
    nodes: Vec<[f64; 3]>,
}

impl SegmentedShaft {
    pub fn new(spec: &RunSpec, q0: &LumpedState) -> Result<Self> {
        let (rig, sim) = (&spec.rig, &spec.sim);
        let mut shaft =
            segmented::build(sim.segmented_solver, rig, &spec.drive, sim.dt, sim.segments)?;
        let mut q0 = *q0;
        if sim.start_at_equilibrium {
            // The whole shaft's weight on the axial spring.
            q0.disc.z += -shaft.shaft_mass() * rig.gravity() / rig.params().shaft.axial_stiffness
                - rig.static_sag();
        }
        shaft.set_state(&q0)?;
        Ok(SegmentedShaft {
            shaft,
            disc_height: rig.params().disc.height,
            nodes: Vec::new(),
        })
    }
}

impl FixedStepDynamics for SegmentedShaft {
    fn kinematics(&self, stations: &mut StationSet) -> LumpedState {
        self.shaft.kinematics(stations);
        lumped_state(stations, self.disc_height)
    }

    fn resolve(
        &mut self,
        ctx: &StepContext,
        _q: &LumpedState,
        buffers: &mut LoopState,
    ) -> Result<Option<FrictionOutcome>> {
        let LoopState {
            stations,
            wrenches,
            slips,
            slip_outcomes,
            ..
        } = buffers;
        let spin = ctx.forces.spin_friction(ctx.t, stations);
        let exact = self.shaft.exact_spin_friction();
        let mut friction = None;
        if let Some(f) = spin.filter(|_| !exact) {
            // Regularised: T = −T_s ω/√(ω² + ω_s²) in the station's wrench.
            let w = stations[f.station as usize].spin_rate;
            let torque = -f.sliding * w / (w * w + BIT_SLIP_SPEED * BIT_SLIP_SPEED).sqrt();
            wrenches[f.station as usize].torque.z += torque;
            friction = Some(FrictionOutcome {
                torque,
                stuck: false,
            });
        }
        self.shaft.apply(stations, wrenches);
        self.shaft.begin_step(ctx.theta_next, ctx.dt)?;
        // The contacts' friction at velocity level, then the bit's exact stop against the rest.
        slip_outcomes.clear();
        slip_friction::resolve_all(slips, self.shaft.as_mut(), slip_outcomes);
        if let Some(f) = spin.filter(|_| exact) {
            friction = Some(self.shaft.hold_spin(&f, ctx.theta_next, ctx.dt)?);
        }
        Ok(friction)
    }

    fn energy(&self, _rig: &RigModel, _q: &LumpedState) -> f64 {
        self.shaft.energy()
    }

    fn motor_torque_to_hold(&self, _rig: &RigModel, alpha: f64) -> f64 {
        self.shaft.motor_torque_to_hold(alpha)
    }

    fn dissipation(&self) -> f64 {
        self.shaft.dissipation()
    }

    fn step_drive_work(&self) -> Option<f64> {
        self.shaft.step_drive_work()
    }

    fn record(&mut self, signals: &mut Signals) {
        self.shaft.nodes(&mut self.nodes);
        signals.push_shaft_nodes(&self.nodes);
    }

    fn advance(&mut self, theta_next: Option<f64>, dt: f64) -> Result<()> {
        self.shaft.step(theta_next, dt)
    }
}
