//! The drill-string rig twin.
//!
//! Data flows one way: a [`Scenario`] (TOML) becomes a validated [`RunSpec`] (the immutable
//! [`RigModel`], its [`Drive`], the [`SimSettings`]); a [`Simulator`] advances the rapier
//! `multibody`, the segmented shaft or the independent `reference` model, all driven by the same
//! `forces` through the shaft's `stations`, into sampled [`Signals`]; `summary` turns them into
//! figures (spectra through `twin-signal`). The recordings are `twin-recording`'s.
//!
//! Run a scenario, change an input between steps, and take what it produced:
//!
//! ```
//! # let text = "preset = \"bench\"\n[simulation]\nduration = 0.05\n";
//! let scenario = twin::Scenario::from_toml(text, "scenario.toml", "example")?;
//! let mut sim = twin::Simulator::new(&scenario)?;
//! sim.advance_to(0.02)?;
//! sim.set_motor_speed(50.0)?; // rad/s, from now on
//! let output = sim.run_to_end(&mut |_t| {})?;
//! # assert!(output.failure.is_none());
//! # Ok::<(), twin::TwinError>(())
//! ```
//!
//! Errors are typed ([`TwinError`]), their causes kept as sources; [`TwinError::report`] gives
//! the whole chain on one line, as the command line prints it. A run that diverges ends there
//! and keeps its signals up to the failure:
//!
//! ```
//! use twin::{Divergence, TwinError};
//! let typo = "preset = \"bench\"\n[disc]\nmas = 2.5\n";
//! let e = twin::Scenario::from_toml(typo, "typo.toml", "typo").unwrap_err();
//! assert!(matches!(e, TwinError::ScenarioSyntax { .. }));
//! assert!(e.report().starts_with("scenario typo.toml: field `disc.mas`"));
//!
//! let text = "preset = \"bench\"\n[simulation]\nmax_displacement = 1e-4\n\
//!             [simulation.initial]\nvx = 1.0\n";
//! let scenario = twin::Scenario::from_toml(text, "push.toml", "push")?;
//! let output = twin::Simulator::new(&scenario)?.run_to_end(&mut |_t| {})?;
//! match &output.failure {
//!     Some(TwinError::Diverged { t, reason: Divergence::Runaway { distance, limit } }) => {
//!         assert!(distance > limit && *t < 1e-3);
//!     }
//!     other => panic!("expected a runaway, got {other:?}"),
//! }
//! assert!(output.signals.len() > 1);
//! # Ok::<(), twin::TwinError>(())
//! ```

pub mod derived;
pub mod dopri5;
pub mod error;
pub mod fluid;
pub mod forces;
pub mod model;
pub mod multibody;
pub mod params;
pub mod presets;
pub mod reference;
pub mod scenario;
pub mod segmented;
pub mod signals;
pub mod sim;
pub mod state;
pub mod stations;
pub mod summary;
pub mod whirl_check;

pub use error::{AssemblyError, Divergence, Result, SyntaxError, TwinError};
pub use model::{Drive, RigModel, RunSpec, SimSettings};
pub use scenario::{ModelKind, Scenario};
pub use signals::Signals;
pub use sim::{Progress, SimState, Simulator};
