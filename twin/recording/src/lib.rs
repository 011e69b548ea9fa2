//! All Rerun code of the twin: the recordings of a run, a probe analysis, the modes (Campbell), a
//! calibration and a speed sweep, each with its default layout (blueprint), written through one
//! atomic writer.
//!
//! The run recording's schema (timeline `sim_time`, seconds; every path with its archetype and
//! unit in `docs/recording-schema.md`):
//! - `/rig/...` — the rig in 3-D, world frame, z up: `tank`, `rock`, `casing`, `rub_screw`, `shaft`
//!   (a line strip through the bottom support, the rub screw's station, the disc and the motor;
//!   gaps and deflections magnified by the factor in the view's name), `disc` (transform over time: the
//!   disc centre and its spin angle; `disc/body` the disc, `disc/imbalance` the mass m_u).
//! - `/orbit/disc` — the disc centre's orbit (X, Y, Z − Z₀) at true scale, drawn in mm: a trail of the last
//!   `TRAIL_S` seconds and `/orbit/disc/now` the current point.
//! - `/signals/disc/{x,y,z}` \[m\], `/signals/disc/spin_speed` and `/signals/motor/speed` [rad/s],
//!   `/signals/disc/psi` (ψ) \[rad\], `/signals/disc/orbit_radius` \[m\], `/signals/energy` \[J\],
//!   `/signals/work/{drive,dissipated}` (the drive's work and the energy dissipated since the start) \[J\].
//! - `/signals/drive/{motor_torque,torque_on_bit,rub_torque}` [N m], `.../{weight_on_bit,axial_load}`
//!   \[N\], `.../stuck` (1 while the bit sticks) and `.../tachometer` (the once-per-revolution pulse
//!   of the motor's keyphasor: 1 at the first sample of each turn).
//! - `/rig/water` — the liquid up to its free surface (in water), `/rig/water/surface` the
//!   sloshing free surface (elevation magnified like the deflections); `/fluid/added_mass` \[kg\] and
//!   `/fluid/modes/{n}/{x,y}` the sloshing modes' displacements relative to the disc \[m\].
//! - `/tf/map/image` — the time–frequency map of X (Hann spectrogram, dB), `/tf/map/order_*` the
//!   order lines ½X, 1X … 5X over it, `/tf/map/ticks` frequency labels, `/tf/axes` how to read it.
//! - `/spectra/{x,y}` — single-sided amplitude spectra of X and Y over the run's end [m vs Hz].
//! - `/contacts/{casing,rub_screw}/{normal_force,friction_force}` \[N\], `.../state` (1 in contact),
//!   and at the contact instants `.../point` (world \[m\]) and `.../arrow` (the contact force on the
//!   moving body, at most `ARROW_LENGTH` long).
//!
//! A run's recording is written as the run goes (`RunRecorder`), through `RrdStream`: the `.rrd`
//! encoder on this process's temporary file, with a live viewer beside it when asked.
//! - `/scenario` (the scenario text) and `/summary` (the run's figures), as text documents.

pub mod analysis;
pub mod calibration;
mod common;
pub mod live;
pub mod modes;
mod rrd_file;
pub mod run;
pub mod sweep;
pub mod writer;

pub use common::TIMELINE;
pub use rrd_file::{viewer_listening, Live, RrdStream};
pub use run::{deflection_scale, gap_scale, write_recording, RunRecorder};
pub use writer::{
    commit_together, partial_path, write_atomically, write_atomically_with, write_pending,
    PendingFile, RecordingError, WriteError, APP_ID, GIT_COMMIT, VERSION,
};
