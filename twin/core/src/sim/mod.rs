//! Running a validated [`RunSpec`]: the [`Simulator`] you step, and [`run`], which steps it to the
//! end.
//!
//! One fixed-step loop (`fixed.rs`) serves the lumped rapier multibody and both solvers of the
//! segmented shaft; the reference model (`reference.rs`) advances sample by sample with adaptive
//! steps. Both sample the same signals (`sample.rs`).

mod fixed;
mod reference;
mod sample;

pub use sample::{initial_state, RunOutput};

use crate::error::{Result, TwinError};
use crate::forces::ForceSet;
use crate::model::{Drive, MotorLaw, RunSpec};
use crate::scenario::{ModelKind, Scenario};
use crate::signals::{Signals, Work};
use crate::stations::{add_wrenches, LumpedState, Station, StationSet, WrenchSet};
use fixed::{FixedStepDynamics, LumpedMultibody, SegmentedShaft, StepContext};
use nalgebra::Vector3;
use reference::ReferenceStepper;
use sample::{check_sample, motor_torque, push_sample, LoopState, Sample};
use std::ops::ControlFlow;
use std::time::Instant;

/// What receives a run's samples as they are made ([`Simulator::run_streaming`]): a recording,
/// a CSV writer, running statistics, a live view.
pub trait SampleSink {
    /// The samples since the previous call, oldest first (`ContactEvent::sample` indexes this
    /// chunk). `Break` stops the run here, as [`SampleSink::stop_requested`] does.
    fn samples(&mut self, chunk: &Signals) -> ControlFlow<()>;

    /// Asked before every step: `true` stops the run there (an interrupt). The samples up to
    /// that step still reach [`SampleSink::samples`].
    fn stop_requested(&mut self) -> bool {
        false
    }

    /// The simulated time now and then, about 200 times per run \[s\].
    fn progress(&mut self, _t: f64) {}
}

/// The sink of [`Simulator::run_to_end`]: keeps every sample, forwards the progress.
struct Collect<'a> {
    signals: Signals,
    progress: &'a mut dyn FnMut(f64),
}

impl SampleSink for Collect<'_> {
    fn samples(&mut self, chunk: &Signals) -> ControlFlow<()> {
        self.signals.append(chunk);
        ControlFlow::Continue(())
    }

    fn progress(&mut self, t: f64) {
        (self.progress)(t);
    }
}

/// Whether a run can go on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Progress {
    /// More steps to go.
    Running,
    /// The run reached `simulation.duration`, or it diverged ([`Simulator::failure`]).
    Ended,
}

/// A snapshot of the simulated rig.
#[derive(Clone, Debug)]
pub struct SimState {
    /// Time \[s\].
    pub t: f64,
    /// The lumped coordinates (the segmented shaft's lumped view: its disc and motor).
    pub q: LumpedState,
    /// The stations' kinematics, world frame.
    pub stations: StationSet,
}

enum Engine {
    Fixed(Box<dyn FixedStepDynamics>),
    Reference(Box<ReferenceStepper>),
}

/// A run you can step: the scenario's rig in its dynamics, with inputs you may change between
/// steps, and the signals sampled so far.
///
/// A push on the disc half-way through a run, against the same run without it:
///
/// ```
/// use twin::{stations::Station, Scenario, Simulator};
/// let text = "preset = \"bench\"\n[simulation]\nduration = 0.05\n";
/// let scenario = Scenario::from_toml(text, "example", "example")?;
/// let (mut pushed, mut free) = (Simulator::new(&scenario)?, Simulator::new(&scenario)?);
/// pushed.advance_to(0.025)?;
/// free.advance_to(0.025)?;
/// pushed.set_station_force(Station::Disc, [50.0, 0.0, 0.0].into())?;
/// pushed.step()?;
/// free.step()?;
/// // One step of 50 N on the disc's few kilograms: Δẋ = F dt / m.
/// let dv = pushed.state().q.disc_velocity.x - free.state().q.disc_velocity.x;
/// assert!(dv > 0.0);
/// let output = pushed.run_to_end(&mut |_| {})?;
/// assert!(output.failure.is_none());
/// # Ok::<(), twin::TwinError>(())
/// ```
///
/// Time advances in steps of `simulation.dt` for the fixed-step dynamics (multibody, segmented)
/// and of the sample interval for the adaptive reference model, up to `simulation.duration`.
pub struct Simulator {
    spec: RunSpec,
    /// The drive as the inputs left it.
    drive: Drive,
    forces: ForceSet,
    engine: Engine,
    buffers: LoopState,
    signals: Signals,
    /// External loads at the stations (`set_station_force`).
    external: Option<WrenchSet>,
    /// Fixed-step dynamics: the index of the next step.
    k: usize,
    /// Fixed-step dynamics: the prescribed motor's θ at the next step \[rad\] (set by the step's
    /// resolution, used by its advance).
    theta_next: Option<f64>,
    failure: Option<TwinError>,
    /// Whether the last sample (at the end, or at the failure) is recorded.
    closed: bool,
    /// Time of the last sample recorded \[s\].
    last_sample_t: f64,
    /// The energy balance summed so far (`Signals::drive_work`).
    work: Work,
    /// Fixed-step dynamics: the prescribed motor's work the present step's loads put in the sum
    /// \[J\], which the dynamics may replace by the step's exact work after it.
    pending_drive: f64,
    wall_s: f64,
}

impl Simulator {
    /// Validates a scenario and builds its run (`simulation.model` chooses the dynamics).
    pub fn new(scenario: &Scenario) -> Result<Self> {
        Self::from_spec(RunSpec::new(scenario, None)?)
    }

    /// Builds the run of a validated spec, at its initial state.
    pub fn from_spec(spec: RunSpec) -> Result<Self> {
        let forces = forces_for(&spec, &spec.drive);
        let q0 = initial_state(&spec);
        let mut stations = StationSet::default();
        let engine = match spec.sim.model {
            ModelKind::Multibody => {
                let d = LumpedMultibody::new(&spec, &q0)?;
                d.kinematics(&mut stations);
                Engine::Fixed(Box::new(d))
            }
            ModelKind::Segmented => {
                let d = SegmentedShaft::new(&spec, &q0)?;
                d.kinematics(&mut stations);
                Engine::Fixed(Box::new(d))
            }
            ModelKind::Reference => {
                let r = ReferenceStepper::new(&spec, &forces, &q0)?;
                r.state(&spec.drive, &mut stations);
                Engine::Reference(Box::new(r))
            }
        };
        let buffers = LoopState::new(&forces, stations);
        Ok(Simulator {
            drive: spec.drive.clone(),
            signals: Signals::with_capacity((spec.sim.samples + 1).min(INITIAL_CAPACITY)),
            last_sample_t: 0.0,
            work: Work::default(),
            pending_drive: 0.0,
            spec,
            forces,
            engine,
            buffers,
            external: None,
            k: 0,
            theta_next: None,
            failure: None,
            closed: false,
            wall_s: 0.0,
        })
    }

    /// The validated run.
    pub fn spec(&self) -> &RunSpec {
        &self.spec
    }

    /// The simulated time now \[s\].
    pub fn time(&self) -> f64 {
        match &self.engine {
            Engine::Fixed(_) => self.k as f64 * self.spec.sim.dt,
            Engine::Reference(r) => r.t(),
        }
    }

    /// The end of the run, `simulation.duration` on the sampling grid \[s\].
    pub fn end_time(&self) -> f64 {
        self.spec.sim.sample_time(self.spec.sim.samples)
    }

    /// The rig's state now.
    pub fn state(&self) -> SimState {
        let mut stations = StationSet::default();
        let q = match &self.engine {
            Engine::Fixed(d) => d.kinematics(&mut stations),
            Engine::Reference(r) => r.state(&self.drive, &mut stations),
        };
        SimState {
            t: self.time(),
            q,
            stations,
        }
    }

    /// The signals sampled so far (since the last [`Simulator::take_signals`]).
    pub fn signals(&self) -> &Signals {
        &self.signals
    }

    /// Why the run stopped early, if it did.
    pub fn failure(&self) -> Option<&TwinError> {
        self.failure.as_ref()
    }

    /// Advances one step (fixed-step dynamics: `simulation.dt`; reference: one sample interval).
    /// A divergence ends the run (see [`Simulator::failure`]); `Err` is kept for dynamics that
    /// cannot go on (a solver's internal failure).
    pub fn step(&mut self) -> Result<Progress> {
        let started = Instant::now();
        let p = self.step_inner();
        self.wall_s += started.elapsed().as_secs_f64();
        p
    }

    /// Advances until the simulated time reaches `t` \[s\] (on the step grid, at most the end).
    pub fn advance_to(&mut self, t: f64) -> Result<Progress> {
        let started = Instant::now();
        let mut progress = self.progress();
        let half_step = 0.5 * self.step_length();
        while progress == Progress::Running && self.time() < t - half_step {
            progress = self.step_inner()?;
        }
        self.wall_s += started.elapsed().as_secs_f64();
        Ok(progress)
    }

    /// Steps to the end and returns every sample; `progress` receives the simulated time about
    /// 200 times. The whole run stays in memory: for long runs use [`Simulator::run_streaming`].
    pub fn run_to_end(self, progress: &mut dyn FnMut(f64)) -> Result<RunOutput> {
        let mut collect = Collect {
            signals: Signals::default(),
            progress,
        };
        let mut output = self.run_streaming(usize::MAX, &mut collect)?;
        output.signals = collect.signals;
        Ok(output)
    }

    /// Steps to the end (or until `sink` stops the run), handing the samples to `sink` in chunks
    /// of `chunk_samples` (the last one may be shorter) as the run makes them, so that memory
    /// does not grow with the run's length. The output returned has no samples (they all went to
    /// `sink`); its `stopped` says whether the sink stopped the run.
    ///
    /// ```
    /// use std::ops::ControlFlow;
    /// use twin::{signals::Signals, sim::SampleSink, Scenario, Simulator};
    /// struct Peak(f64);
    /// impl SampleSink for Peak {
    ///     fn samples(&mut self, chunk: &Signals) -> ControlFlow<()> {
    ///         self.0 = chunk.orbit_radius().into_iter().fold(self.0, f64::max);
    ///         ControlFlow::Continue(())
    ///     }
    /// }
    /// let text = "preset = \"bench\"\n[simulation]\nduration = 0.02\n";
    /// let scenario = Scenario::from_toml(text, "example", "example")?;
    /// let mut peak = Peak(0.0);
    /// let output = Simulator::new(&scenario)?.run_streaming(64, &mut peak)?;
    /// assert!(output.signals.is_empty() && !output.stopped && peak.0 > 0.0);
    /// # Ok::<(), twin::TwinError>(())
    /// ```
    pub fn run_streaming(
        mut self,
        chunk_samples: usize,
        sink: &mut dyn SampleSink,
    ) -> Result<RunOutput> {
        let started = Instant::now();
        let chunk_samples = chunk_samples.max(1);
        let total = match &self.engine {
            Engine::Fixed(_) => self.spec.sim.steps(),
            Engine::Reference(_) => self.spec.sim.samples,
        };
        let tick = (total / PROGRESS_TICKS).max(1);
        let mut n = 0usize;
        let mut stopped = false;
        // The sink's time is not the integration's.
        let mut sink_s = 0.0;
        loop {
            if sink.stop_requested() {
                stopped = true;
                break;
            }
            let progress = self.step_inner()?;
            if n.is_multiple_of(tick) {
                sink.progress(self.time());
            }
            n += 1;
            if self.signals.len() >= chunk_samples {
                let chunk = self.take_signals();
                let handed = Instant::now();
                let flow = sink.samples(&chunk);
                sink_s += handed.elapsed().as_secs_f64();
                if flow.is_break() {
                    stopped = true;
                    break;
                }
            }
            if progress == Progress::Ended {
                break;
            }
        }
        self.wall_s += started.elapsed().as_secs_f64() - sink_s;
        let mut output = self.finish()?;
        if !output.signals.is_empty() {
            // The last chunk: a sink that asked to stop still gets the samples up to the stop.
            let _ = sink.samples(&output.signals);
            output.signals = Signals::default();
        }
        output.stopped = stopped;
        Ok(output)
    }

    /// Takes the samples made since the last call (or the start), leaving none: a caller that
    /// steps the run itself hands them on in chunks and keeps memory bounded.
    pub fn take_signals(&mut self) -> Signals {
        let capacity = self.signals.len();
        std::mem::replace(&mut self.signals, Signals::with_capacity(capacity))
    }

    /// Ends the run: records the last sample (unless it diverged) and returns the signals, the
    /// step counts, the wall time and the failure.
    pub fn finish(mut self) -> Result<RunOutput> {
        let started = Instant::now();
        if !self.closed {
            self.closed = true;
            if let Err(e) = self.sample_now() {
                self.failure = Some(e);
            }
        }
        self.wall_s += started.elapsed().as_secs_f64();
        let (model, steps, rejected_steps) = match &self.engine {
            Engine::Fixed(_) => (self.spec.sim.model, self.k as u64, 0),
            Engine::Reference(r) => {
                let (a, rej) = r.stats();
                (ModelKind::Reference, a, rej)
            }
        };
        Ok(RunOutput {
            t_end: self.last_sample_t,
            signals: self.signals,
            stopped: false,
            model,
            steps,
            rejected_steps,
            wall_s: self.wall_s,
            failure: self.failure,
        })
    }

    /// Sets the prescribed motor's speed from now on \[rad/s\] (a step in θ̇, θ continuous). Only
    /// for a prescribed drive (`drive.profile` = constant, ramp or points).
    pub fn set_motor_speed(&mut self, omega: f64) -> Result<()> {
        let input = |allowed: String| TwinError::Input {
            input: "motor speed".into(),
            value: omega,
            unit: "rad/s",
            allowed,
        };
        if !(omega.is_finite() && (0.0..=MAX_MOTOR_SPEED).contains(&omega)) {
            return Err(input(format!(
                "allowed 0 ..= {MAX_MOTOR_SPEED:.1} rad/s (1e5 rpm)"
            )));
        }
        let t = self.time();
        self.drive = self.drive.with_speed_from(t, omega).ok_or_else(|| {
            input(
                "allowed for a prescribed drive only (this motor is torque-driven: set its torque)"
                    .into(),
            )
        })?;
        self.inputs_changed()
    }

    /// Sets the torque-driven motor's torque from now on \[N m\] (in place of its law). Only for
    /// a torque-driven motor.
    pub fn set_motor_torque(&mut self, torque: f64) -> Result<()> {
        let input = |allowed: &str| TwinError::Input {
            input: "motor torque".into(),
            value: torque,
            unit: "N m",
            allowed: allowed.into(),
        };
        if !torque.is_finite() {
            return Err(input("allowed finite values"));
        }
        let Drive::Torque { omega, .. } = self.drive else {
            return Err(input(
                "allowed for a torque-driven motor only (this drive prescribes the speed: set the speed)",
            ));
        };
        self.drive = Drive::Torque {
            omega,
            law: MotorLaw::Constant { torque },
        };
        self.forces = forces_for(&self.spec, &self.drive);
        self.inputs_changed()
    }

    /// Applies a force \[N\] at a station's point (world frame) from now on, until set again.
    pub fn set_station_force(&mut self, station: Station, force: Vector3<f64>) -> Result<()> {
        if let Some(bad) = force.iter().find(|v| !v.is_finite()) {
            return Err(TwinError::Input {
                input: format!("force at the {} station", station.name()),
                value: *bad,
                unit: "N",
                allowed: "allowed finite values".into(),
            });
        }
        let external = self.external.get_or_insert_with(WrenchSet::default);
        external[station as usize].force = force;
        if external.iter().all(|w| w.force == Vector3::zeros()) {
            self.external = None;
        }
        self.inputs_changed()
    }

    fn inputs_changed(&mut self) -> Result<()> {
        if let Engine::Reference(r) = &mut self.engine {
            r.restart(&self.spec, &self.drive, &self.forces, self.external)?;
        }
        Ok(())
    }

    fn progress(&self) -> Progress {
        let ended = match &self.engine {
            Engine::Fixed(_) => self.k >= self.spec.sim.steps(),
            Engine::Reference(r) => r.at_end(),
        };
        if ended || self.closed {
            Progress::Ended
        } else {
            Progress::Running
        }
    }

    fn step_length(&self) -> f64 {
        match &self.engine {
            Engine::Fixed(_) => self.spec.sim.dt,
            Engine::Reference(_) => self.spec.sim.sample_dt(),
        }
    }

    fn step_inner(&mut self) -> Result<Progress> {
        if self.progress() == Progress::Ended {
            return Ok(Progress::Ended);
        }
        if let Err(e) = self.sample_now() {
            // A divergence: the run ends at this sample.
            self.failure = Some(e);
            self.closed = true;
            return Ok(Progress::Ended);
        }
        let Simulator {
            spec,
            drive,
            forces,
            engine,
            external,
            k,
            theta_next,
            buffers,
            work,
            pending_drive,
            ..
        } = self;
        match engine {
            Engine::Fixed(d) => {
                forces.advance(
                    &mut buffers.element_state,
                    &buffers.element_rate,
                    spec.sim.dt,
                );
                d.advance(*theta_next, spec.sim.dt)?;
                if let Some(w) = d.step_drive_work() {
                    work.input += w - *pending_drive;
                }
                *k += 1;
            }
            Engine::Reference(r) => {
                if let Err(e) = r.advance(spec, drive, forces, *external) {
                    match e {
                        TwinError::Diverged { .. } => {
                            self.failure = Some(e);
                            self.closed = true;
                            return Ok(Progress::Ended);
                        }
                        other => return Err(other),
                    }
                }
            }
        }
        Ok(self.progress())
    }

    /// The loads, the friction and (on the sampling grid) the sample at the present time.
    fn sample_now(&mut self) -> Result<()> {
        let result = self.load_and_sample();
        if let Some(&t) = self.signals.time.last() {
            self.last_sample_t = t;
        }
        result
    }

    fn load_and_sample(&mut self) -> Result<()> {
        let Simulator {
            spec,
            drive,
            forces,
            engine,
            buffers,
            signals,
            external,
            k,
            theta_next,
            work,
            pending_drive,
            ..
        } = self;
        match engine {
            Engine::Reference(r) => r.record(
                spec,
                drive,
                forces,
                external.as_ref(),
                buffers,
                signals,
                work,
            ),
            Engine::Fixed(d) => {
                let (rig, sim) = (&spec.rig, &spec.sim);
                let t = *k as f64 * sim.dt;
                let q = d.kinematics(&mut buffers.stations);
                forces.apply(
                    t,
                    &buffers.stations,
                    &buffers.element_state,
                    &mut buffers.wrenches,
                    &mut buffers.slips,
                    &mut buffers.element_rate,
                );
                if let Some(external) = external {
                    add_wrenches(&mut buffers.wrenches, external);
                }
                let motion = drive.motion(t);
                *theta_next = drive.motion((*k + 1) as f64 * sim.dt).map(|m| m.0);
                let ctx = StepContext {
                    t,
                    dt: sim.dt,
                    theta_next: *theta_next,
                    forces,
                };
                let friction = d.resolve(&ctx, &q, buffers)?;
                // The power balance every step: each step's power over its step.
                let motor_torque =
                    motor_torque(forces.drive_torque(&buffers.stations), motion, |alpha| {
                        d.motor_torque_to_hold(rig, alpha)
                    });
                let sampled = *k % sim.steps_per_sample == 0;
                let drive_power = motor_torque * q.theta_rate;
                let input = drive_power + external_power(external.as_ref(), &buffers.stations);
                let power = sample::power(forces, buffers, t, input, friction, d.dissipation());
                let work_now = *work;
                *pending_drive = drive_power * sim.dt;
                work.add(power, sim.dt);
                if !sampled {
                    return Ok(());
                }
                let energy = d.energy(rig, &q)
                    + forces.potential_energy(t, &buffers.stations, &buffers.element_state);
                forces.observe(
                    t,
                    &buffers.stations,
                    &buffers.element_state,
                    &mut buffers.observation,
                );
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
                        work: work_now,
                    },
                );
                d.record(signals);
                check_sample(spec, t, &q, &buffers.stations)
            }
        }
    }
}

/// Samples the signals' buffers hold before they grow.
const INITIAL_CAPACITY: usize = 4096;

/// Progress is reported about this many times per run.
const PROGRESS_TICKS: usize = 200;

/// The largest motor speed an input may set \[rad/s\] (1e5 rpm, as for scenarios).
const MAX_MOTOR_SPEED: f64 = 1.0e5 * std::f64::consts::PI / 30.0;

/// The force elements of a spec's dynamics for a drive.
fn forces_for(spec: &RunSpec, drive: &Drive) -> ForceSet {
    let (rig, geometry, step) = (&spec.rig, &spec.geometry, Some(spec.sim.dt));
    match spec.sim.model {
        ModelKind::Segmented => ForceSet::for_segmented(rig, geometry, drive, step),
        ModelKind::Multibody => ForceSet::for_rig(rig, geometry, drive, step),
        ModelKind::Reference => ForceSet::for_rig(rig, geometry, drive, None),
    }
}

/// The power external station forces put into the rig \[W\].
fn external_power(external: Option<&WrenchSet>, stations: &StationSet) -> f64 {
    external.map_or(0.0, |e| {
        e.iter()
            .zip(stations)
            .map(|(w, s)| w.force.dot(&s.velocity) + w.torque.z * s.spin_rate)
            .sum()
    })
}

/// Runs the spec's model to the end; `progress` receives the simulated time now and then.
pub fn run(spec: &RunSpec, progress: &mut dyn FnMut(f64)) -> Result<RunOutput> {
    Simulator::from_spec(spec.clone())?.run_to_end(progress)
}
