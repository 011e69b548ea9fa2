//! The flexible shaft in the time domain (`simulation.model = "segmented"`): N rigid segments,
//! the time-domain counterpart of the linear chain in `modal::segmented`. One model, two solvers
//! (`simulation.segmented_solver`):
//!
//! - `articulated` (default, `articulated.rs`): Featherstone's articulated-body algorithm on the
//!   chain's joint coordinates, O(N) per step: 11 µs a step for the bench at N = 21 with the rub
//!   on, 1.1 times real time at the step the chain needs, 50 times faster than the engine's
//!   multibody;
//! - `rapier` (`rapier.rs`): the same tree as a rapier3d-f64 multibody (dense joint-space mass
//!   matrix, O(N³) per step); kept as the independent implementation the articulated solver is
//!   checked against (`tests/segmented_shaft.rs`).
//!
//! The tree, rooted at a fixed frame; the shaft hangs from the motor:
//! - `frame` → `lateral` → `motor`: the top's lateral play in a top bearing
//!   (`shaft.top_bearing_stiffness`: prismatic along the fixed x and y, its springs explicit as
//!   the bottom bearing's, its dampers implicit; without one it is locked, the top pinned), then
//!   revolute about z at the top (z = L), motor inertia J_M; driven by the prescribed profile or
//!   by the motor torque.
//! - `motor` → `segment[N−1]` → … → `segment[0]`: segment s is the rigid cylinder of the shaft over
//!   [sℓ, (s+1)ℓ], ℓ = L/N (mass ρAℓ, transverse inertia m(3r² + ℓ²)/12 about its centre, polar
//!   m r²/2). Each joint is at the segment's top node:
//!   - at the top, pinned to the motor: lateral translation locked (the top bearing), the axial
//!     slide Z free with the axial spring K_ZZ and damper C_ZZ, tilt free (zero end moment), the
//!     twist with the torsion spring GJ/ℓ;
//!   - between segments, spherical: bending springs on the relative tilts (the kinks), torsion
//!     springs GJ/ℓ on the relative twist. The bending springs are EI/ℓ on each kink for
//!     Euler–Bernoulli sections (the bending energy ½EIκ²ℓ of a length ℓ); with shear
//!     (`shaft.beam = "timoshenko"`, the default) the joints' moments are C⁻¹ of the kinks, C
//!     the chain's tridiagonal bending-and-shear compliance (`twin_modal::ShearCompliance`),
//!     one O(N) solve a step, as `modal::segmented` builds the linear chain.
//! - The disc is rigidly fixed to its segment at its station, a rigid body with its full inertia
//!   (ρπR²t, J_d = m(3R² + t²)/12 diametral, J_p = mR²/2 polar) and the imbalance m_u at e as part
//!   of its mass properties, so spin, gyroscopics and imbalance forces come from the inertia.
//! - The bottom bearing (z = 0) is a force element (`forces::Bearing`, k_b and c_b at the bit
//!   station); a tree cannot close the loop, and a stiff spring is what a real bearing is.
//!
//! Integration (both solvers): symplectic Euler at the fixed step. The bending springs are
//! explicit (no numerical damping of the modes of interest); the chain's highest mode, a segment
//! rocking far above any physical interest, bounds the step (ω dt < 1.6,
//! `RunSpec::check_segmented_step`). The torsion and axial springs and their dampers are implicit:
//! the segments' polar inertia is tiny (2e-7 kg m² for the bench), their torsion modes reach
//! 40 kHz, and an explicit torsion spring would need steps below 8 µs. Implicit Euler damps a
//! torsion mode by ζ ≈ ω dt/2 (0.006 for the bench's 91 Hz torsion at 2e-5 s).
//!
//! Damping: lateral, mass-proportional and stationary (external): −α m v on every segment and the
//! disc, α = C_XX/(M + m_u), the lumped model's decay rate for every mode; material (internal,
//! `shaft.material_damping` β): β EI/ℓ on each joint's relative tilt rate, implicit, a damping
//! ratio βω/2 that leaves the modes of interest nearly undamped and kills the chain's unresolved
//! top modes; torsional, C_T/K_T times each joint's torsion stiffness (relative twist only).
//!
//! The liquid (`fluid.model = "confined"` or `"unbounded"`): strip theory where the body is wet,
//! each segment's and the disc's strips as a point mass on that body at the strips' centre
//! (`fluid::strip_added_mass_between`); it has no weight (an upward m_a g holds it) and no axial
//! inertia (a negative armature −Σm_a on the axial slide).
//!
//! The bit's dry friction: the articulated solver resolves it with an exact stop
//! (`SegmentedDynamics::hold_spin`), as the lumped multibody does; the rapier solver regularises
//! it below `BIT_SLIP_SPEED` (explicit on the bottom segment's tiny polar inertia, its speed
//! chatters about zero while the bit sticks).
//!
//! Not in this model: the axial load's softening of the lateral springs (eq 3: P0 = 100 N is 0.1 %
//! of the bench's Euler load) and the `paper` and `sloshing` fluid models (refused).

mod articulated;
mod rapier;

pub use articulated::ArticulatedShaft;
pub use rapier::SegmentedMultibody;

use crate::derived::pinned_static_shape;
use crate::error::{AssemblyError, Result, TwinError};
use crate::forces::spin_friction::{FrictionOutcome, SpinFriction};
use crate::forces::PointImpulse;
use crate::model::{shaft_spec, Drive, RigModel};
use crate::stations::{LumpedState, Station, StationSet, WrenchSet};
use nalgebra::Vector3;
use twin_modal::{SegmentInertia, Segmented, ShearCompliance};

/// Speed scale of the bit's regularised dry friction (solvers without `hold_spin`) [rad/s]: the
/// torque is the sliding torque times ω/√(ω² + ω_s²).
pub const BIT_SLIP_SPEED: f64 = 1.0e-2;

pub use crate::scenario::SegmentedSolver;

/// What the run loop needs from a solver of the segmented shaft. A step is: `apply`,
/// `begin_step`, the contacts' friction through [`PointImpulse`] (velocity level,
/// `forces::slip_friction`), `hold_spin` (if exact), `step`.
pub trait SegmentedDynamics: PointImpulse {
    /// Total mass of the shaft and the disc (with the imbalance) \[kg\].
    fn shaft_mass(&self) -> f64;
    /// Puts the shaft in the lumped state's configuration (see [`JointStart`]).
    fn set_state(&mut self, q: &LumpedState) -> Result<()>;
    /// The stations' kinematics: the motor; the disc's centre on the axis; the shaft axis at the
    /// rub screw's height on its segment; the bottom node (the bit, in the bottom bearing).
    fn kinematics(&self, out: &mut StationSet);
    /// Node positions along the shaft, bottom (z ≈ 0) to top (z = L) \[m\], for the recording.
    fn nodes(&self, out: &mut Vec<[f64; 3]>);
    /// Mechanical energy of the shaft \[J\]: kinetic energy of every body, gravity, and the springs
    /// (bending, torsion, axial). The force elements' energies (contacts, bearing) are added by
    /// the caller.
    fn energy(&self) -> f64;
    /// Power the shaft's own dampers dissipate \[W\]: the stationary lateral damping of every
    /// body, the material damping on the bending joints, the torsion and axial dampers.
    fn dissipation(&self) -> f64;
    /// A prescribed motor's work over the last step \[J\], where the solver accounts for it
    /// exactly (the torque the step applied over the step's turn).
    fn step_drive_work(&self) -> Option<f64> {
        None
    }
    /// Takes the stations' wrenches (each at its station's point, on the body that carries it)
    /// and the lateral damping for the next step.
    fn apply(&mut self, stations: &StationSet, wrenches: &WrenchSet);
    /// Prepares the step of `dt` \[s\] with the loads of `apply` (a prescribed motor lands on
    /// `theta_next` \[rad\]): what `PointImpulse` predicts from here on.
    fn begin_step(&mut self, theta_next: Option<f64>, dt: f64) -> Result<()>;
    /// Whether the solver resolves dry spin friction exactly (`hold_spin`); otherwise the caller
    /// regularises it into the station's wrench.
    fn exact_spin_friction(&self) -> bool {
        false
    }
    /// Resolves the station's dry spin friction for the next step with an exact stop in discrete
    /// time (`forces::spin_friction::resolve`: the torque that holds the station at rest after the
    /// step while within the static limit, the sliding torque otherwise) and takes it into the
    /// step. Call after `begin_step` and before `step`, with the same `theta_next` \[rad\] and `dt` \[s\].
    fn hold_spin(
        &mut self,
        friction: &SpinFriction,
        theta_next: Option<f64>,
        dt: f64,
    ) -> Result<FrictionOutcome> {
        let _ = (friction, theta_next, dt);
        Err(AssemblyError::NoExactSpinFriction.into())
    }
    /// Advances one step of `dt` \[s\]; a prescribed motor lands exactly on θ(t + dt) \[rad\].
    fn step(&mut self, theta_next: Option<f64>, dt: f64) -> Result<()>;
    /// The torque a prescribed motor applies to follow its profile at angular acceleration
    /// `alpha` [rad/s²]: J_M θ̈ plus the top joint's torsion spring and damper, which it drives [N m].
    fn motor_torque_to_hold(&self, alpha: f64) -> f64;
}

/// The lumped view of a segmented state: the disc centre's offset from its rest point (X, Y, Z),
/// the motor angle θ and the disc's angle φ (for the signals and the summaries).
pub fn lumped_state(stations: &StationSet, disc_height: f64) -> LumpedState {
    let motor = &stations[Station::Motor as usize];
    let disc = &stations[Station::Disc as usize];
    LumpedState {
        disc: disc.position - Vector3::new(0.0, 0.0, disc_height),
        disc_velocity: disc.velocity,
        theta: motor.angle,
        theta_rate: motor.spin_rate,
        phi: disc.angle,
        phi_rate: disc.spin_rate,
    }
}

/// A point on a segment: the segment and the height of the point above its bottom node \[m\].
#[derive(Clone, Copy, Debug)]
pub(crate) struct SegmentPoint {
    pub segment: usize,
    pub height: f64,
}

/// The disc as a rigid body.
#[derive(Clone, Copy, Debug)]
pub(crate) struct DiscBody {
    /// ρπR²t \[kg\].
    pub mass: f64,
    /// J_d: diametral inertia about its centre [kg m²].
    pub diametral_inertia: f64,
    /// J_p: polar inertia [kg m²].
    pub polar_inertia: f64,
    /// m_u \[kg\].
    pub imbalance_mass: f64,
    /// e: the imbalance's offset in the disc's frame, x and y \[m\].
    pub imbalance_offset: [f64; 2],
}

/// Everything both solvers build the shaft from, derived once from the model.
#[derive(Clone, Debug)]
pub(crate) struct ShaftLayout {
    /// N \[-\].
    pub segments: usize,
    /// One segment's length \[m\], mass \[kg\] and inertias [kg m²].
    pub inertia: SegmentInertia,
    /// The bending joints' compliance with the segments' shear (`shaft.beam`): their moments
    /// are C⁻¹ of their kinks, coupled along the chain (`twin_modal::ShearCompliance`); EI/ℓ
    /// joint by joint for Euler–Bernoulli sections.
    pub bending_compliance: ShearCompliance,
    /// β EI/ℓ: material damping on an interior joint's tilt rate [N m s/rad].
    pub bending_damping: f64,
    /// GJ/ℓ: an interior joint's torsion spring [N m/rad] (see `joint_torsion`).
    pub torsion: f64,
    /// (C_T/K_T) GJ/ℓ: an interior joint's torsion damper [N m s/rad].
    pub torsion_damping: f64,
    /// K_ZZ [N/m].
    pub axial: f64,
    /// C_ZZ [N s/m].
    pub axial_damping: f64,
    /// J_M: motor inertia [kg m²].
    pub motor_inertia: f64,
    /// The disc's body (without the liquid).
    pub disc: DiscBody,
    /// The liquid's added mass on each segment \[kg\] and its height above the segment's bottom
    /// node \[m\], then on the disc and its height above the disc's centre.
    pub added: Vec<(f64, f64)>,
    /// Where the disc's centre is on its segment.
    pub disc_point: SegmentPoint,
    /// Where the rub screw's station is on its segment.
    pub rub_screw_point: SegmentPoint,
    /// Height of the disc's mid-plane at rest \[m\].
    pub disc_height: f64,
    /// L: shaft length \[m\].
    pub length: f64,
    /// Mass-proportional lateral damping α [1/s].
    pub lateral_alpha: f64,
    /// Whether the motor follows a prescribed profile.
    pub prescribed: bool,
    /// The top bearing (`shaft.top_bearing_stiffness`): the lateral joint's springs and
    /// dampers along x and y; `None`: the top pinned to the motor.
    pub top_bearing: Option<crate::params::BearingAxes>,
    /// g [m/s²].
    pub gravity: f64,
}

impl ShaftLayout {
    pub fn new(model: &RigModel, drive: &Drive, segments: usize) -> Result<Self> {
        let p = model.params();
        let strip_theory = matches!(
            p.fluid.model,
            crate::params::FluidModel::Confined | crate::params::FluidModel::Unbounded
        );
        if (model.lateral_added_mass > 0.0 && !strip_theory) || model.slosh.is_some() {
            return Err(TwinError::Inconsistent {
                message: "simulation.model = \"segmented\" carries the liquid by strip theory \
                          only: fluid.model = \"confined\" or \"unbounded\" (or the multibody \
                          or reference model for \"paper\" and \"sloshing\")"
                    .into(),
            });
        }
        let spec = shaft_spec(model);
        let chain = Segmented::new(&spec, segments)
            .map_err(|source| TwinError::SegmentedShaft { segments, source })?;
        let inertia = chain.segment_inertia();
        let ell = inertia.length;
        let (disc_segment, disc_xi) = chain.disc_segment();
        let mut added = Vec::with_capacity(segments + 1);
        for s in 0..segments {
            let z0 = s as f64 * ell;
            let (m_a, z_a) = crate::fluid::strip_added_mass_between(p, z0, z0 + ell, false)?;
            added.push((m_a, z_a - z0));
        }
        let (m_a, z_a) = crate::fluid::strip_added_mass_between(p, 0.0, p.shaft.length, true)?;
        added.push((m_a, z_a - p.disc.height));
        let d = &spec.disc;
        let torsion = spec.shear_modulus * polar_area_moment(spec.diameter) / ell;
        let torsion_ratio = if p.shaft.torsional_stiffness > 0.0 {
            model.torsional_damping / p.shaft.torsional_stiffness
        } else {
            0.0
        };
        let rub_height = p.rub_screw.height.clamp(0.0, p.shaft.length);
        let rub_segment = ((rub_height / ell).floor() as usize).min(segments - 1);
        Ok(ShaftLayout {
            segments,
            inertia,
            bending_compliance: ShearCompliance::of(&spec, segments, disc_segment),
            bending_damping: p.shaft.material_damping * chain.joint_stiffness(),
            torsion,
            torsion_damping: torsion_ratio * torsion,
            axial: p.shaft.axial_stiffness,
            axial_damping: model.axial_damping,
            motor_inertia: p.motor.inertia,
            disc: DiscBody {
                mass: d.mass,
                diametral_inertia: d.diametral_inertia,
                polar_inertia: d.polar_inertia,
                imbalance_mass: model.imbalance_mass(),
                imbalance_offset: model.imbalance_offset,
            },
            added,
            disc_point: SegmentPoint {
                segment: disc_segment,
                height: disc_xi * ell,
            },
            rub_screw_point: SegmentPoint {
                segment: rub_segment,
                height: rub_height - rub_segment as f64 * ell,
            },
            disc_height: p.disc.height,
            length: p.shaft.length,
            lateral_alpha: model.lateral_damping / model.moving_mass,
            prescribed: drive.is_prescribed(),
            top_bearing: p.shaft.top_bearing(),
            gravity: model.gravity(),
        })
    }

    /// The disc's mass with the imbalance \[kg\].
    pub fn disc_mass(&self) -> f64 {
        self.disc.mass + self.disc.imbalance_mass
    }

    /// Total mass of the shaft and the disc (with the imbalance) \[kg\].
    pub fn shaft_mass(&self) -> f64 {
        self.segments as f64 * self.inertia.mass + self.disc_mass()
    }

    /// The liquid's total added mass \[kg\].
    pub fn added_total(&self) -> f64 {
        self.added.iter().map(|a| a.0).sum()
    }

    /// The bending joints' moments [N m] into `moments` for their kinks `kinks` \[rad\] (joint
    /// s's relative tilt about x and y, s = 0 … N − 2, bottom first), and the springs' energy
    /// ½ Σ φ·M \[J\]: the bending and the shear energy (`twin_modal::ShearCompliance`). O(N),
    /// no allocation.
    pub fn bending_moments(&self, kinks: &[[f64; 2]], moments: &mut [[f64; 2]]) -> f64 {
        moments.copy_from_slice(kinks);
        self.bending_compliance.moments_in_place(moments);
        kinks
            .iter()
            .zip(moments.iter())
            .map(|(phi, m)| 0.5 * (phi[0] * m[0] + phi[1] * m[1]))
            .sum()
    }

    /// Whether joint s (at the top of segment s) carries a bending spring and its damper: every
    /// joint but the top one, a pin.
    pub fn bends(&self, s: usize) -> bool {
        s + 1 < self.segments
    }

    /// Joint s's torsion spring [N m/rad] and damper [N m s/rad]. A joint between two segments
    /// stands for the shaft between their centres, a length ℓ: GJ/ℓ. The top joint stands for
    /// the half segment between the motor (rigid) and the top segment's centre: 2GJ/ℓ. So the
    /// chain's torsional stiffness from the motor to the centre of segment s is GJ over the true
    /// length, and the disc's torsion mode converges from the start (GJ/ℓ at the top would put the
    /// bench's at −2.3 % for N = 21).
    pub fn joint_torsion(&self, s: usize) -> (f64, f64) {
        let scale = if s + 1 == self.segments { 2.0 } else { 1.0 };
        (scale * self.torsion, scale * self.torsion_damping)
    }

    /// The joints' starting coordinates for a lumped state: the disc's lateral offset and velocity
    /// spread along the pinned shaft's static deflection shape (first order in the tilts), the
    /// twist ψ = φ − θ and its rate at the top joint.
    pub fn joint_start(&self, q: &LumpedState) -> JointStart {
        let n = self.segments;
        let ell = self.inertia.length;
        let (a, l) = (self.disc_height, self.length);
        let slope = |s: usize| {
            let (z0, z1) = (s as f64 * ell, (s + 1) as f64 * ell);
            (pinned_static_shape(z1, a, l) - pinned_static_shape(z0, a, l)) / ell
        };
        // Absolute small rotation of segment s: (−slope_y, slope_x) per unit disc offset.
        let tilt = |s: usize, x: f64, y: f64| {
            if s < n {
                [-slope(s) * y, slope(s) * x]
            } else {
                [0.0, 0.0]
            }
        };
        let mut rotation = vec![[0.0; 3]; n];
        let mut rate = vec![[0.0; 3]; n];
        for s in 0..n {
            let (t, tp) = (tilt(s, q.disc.x, q.disc.y), tilt(s + 1, q.disc.x, q.disc.y));
            let (w, wp) = (
                tilt(s, q.disc_velocity.x, q.disc_velocity.y),
                tilt(s + 1, q.disc_velocity.x, q.disc_velocity.y),
            );
            rotation[s] = [t[0] - tp[0], t[1] - tp[1], 0.0];
            rate[s] = [w[0] - wp[0], w[1] - wp[1], 0.0];
        }
        rotation[n - 1][2] = q.psi();
        rate[n - 1][2] = q.psi_rate();
        JointStart {
            theta: q.theta,
            theta_rate: q.theta_rate,
            axial: q.disc.z,
            axial_rate: q.disc_velocity.z,
            rotation,
            rate,
        }
    }
}

/// Starting joint coordinates of the chain.
#[derive(Clone, Debug)]
pub struct JointStart {
    /// θ \[rad\] and θ̇ [rad/s].
    pub theta: f64,
    pub theta_rate: f64,
    /// The axial slide Z \[m\] and Ż [m/s].
    pub axial: f64,
    pub axial_rate: f64,
    /// Each joint's relative rotation (x, y tilt, z twist), bottom joint first \[rad\].
    pub rotation: Vec<[f64; 3]>,
    /// Their rates [rad/s].
    pub rate: Vec<[f64; 3]>,
}

/// J = πd⁴/32: polar second moment of area of a solid round shaft \[m⁴\].
fn polar_area_moment(diameter: f64) -> f64 {
    std::f64::consts::PI * diameter.powi(4) / 32.0
}

/// The damper a step of `h` \[s\] carries on a joint's torsion or axial spring `k` [N m/rad,
/// N/m] with the rig's damper `c` [N m s/rad, N s/m] on it: max(c, hk), in both solvers. A step
/// of an unresolved spring needs hk (stiffness-proportional damping β = c/k ≥ h/2 keeps an
/// explicit spring stable at any frequency; an implicit spring −k(q + hq̇) is an explicit one on
/// a damper hk); where the rig's damper is at least that, the step carries the rig's damping
/// exactly, and below it the difference is numerical damping, which the energy balance shows.
pub(crate) fn step_damping(k: f64, c: f64, h: f64) -> f64 {
    c.max(h * k)
}

/// Builds the chosen solver of the segmented shaft.
pub fn build(
    solver: SegmentedSolver,
    model: &RigModel,
    drive: &Drive,
    dt: f64,
    segments: usize,
) -> Result<Box<dyn SegmentedDynamics>> {
    let layout = ShaftLayout::new(model, drive, segments)?;
    Ok(match solver {
        SegmentedSolver::Articulated => Box::new(ArticulatedShaft::new(layout)),
        SegmentedSolver::Rapier => Box::new(SegmentedMultibody::from_layout(layout, dt)?),
    })
}

/// Test support shared by the solvers' tests: the bench shaft whirling, tilted and spinning at
/// 1600 rpm, probed at a rim corner of its disc every 100th of 2000 steps.
#[cfg(test)]
pub(crate) mod whirl_probe {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
    use super::SegmentedDynamics;
    use crate::model::RunSpec;
    use crate::stations::{LumpedState, Station, StationKinematics, StationSet, WrenchSet};
    use crate::{ModelKind, Scenario};
    use nalgebra::Vector3;

    /// The bench, segmented, at 1600 rpm with the casing and the screw out of reach.
    pub(crate) fn bench() -> RunSpec {
        let text =
            "preset = \"bench\"\n[casing]\nclearance = 0.03\n[rub_screw]\nclearance = 0.02\n\
                    [drive]\nprofile = \"constant\"\nspeed_rpm = 1600.0\n\
                    [simulation]\nmodel = \"segmented\"\nduration = 0.1\ndt = 1.25e-5\n";
        let scenario = Scenario::from_toml(text, "test", "test").unwrap();
        RunSpec::new(&scenario, Some(ModelKind::Segmented)).unwrap()
    }

    /// Starts `shaft` (built from `spec`) offset and moving laterally at the drive's speed and
    /// steps it; at every 100th step, after `begin_step`, calls `probe` with the step's next
    /// angle, the disc's kinematics, the disc's rim point at the +x corner (world \[m\]) and the
    /// disc's radial direction to it (world, unit). `probe` takes that step itself.
    pub(crate) fn run<S: SegmentedDynamics + ?Sized>(
        spec: &RunSpec,
        shaft: &mut S,
        mut probe: impl FnMut(&mut S, Option<f64>, &StationKinematics, Vector3<f64>, Vector3<f64>),
    ) {
        let (h, omega) = (spec.sim().dt, 1600.0 * std::f64::consts::TAU / 60.0);
        let p = spec.rig().params();
        let (radius, half) = (p.disc.radius, 0.5 * p.disc.thickness);
        shaft
            .set_state(&LumpedState {
                disc: Vector3::new(3e-4, 0.0, 0.0),
                disc_velocity: Vector3::new(0.2, 0.0, 0.0),
                theta_rate: omega,
                phi_rate: omega,
                ..LumpedState::default()
            })
            .unwrap();
        let mut stations = StationSet::default();
        let wrenches = WrenchSet::default();
        for n in 0..2000 {
            let next = Some(omega * (n + 1) as f64 * h);
            shaft.kinematics(&mut stations);
            shaft.apply(&stations, &wrenches);
            shaft.begin_step(next, h).unwrap();
            if n % 100 != 99 {
                shaft.step(next, h).unwrap();
                continue;
            }
            let disc = stations[Station::Disc as usize];
            let axis = disc.axis();
            let radial = (Vector3::x() - axis * axis.x).normalize();
            let point = disc.position + radial * radius + axis * half;
            probe(shaft, next, &disc, point, radial);
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
    use super::*;
    use crate::model::RunSpec;
    use crate::stations::StationKinematics;
    use crate::{ModelKind, Scenario};
    use nalgebra::{Rotation3, Unit};

    type V3 = Vector3<f64>;

    /// The section's rotation from its kinematics: swung onto its axis, turned by its angle.
    fn rotation(k: &StationKinematics) -> Rotation3<f64> {
        let swing =
            Rotation3::rotation_between(&V3::z(), &k.axis()).unwrap_or_else(Rotation3::identity);
        swing * Rotation3::from_axis_angle(&Unit::new_normalize(V3::z()), k.angle)
    }

    /// The bench's own torsion and axial dampers exceed hk at its step (β = c/k: 5.4e-5 s and
    /// 6.8e-5 s against h = 1.25e-5 s), so `step_damping` leaves them as they are and the step
    /// carries exactly the rig's damping; without them it carries hk.
    #[test]
    fn the_benchs_step_carries_its_own_torsion_and_axial_damping() {
        let text = "preset = \"bench\"\n[simulation]\nmodel = \"segmented\"\ndt = 1.25e-5\n";
        let scenario = Scenario::from_toml(text, "test", "test").unwrap();
        let spec = RunSpec::new(&scenario, Some(ModelKind::Segmented)).unwrap();
        let h = spec.sim().dt;
        let lay = ShaftLayout::new(spec.rig(), spec.drive(), 21).unwrap();
        let (beta_t, beta_z) = (
            lay.torsion_damping / lay.torsion,
            lay.axial_damping / lay.axial,
        );
        println!("β_T = {beta_t:.3e} s, β_ZZ = {beta_z:.3e} s, h = {h:e} s");
        assert!((beta_t - 5.4e-5).abs() < 1e-6 && (beta_z - 6.8e-5).abs() < 1e-6);
        for s in 0..lay.segments {
            let (k, c) = lay.joint_torsion(s);
            assert_eq!(step_damping(k, c, h), c);
            assert_eq!(step_damping(k, 0.0, h), h * k);
        }
        assert_eq!(
            step_damping(lay.axial, lay.axial_damping, h),
            lay.axial_damping
        );
    }

    /// The velocity-level friction's premise: a point of the disc's rim, at the corner of a
    /// tilted, whirling, spinning disc, ends the step with the velocity `PointImpulse` predicted
    /// for it (free motion plus the response to the force added). The material point after the
    /// step is carried by the section's rotation over the step, and its velocity is the station's
    /// plus ω × its arm (the station's whole angular velocity, tilting rate included). Measured:
    /// 1.47e-5 m/s for the articulated solver at its 6.3 m/s surface speed (1.33e-2 m/s before
    /// its prediction took the turn of the body's frame over the step, ω × v h; 1.23e-4 m/s = g h
    /// before it took out the upward g its passes give the base in place of gravity); 1.37e-2
    /// m/s for the rapier solver, whose prediction leaves out the step's free motion.
    #[test]
    fn a_rim_point_ends_the_step_at_the_predicted_velocity() {
        let spec = whirl_probe::bench();
        let h = spec.sim().dt;
        for solver in [SegmentedSolver::Articulated, SegmentedSolver::Rapier] {
            let mut shaft = build(solver, spec.rig(), spec.drive(), h, 21).unwrap();
            let mut stations = StationSet::default();
            let mut worst = 0.0f64;
            whirl_probe::run(
                &spec,
                shaft.as_mut(),
                |shaft, next, before, point, radial| {
                    let normal = V3::new(radial.x, radial.y, 0.0).normalize();
                    let dirs = crate::forces::slip_friction::tangent_basis(&normal);
                    let free = shaft.predicted_velocity(Station::Disc, &point);
                    let per = shaft.velocity_per_force(Station::Disc, &point, &dirs);
                    let force = dirs[0] * 40.0 - dirs[1] * 15.0;
                    shaft.add_force(Station::Disc, &point, &force);
                    let predicted = free + per[0] * 40.0 - per[1] * 15.0;
                    shaft.step(next, h).unwrap();
                    shaft.kinematics(&mut stations);
                    let after = stations[Station::Disc as usize];
                    let turn = rotation(&after) * rotation(before).inverse();
                    let arm = turn * (point - before.position);
                    let actual = after.velocity + after.angular_velocity().cross(&arm);
                    worst = worst.max((actual - predicted).norm());
                },
            );
            println!("{solver:?}: worst prediction error {worst:.3e} m/s");
            // The rapier solver's point motion is the velocity now plus the resolved forces'
            // (its free motion enters the friction one step later): first order in the step.
            let bound = match solver {
                SegmentedSolver::Articulated => 1.6e-4,
                SegmentedSolver::Rapier => 2e-2,
            };
            assert!(worst < bound, "{solver:?}: {worst} m/s");
        }
    }
}
