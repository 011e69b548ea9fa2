//! The validated simulation settings and the run: a scenario checked once, with the time step
//! against the rig's stiffest element.

use super::checks::{positive, within};
use super::*;

/// Validated simulation settings.
#[derive(Clone, Debug, PartialEq)]
pub struct SimSettings {
    /// Simulated time \[s\].
    pub(crate) duration: f64,
    /// Multibody time step \[s\].
    pub(crate) dt: f64,
    /// Number of multibody steps between samples \[-\].
    pub(crate) steps_per_sample: usize,
    /// Number of samples after the initial one \[-\].
    pub(crate) samples: usize,
    /// Model to use.
    pub(crate) model: ModelKind,
    /// N: rigid segments of the segmented shaft \[-\].
    pub(crate) segments: usize,
    /// The segmented shaft's solver.
    pub(crate) segmented_solver: crate::scenario::SegmentedSolver,
    /// Reference integrator tolerances \[-\], [state units].
    pub(crate) rtol: f64,
    pub(crate) atol: f64,
    /// Divergence radius \[m\].
    pub(crate) max_displacement: f64,
    /// Start from the static equilibrium.
    pub(crate) start_at_equilibrium: bool,
    /// Offsets from the starting configuration.
    pub(crate) initial: InitialSpec,
}

impl SimSettings {
    /// Simulated time \[s\].
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Multibody time step \[s\].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Number of multibody steps between samples \[-\].
    pub fn steps_per_sample(&self) -> usize {
        self.steps_per_sample
    }

    /// Number of samples after the initial one \[-\].
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Model to use.
    pub fn model(&self) -> ModelKind {
        self.model
    }

    /// N: rigid segments of the segmented shaft \[-\].
    pub fn segments(&self) -> usize {
        self.segments
    }

    /// The segmented shaft's solver.
    pub fn segmented_solver(&self) -> crate::scenario::SegmentedSolver {
        self.segmented_solver
    }

    /// Reference integrator tolerances \[-\], [state units].
    pub fn rtol(&self) -> f64 {
        self.rtol
    }

    pub fn atol(&self) -> f64 {
        self.atol
    }

    /// Divergence radius \[m\].
    pub fn max_displacement(&self) -> f64 {
        self.max_displacement
    }

    /// Start from the static equilibrium.
    pub fn start_at_equilibrium(&self) -> bool {
        self.start_at_equilibrium
    }

    /// Offsets from the starting configuration.
    pub fn initial(&self) -> &InitialSpec {
        &self.initial
    }
}

impl SimSettings {
    /// Sampling interval \[s\].
    pub fn sample_dt(&self) -> f64 {
        self.dt * self.steps_per_sample as f64
    }

    /// Time of sample k \[s\], computed from the integer index (no accumulated rounding).
    pub fn sample_time(&self, k: usize) -> f64 {
        (k * self.steps_per_sample) as f64 * self.dt
    }

    /// Number of multibody steps of the whole run.
    pub fn steps(&self) -> usize {
        self.samples * self.steps_per_sample
    }
}

/// A validated run: the rig, its drive and the simulation settings, built once from a scenario.
#[derive(Clone, Debug)]
pub struct RunSpec {
    /// Scenario name.
    pub(crate) name: String,
    /// The scenario text.
    pub(crate) scenario_text: String,
    /// The rig.
    pub(crate) rig: RigModel,
    /// The drive.
    pub(crate) drive: Drive,
    /// The simulation.
    pub(crate) sim: SimSettings,
    /// The rig's shapes.
    pub(crate) geometry: RigGeometry,
}

impl RunSpec {
    /// Scenario name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The scenario text.
    pub fn scenario_text(&self) -> &str {
        &self.scenario_text
    }

    /// The rig.
    pub fn rig(&self) -> &RigModel {
        &self.rig
    }

    /// The drive.
    pub fn drive(&self) -> &Drive {
        &self.drive
    }

    /// The simulation.
    pub fn sim(&self) -> &SimSettings {
        &self.sim
    }

    /// The rig's shapes.
    pub fn geometry(&self) -> &RigGeometry {
        &self.geometry
    }
}

impl RunSpec {
    /// Validates a scenario; `model` overrides the scenario's `simulation.model`.
    pub fn new(scenario: &Scenario, model: Option<ModelKind>) -> Result<Self> {
        let rig = RigModel::new(scenario.rig.clone())?;
        let geometry = RigGeometry::new(rig_dimensions(&rig)).map_err(|e| match e {
            geometry::GeometryError::DoesNotFit {
                field,
                value,
                allowed,
                also,
            } => {
                // The field of the relation that the scenario wrote, if it wrote one but `field`.
                let (field, value) = std::iter::once((field, value))
                    .chain(also)
                    .find(|(f, _)| scenario.set_fields.contains(*f))
                    .unwrap_or((field, value));
                TwinError::OutOfRange {
                    field: field.to_owned(),
                    value,
                    unit: "m",
                    allowed,
                }
            }
        })?;
        let drive = Drive::new(&scenario.drive)?;
        let s = &scenario.simulation;
        let duration = within("simulation.duration", s.duration, "s", 1.0e-6, 1.0e5)?;
        let dt = within("simulation.dt", s.dt, "s", 1.0e-9, 1.0e-2)?;
        let sample_dt = match s.sample_dt {
            None => dt,
            Some(v) => within("simulation.sample_dt", v, "s", dt, duration)?,
        };
        let ratio = sample_dt / dt;
        let steps_per_sample = ratio.round() as usize;
        if (ratio - steps_per_sample as f64).abs() > 1e-9 * ratio {
            return Err(TwinError::Inconsistent {
                message: format!(
                    "`simulation.sample_dt` = {sample_dt} s must be a whole multiple of `simulation.dt` = {dt} s"
                ),
            });
        }
        let samples = (duration / sample_dt + 1e-9).floor() as usize;
        if samples == 0 {
            return Err(TwinError::OutOfRange {
                field: "simulation.duration".into(),
                value: duration,
                unit: "s",
                allowed: format!("must hold at least one sample of {sample_dt} s"),
            });
        }
        if samples > 50_000_000 {
            return Err(TwinError::OutOfRange {
                field: "simulation.duration".into(),
                value: duration,
                unit: "s",
                allowed: format!("at most 5e7 samples of {sample_dt} s"),
            });
        }
        let rtol = within("simulation.rtol", s.rtol, "", 1.0e-14, 1.0e-2)?;
        let atol = within("simulation.atol", s.atol, "", 1.0e-20, 1.0)?;
        let max_displacement = positive("simulation.max_displacement", s.max_displacement, "m")?;
        let i = &s.initial;
        for (field, value, unit) in [
            ("simulation.initial.x", i.x, "m"),
            ("simulation.initial.y", i.y, "m"),
            ("simulation.initial.z", i.z, "m"),
            ("simulation.initial.psi", i.psi, "rad"),
            ("simulation.initial.vx", i.vx, "m/s"),
            ("simulation.initial.vy", i.vy, "m/s"),
            ("simulation.initial.vz", i.vz, "m/s"),
            ("simulation.initial.psi_rate", i.psi_rate, "rad/s"),
        ] {
            finite(field, value, unit)?;
        }
        let model = model.unwrap_or(s.model);
        if !(3..=201).contains(&s.segments) {
            return Err(TwinError::OutOfRange {
                field: "simulation.segments".into(),
                value: s.segments as f64,
                unit: "",
                allowed: "a whole number of segments in [3, 201]".into(),
            });
        }
        let sim = SimSettings {
            duration,
            dt,
            steps_per_sample,
            samples,
            model,
            segments: s.segments,
            segmented_solver: s.segmented_solver,
            rtol,
            atol,
            max_displacement,
            start_at_equilibrium: s.start_at_equilibrium,
            initial: i.clone(),
        };
        let spec = RunSpec {
            name: scenario.name.clone(),
            scenario_text: scenario.text.clone(),
            rig,
            drive,
            sim,
            geometry,
        };
        spec.check_time_step()?;
        Ok(spec)
    }

    /// The segmented shaft's explicit bending springs and bottom bearing: symplectic Euler is
    /// stable for ω dt < 2; its chain's highest mode (an unresolved segment rocking, far above
    /// any physical interest) must stay below `SEGMENTED_OMEGA_DT` = 1.6. Returns the mass of
    /// one segment \[kg\], for the contacts' check.
    fn check_segmented_step(&self) -> Result<f64> {
        let shaft = &self.rig.params().shaft;
        // The explicit limit is the undamped frequency's.
        let mut spec = shaft_spec(&self.rig);
        for b in spec.bearings.iter_mut().flatten() {
            (b.cxx, b.cyy) = (0.0, 0.0);
        }
        let segmented = |source| TwinError::SegmentedShaft {
            segments: self.sim.segments,
            source,
        };
        let chain = twin_modal::Segmented::new(&spec, self.sim.segments).map_err(segmented)?;
        let top = twin_modal::modes(&chain, 0.0)
            .map_err(segmented)?
            .last()
            .map_or(0.0, |m| m.omega);
        let seg = chain.segment_inertia();
        // A bearing's spring on its end segment, rocking about the segment's other end.
        let on_segment = |k: [f64; 2]| {
            (k[0].max(k[1]) * seg.length * seg.length
                / (seg.transverse_inertia + 0.25 * seg.mass * seg.length * seg.length))
                .sqrt()
        };
        let bottom = on_segment(shaft.bottom_bearing().stiffness);
        let top_bearing = shaft.top_bearing().map_or(0.0, |b| on_segment(b.stiffness));
        let (element, omega) = [
            (
                "the segmented shaft's highest bending mode (simulation.segments)",
                top,
            ),
            (
                "the bottom bearing (shaft.bearing_stiffness, shaft.bearing_stiffness_y)",
                bottom,
            ),
            (
                "the top bearing (shaft.top_bearing_stiffness, shaft.top_bearing_stiffness_y)",
                top_bearing,
            ),
        ]
        .into_iter()
        .fold(("", 0.0), |a, b| if b.1 > a.1 { b } else { a });
        if omega * self.sim.dt > SEGMENTED_OMEGA_DT {
            return Err(TwinError::StepTooCoarse {
                dt: self.sim.dt,
                element: element.to_owned(),
                omega,
                omega_dt: omega * self.sim.dt,
                limit: SEGMENTED_OMEGA_DT,
                dt_max: SEGMENTED_OMEGA_DT / omega,
            });
        }
        Ok(seg.mass)
    }

    /// Refuses a multibody step too coarse for the stiffest element, and a sampling interval
    /// too coarse to resolve it (Nyquist) for either model.
    fn check_time_step(&self) -> Result<()> {
        let spin = self.drive.max_speed();
        let bodies = match self.sim.model {
            ModelKind::Segmented => {
                let segment_mass = self.check_segmented_step()?;
                let p = self.rig.params();
                ContactBodies::Segmented {
                    disc_mass: p.disc.mass + p.imbalance.mass + segment_mass,
                    segment_mass,
                }
            }
            ModelKind::Multibody | ModelKind::Reference => ContactBodies::Lumped,
        };
        let mut elements = self
            .rig
            .element_frequencies(self.drive.is_prescribed(), bodies);
        elements.push(("the spin (drive speed)".to_owned(), spin));
        let (element, omega) =
            elements.into_iter().fold(
                ("".to_owned(), 0.0),
                |acc, e| if e.1 > acc.1 { e } else { acc },
            );
        let dt = match self.sim.model {
            ModelKind::Multibody | ModelKind::Segmented => self.sim.dt,
            // The reference steps adaptively; its samples must still resolve the fastest mode.
            ModelKind::Reference => self.sim.sample_dt() / 4.0,
        };
        let omega_dt = omega * dt;
        if omega_dt > MAX_OMEGA_DT {
            let dt_max = MAX_OMEGA_DT / omega;
            return Err(TwinError::StepTooCoarse {
                dt: self.sim.dt,
                element,
                omega,
                omega_dt,
                limit: MAX_OMEGA_DT,
                dt_max: match self.sim.model {
                    ModelKind::Multibody | ModelKind::Segmented => dt_max,
                    ModelKind::Reference => 4.0 * dt_max,
                },
            });
        }
        Ok(())
    }
}
