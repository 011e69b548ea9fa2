//! The reference model stepped sample by sample: adaptive Dormand–Prince steps up to each sample
//! time, the sample from the dense output (the same steps and samples as
//! `Dopri5::integrate_sampled`).

use super::sample::{check_sample, motor_torque, power, push_sample, LoopState, Sample};
use crate::dopri5::{Dopri5, Dopri5Options, UROUND};
use crate::error::{Divergence, Result, TwinError};
use crate::forces::ForceSet;
use crate::model::{Drive, RunSpec};
use crate::reference::{LumpedOde, LumpedStep, MECH_STATES};
use crate::signals::{Power, Signals, Work};
use crate::stations::{LumpedShaft, LumpedState, StationSet, WrenchSet};

/// The reference model's integration and its sampling grid.
pub(crate) struct ReferenceStepper {
    solver: Dopri5,
    /// The state at the next sample's time.
    y: Vec<f64>,
    /// Index of the next sample.
    pub k: usize,
    k_last: usize,
    t_end: f64,
    dt_out: f64,
    /// Accepted and rejected steps of earlier integrations (an input change starts a new one).
    pub accepted: u64,
    pub rejected: u64,
    shaft: LumpedShaft,
    /// The last sample's time \[s\] and power balance, for the trapezoidal rule of the work.
    last_power: Option<(f64, Power)>,
}

impl ReferenceStepper {
    /// Starts the integration at the spec's initial state.
    pub fn new(spec: &RunSpec, forces: &ForceSet, q0: &LumpedState) -> Result<Self> {
        let sim = &spec.sim;
        let shaft = LumpedShaft::new(&spec.rig);
        let mut stations = StationSet::default();
        shaft.kinematics(q0, &mut stations);
        let buffers = LoopState::new(forces, stations);
        let dim = MECH_STATES + forces.state_len();
        let mut y = vec![0.0; dim];
        LumpedOde::pack(q0, &buffers.element_state, &mut y);
        let options = Dopri5Options {
            rtol: sim.rtol,
            atol: sim.atol,
            ..Dopri5Options::default()
        };
        let t_end = sim.sample_time(sim.samples);
        let dt_out = sim.sample_dt();
        let mut stepper = ReferenceStepper {
            solver: Dopri5::new(dim, options),
            y,
            k: 0,
            k_last: (t_end / dt_out + 1e-9).floor() as usize,
            t_end,
            dt_out,
            accepted: 0,
            rejected: 0,
            shaft,
            last_power: None,
        };
        stepper.restart(spec, &spec.drive, forces, None)?;
        Ok(stepper)
    }

    /// Time of sample `k` \[s\] (as `Dopri5::integrate_sampled` computes it).
    pub fn sample_time(&self, k: usize) -> f64 {
        let snap = 1e-9 * self.dt_out + 4.0 * UROUND * self.t_end.abs();
        let tk = k as f64 * self.dt_out;
        if k == self.k_last && (tk - self.t_end).abs() <= snap {
            self.t_end
        } else {
            tk.min(self.t_end)
        }
    }

    /// The time of the next sample \[s\].
    pub fn t(&self) -> f64 {
        self.sample_time(self.k)
    }

    /// Whether the last sample is the next.
    pub fn at_end(&self) -> bool {
        self.k >= self.k_last
    }

    /// Integration steps: accepted, rejected.
    pub fn stats(&self) -> (u64, u64) {
        let s = self.solver.stats();
        (self.accepted + s.accepted, self.rejected + s.rejected)
    }

    /// Starts a new integration from the next sample's state (the system changed there).
    pub fn restart(
        &mut self,
        spec: &RunSpec,
        drive: &Drive,
        forces: &ForceSet,
        external: Option<WrenchSet>,
    ) -> Result<()> {
        let s = self.solver.stats();
        self.accepted += s.accepted;
        self.rejected += s.rejected;
        let mut ode = LumpedOde::new(&spec.rig, drive.clone(), forces).with_external(external);
        let t = self.t();
        self.solver
            .init(&mut ode, t, &self.y)
            .map_err(TwinError::from)
    }

    /// The lumped state and the stations at the next sample.
    pub fn state(&self, drive: &Drive, stations: &mut StationSet) -> LumpedState {
        let q = LumpedOde::unpack_state(drive.motion(self.t()), &self.y);
        self.shaft.kinematics(&q, stations);
        q
    }

    /// Records the next sample, with the work summed into `work` by the trapezoidal rule from the
    /// last sample; `Err` if the run diverged there.
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &mut self,
        spec: &RunSpec,
        drive: &Drive,
        forces: &ForceSet,
        external: Option<&WrenchSet>,
        buffers: &mut LoopState,
        signals: &mut Signals,
        work: &mut Work,
    ) -> Result<()> {
        let t = self.t();
        let motion = drive.motion(t);
        let q = self.state(drive, &mut buffers.stations);
        buffers.element_state.clear();
        buffers
            .element_state
            .extend_from_slice(&self.y[MECH_STATES..]);
        buffers.element_rate.resize(forces.state_len(), 0.0);
        let step = LumpedStep {
            rig: &spec.rig,
            shaft: &self.shaft,
            forces,
            motion,
            dt: None,
        };
        let LoopState {
            element_state,
            element_rate,
            stations,
            wrenches,
            slips,
            slip_outcomes,
            observation,
        } = buffers;
        let friction = step.wrenches(
            t,
            &q,
            stations,
            element_state,
            wrenches,
            slips,
            slip_outcomes,
            external,
            element_rate,
        );
        let rig = &spec.rig;
        let energy = rig.kinetic_energy(&q)
            + rig.gravity_potential(&q)
            + forces.potential_energy(t, stations, element_state);
        forces.observe(t, stations, element_state, observation);
        // The kinematic motor applies what holds its profile: J_M θ̈ = T + Q_θ.
        let motor_torque = motor_torque(observation.motor_torque, motion, |alpha| {
            rig.motor_inertia() * alpha - self.shaft.generalized_forces(wrenches).motor_torque
        });
        let external = super::external_power(external, stations);
        let input = motor_torque * q.theta_rate + external;
        let power = power(forces, buffers, t, input, friction, 0.0);
        if let Some((t0, p0)) = self.last_power {
            work.add(
                Power {
                    input: 0.5 * (p0.input + power.input),
                    dissipated: 0.5 * (p0.dissipated + power.dissipated),
                },
                t - t0,
            );
        }
        self.last_power = Some((t, power));
        push_sample(
            signals,
            rig,
            buffers,
            Sample {
                t,
                q: &q,
                energy,
                motor_torque,
                friction,
                power,
                work: *work,
            },
        );
        check_sample(spec, t, &q, &buffers.stations)
    }

    /// Integrates to the next sample's time; an integrator failure is a divergence at the last
    /// sample.
    pub fn advance(
        &mut self,
        spec: &RunSpec,
        drive: &Drive,
        forces: &ForceSet,
        external: Option<WrenchSet>,
    ) -> Result<()> {
        let mut ode = LumpedOde::new(&spec.rig, drive.clone(), forces).with_external(external);
        let tk = self.sample_time(self.k + 1);
        // An integrator failure stops the run at the last sample.
        let t_last = self.t();
        let stopped = |e| TwinError::Diverged {
            t: t_last,
            reason: Divergence::IntegratorStopped(e),
        };
        while self.solver.t() < tk {
            self.solver.step(&mut ode, self.t_end).map_err(stopped)?;
        }
        if tk == self.solver.t() {
            self.y.copy_from_slice(self.solver.y());
        } else {
            self.solver.dense(tk, &mut self.y).map_err(stopped)?;
        }
        self.k += 1;
        Ok(())
    }
}
