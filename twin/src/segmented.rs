//! The flexible shaft as a rapier3d-f64 multibody of N rigid segments (`simulation.model =
//! "segmented"`), the time-domain counterpart of the linear chain in `modal::segmented`.
//!
//! Tree, rooted at a fixed frame; the shaft hangs from the motor:
//! - `frame` → `motor`: revolute about z at the top (z = L), motor inertia J_M; a kinematic joint
//!   when the drive is prescribed, as in the lumped multibody.
//! - `motor` → `segment[N−1]` → … → `segment[0]`: segment s is the rigid cylinder of the shaft over
//!   [sℓ, (s+1)ℓ], ℓ = L/N (mass ρAℓ, transverse inertia m(3r² + ℓ²)/12 about its centre, polar
//!   m r²/2), body frame at its bottom node. Each joint is at the segment's top node:
//!   - at the top, pinned to the motor: lateral translation locked (the top bearing), the axial
//!     slide Z free with the axial spring K_ZZ and damper C_ZZ, tilt free (zero end moment), the
//!     twist with the torsion spring GJ/ℓ;
//!   - between segments, spherical: bending springs EI/ℓ on the relative tilt (the bending energy
//!     ½EIκ²ℓ of a length ℓ, as `modal::segmented`), torsion springs GJ/ℓ on the relative twist.
//! - `segment[s_d]` → `disc`: a fixed joint at the disc's station; the disc is a rigid body with its
//!   full inertia (ρπR²t, J_d = m(3R² + t²)/12 diametral, J_p = mR²/2 polar) and the imbalance m_u
//!   at e as part of its mass properties, so spin, gyroscopics and imbalance forces come from the
//!   engine's inertia.
//! - The bottom bearing (z = 0) is a force element (`forces::Bearing`, k_b and c_b at the bit
//!   station); a tree cannot close the loop, and a stiff spring is what a real bearing is.
//!
//! Integration: the engine's symplectic Euler at the fixed step. The bending springs are applied
//! explicitly as torques (no numerical damping of the modes of interest); the chain's highest
//! mode, a segment rocking far above any physical interest, bounds the step (ω dt < 1.6,
//! `RunSpec::check_segmented_step`). The torsion and axial springs and their dampers are the
//! engine's implicit joint springs: the segments' polar inertia is tiny (2e-7 kg m² for the bench),
//! their torsion modes reach 40 kHz, and an explicit torsion spring would need steps below 8 µs.
//! Implicit Euler damps a torsion mode by ζ ≈ ω dt/2 (0.006 for the bench's 91 Hz torsion at 2e-5 s).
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
//! Not in this model: the axial load's softening of the lateral springs (eq 3: P0 = 100 N is 0.1 %
//! of the bench's Euler load), the `paper` and `sloshing` fluid models (refused), and the exact
//! stick of the bit (the bit's dry friction is regularised below `BIT_SLIP_SPEED`).

use crate::error::{Result, TwinError};
use crate::modal::{SegmentInertia, Segmented};
use crate::model::{shaft_spec, Drive, RigModel};
use crate::multibody::{body, MOTOR_LINK_MASS};
use crate::presets::pinned_static_shape;
use crate::stations::{LumpedState, Station, StationKinematics, StationSet, WrenchSet};
use nalgebra::Vector3;
use rapier3d_f64::prelude::*;

/// Speed scale of the bit's regularised dry friction [rad/s]: the torque is the sliding torque
/// times ω/√(ω² + ω_s²).
pub const BIT_SLIP_SPEED: f64 = 1.0e-2;

fn na(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

fn glam(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// A point on a segment: the segment and the height of the point above its bottom node [m].
#[derive(Clone, Copy, Debug)]
struct SegmentPoint {
    segment: usize,
    height: f64,
}

/// The segmented rig multibody.
pub struct SegmentedMultibody {
    world: PhysicsWorld,
    multibody: MultibodyIndex,
    motor: RigidBodyHandle,
    /// Segment bodies, bottom (s = 0) first.
    segments: Vec<RigidBodyHandle>,
    disc: RigidBodyHandle,
    /// Link id of the motor.
    motor_link: usize,
    /// Link id of each segment, bottom first.
    segment_links: Vec<usize>,
    /// Generalized-velocity index of θ̇.
    motor_dof: usize,
    /// The top joint's axial slide.
    axial_dof: usize,
    /// First angular DoF of the joint at the top of each segment (x, y, z twist follow).
    joint_ang_dofs: Vec<usize>,
    /// One segment's length [m], mass [kg] and inertias [kg m²].
    inertia: SegmentInertia,
    /// EI/ℓ [N m/rad].
    bending: f64,
    /// GJ/ℓ [N m/rad].
    torsion: f64,
    /// K_ZZ [N/m].
    axial: f64,
    /// Mass-proportional lateral damping α [1/s].
    lateral_alpha: f64,
    /// The disc's mass with the imbalance [kg].
    disc_mass: f64,
    /// The liquid's added mass on each segment, then on the disc [kg], and where it sits in the
    /// body's frame [m].
    added: Vec<(f64, Vector)>,
    /// Where the disc's centre is on its segment.
    disc_point: SegmentPoint,
    /// Where the rub screw's station is on its segment.
    rub_screw_point: SegmentPoint,
    /// Height of the disc's mid-plane at rest [m].
    disc_height: f64,
    /// L: shaft length [m].
    length: f64,
    /// Whether the motor follows a prescribed profile (a kinematic joint).
    prescribed: bool,
    /// g [m/s²].
    gravity: f64,
}

impl SegmentedMultibody {
    /// Builds the chain of `segments` segments at rest, upright.
    pub fn new(model: &RigModel, drive: &Drive, dt: f64, segments: usize) -> Result<Self> {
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
        let chain = Segmented::new(&spec, segments).map_err(|e| TwinError::Inconsistent {
            message: format!("the segmented shaft (simulation.segments = {segments}): {e}"),
        })?;
        let inertia = chain.segment_inertia();
        let ell = inertia.length;
        let (disc_segment, disc_xi) = chain.disc_segment();
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -model.gravity());
        world.integration_parameters.dt = dt;
        world.integration_parameters.num_solver_iterations = 1;
        world.integration_parameters.normalized_max_linear_velocity = f64::MAX;

        let frame = world.bodies.insert(RigidBodyBuilder::fixed().build());
        let j_m = p.motor.inertia;
        let motor = world.bodies.insert(body(MassProperties::new(
            Vector::ZERO,
            MOTOR_LINK_MASS,
            Vector::new(j_m, j_m, j_m),
        )));
        // The liquid's added mass by strip theory, where it is: a point mass on each wetted body
        // (no weight: `apply` holds it up; no axial inertia: a negative armature on the slide).
        let fluid =
            |z0: f64, z1: f64, disc: bool| crate::fluid::strip_added_mass_between(p, z0, z1, disc);
        let mut added = Vec::with_capacity(segments + 1);
        let mut segment_bodies = Vec::with_capacity(segments);
        for s in 0..segments {
            let z0 = s as f64 * ell;
            let (m_a, z_a) = fluid(z0, z0 + ell, false)?;
            let mut props = MassProperties::new(
                Vector::new(0.0, 0.0, 0.5 * ell),
                inertia.mass,
                Vector::new(
                    inertia.transverse_inertia,
                    inertia.transverse_inertia,
                    inertia.polar_inertia,
                ),
            );
            let at = Vector::new(0.0, 0.0, z_a - z0);
            if m_a > 0.0 {
                props += MassProperties::new(at, m_a, Vector::ZERO);
            }
            added.push((m_a, at));
            segment_bodies.push(world.bodies.insert(body(props)));
        }
        let d = &spec.disc;
        let [ex, ey] = model.imbalance_offset;
        let m_u = model.imbalance_mass();
        let mut disc_props = MassProperties::new(
            Vector::ZERO,
            d.mass,
            Vector::new(d.diametral_inertia, d.diametral_inertia, d.polar_inertia),
        );
        if m_u > 0.0 {
            disc_props += MassProperties::new(Vector::new(ex, ey, 0.0), m_u, Vector::ZERO);
        }
        let (m_a, z_a) = fluid(0.0, p.shaft.length, true)?;
        let at = Vector::new(0.0, 0.0, z_a - p.disc.height);
        if m_a > 0.0 {
            disc_props += MassProperties::new(at, m_a, Vector::ZERO);
        }
        added.push((m_a, at));
        let disc = world.bodies.insert(body(disc_props));

        // rapier folds the additional mass properties in at the first step: do it now, so that
        // the first sample's energy and the initial state see the bodies' masses.
        let PhysicsWorld {
            bodies, colliders, ..
        } = &mut world;
        for h in segment_bodies.iter().chain([&motor, &disc]) {
            if let Some(rb) = bodies.get_mut(*h) {
                rb.recompute_mass_properties_from_colliders(colliders);
            }
        }
        let spin_z =
            GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES & !JointAxesMask::ANG_Z)
                .local_anchor1(Vector::new(0.0, 0.0, p.shaft.length))
                .build();
        let top = GenericJointBuilder::new(JointAxesMask::LIN_X | JointAxesMask::LIN_Y)
            .local_anchor2(Vector::new(0.0, 0.0, ell))
            .build();
        let spherical = GenericJointBuilder::new(JointAxesMask::LIN_AXES)
            .local_anchor2(Vector::new(0.0, 0.0, ell))
            .build();
        let fixed = GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES)
            .local_anchor1(Vector::new(0.0, 0.0, disc_xi * ell))
            .build();
        let joints = &mut world.multibody_joints;
        let mut ok = if drive.is_prescribed() {
            joints.insert_kinematic(frame, motor, spin_z, true)
        } else {
            joints.insert(frame, motor, spin_z, true)
        }
        .is_some();
        let mut parent = motor;
        for s in (0..segments).rev() {
            let joint = if s + 1 == segments { top } else { spherical };
            ok &= joints
                .insert(parent, segment_bodies[s], joint, true)
                .is_some();
            parent = segment_bodies[s];
        }
        ok &= joints
            .insert(segment_bodies[disc_segment], disc, fixed, true)
            .is_some();
        if !ok {
            return Err(TwinError::Assembly(
                "rapier refused a joint of the segmented shaft".into(),
            ));
        }
        let link = |h: RigidBodyHandle| {
            joints
                .rigid_body_link(h)
                .copied()
                .ok_or_else(|| TwinError::Assembly("a shaft body is not a multibody link".into()))
        };
        let motor_link = link(motor)?;
        let multibody = motor_link.multibody;
        let mut segment_links = Vec::with_capacity(segments);
        for &h in &segment_bodies {
            let l = link(h)?;
            if l.multibody != multibody {
                return Err(TwinError::Assembly(
                    "the shaft's links are not one multibody".into(),
                ));
            }
            segment_links.push(l.id);
        }
        let disc_link = link(disc)?;
        if disc_link.multibody != multibody {
            return Err(TwinError::Assembly(
                "the disc is not on the shaft's multibody".into(),
            ));
        }
        let mb = world
            .multibody_joints
            .get_multibody_mut(multibody)
            .ok_or_else(|| TwinError::Assembly("multibody index".into()))?;
        mb.forward_kinematics(&world.bodies, true);
        let assembly = |mb: &Multibody, id: usize| {
            mb.link(id)
                .map(|l| l.assembly_id())
                .ok_or_else(|| TwinError::Assembly("link index".into()))
        };
        let motor_dof = assembly(mb, motor_link.id)?;
        let top_link = segment_links[segments - 1];
        let axial_dof = assembly(mb, top_link)?;
        let mut joint_ang_dofs = Vec::with_capacity(segments);
        for (s, &id) in segment_links.iter().enumerate() {
            // The top joint has the axial slide first.
            joint_ang_dofs.push(assembly(mb, id)? + usize::from(s + 1 == segments));
        }
        let expected = 1 + 1 + 3 * segments;
        if mb.ndofs() != expected {
            return Err(TwinError::Assembly(format!(
                "expected {expected} DoFs, found {}",
                mb.ndofs()
            )));
        }
        // Implicit springs and dampers: torsion GJ/ℓ at every segment's top joint, the axial
        // spring on the slide; no default damping anywhere else.
        let torsion = spec.shear_modulus * polar_area_moment(spec.diameter) / ell;
        let axial = p.shaft.axial_stiffness;
        let torsion_ratio = if p.shaft.torsional_stiffness > 0.0 {
            model.torsional_damping / p.shaft.torsional_stiffness
        } else {
            0.0
        };
        mb.damping_mut().fill(0.0);
        for &id in &segment_links {
            if let Some(l) = mb.link_mut(id) {
                l.joint.set_spring(5, torsion, 0.0);
            }
        }
        if let Some(l) = mb.link_mut(top_link) {
            l.joint.set_spring(2, axial, 0.0);
        }
        let bending_damping = p.shaft.material_damping * chain.joint_stiffness();
        for (s, &dof) in joint_ang_dofs.iter().enumerate() {
            mb.damping_mut()[dof + 2] = torsion_ratio * torsion;
            // Material damping on the relative tilt of the interior joints (the top joint is a
            // pin: no bending spring, no damper).
            if s + 1 < segments {
                mb.damping_mut()[dof] = bending_damping;
                mb.damping_mut()[dof + 1] = bending_damping;
            }
        }
        mb.damping_mut()[axial_dof] = model.axial_damping;
        let added_total: f64 = added.iter().map(|a| a.0).sum();
        mb.armature_mut()[axial_dof] = -added_total;
        let rub_height = p.rub_screw.height.clamp(0.0, p.shaft.length);
        let rub_segment = ((rub_height / ell).floor() as usize).min(segments - 1);
        Ok(SegmentedMultibody {
            world,
            multibody,
            motor,
            segments: segment_bodies,
            disc,
            motor_link: motor_link.id,
            segment_links,
            motor_dof,
            axial_dof,
            joint_ang_dofs,
            inertia,
            bending: chain.joint_stiffness(),
            torsion,
            axial,
            lateral_alpha: model.lateral_damping / model.moving_mass,
            disc_mass: d.mass + m_u,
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
            prescribed: drive.is_prescribed(),
            gravity: model.gravity(),
        })
    }

    fn mb(&self) -> &Multibody {
        &self.world.multibody_joints[self.multibody]
    }

    fn mb_mut(&mut self) -> Result<&mut Multibody> {
        self.world
            .multibody_joints
            .get_multibody_mut(self.multibody)
            .ok_or_else(|| TwinError::Assembly("multibody index".into()))
    }

    /// Number of segments.
    pub fn segment_count(&self) -> usize {
        self.segments.len()
    }

    /// Degrees of freedom of the multibody.
    pub fn ndofs(&self) -> usize {
        self.mb().ndofs()
    }

    /// Total mass of the shaft and the disc (with the imbalance) [kg].
    pub fn shaft_mass(&self) -> f64 {
        self.segments.len() as f64 * self.inertia.mass + self.disc_mass
    }

    /// The mass of a body of the shaft, from the model (rapier computes its bodies' mass
    /// properties only at the first step) [kg].
    fn body_mass(&self, h: RigidBodyHandle) -> f64 {
        if h == self.disc {
            self.disc_mass
        } else if h == self.motor {
            MOTOR_LINK_MASS
        } else {
            self.inertia.mass
        }
    }

    /// Puts the shaft in the lumped state's configuration: the disc's lateral offset and velocity
    /// spread along the pinned shaft's static deflection shape (first order in the tilts), the
    /// axial offset Z on the slide, the motor angle θ, and the twist ψ = φ − θ and its rate at the
    /// top joint. Starts from the upright chain.
    pub fn set_state(&mut self, q: &LumpedState) -> Result<()> {
        let n = self.segments.len();
        let ell = self.inertia.length;
        let (a, l) = (self.disc_height, self.length);
        let slope = |s: usize| {
            let (z0, z1) = (s as f64 * ell, (s + 1) as f64 * ell);
            (pinned_static_shape(z1, a, l) - pinned_static_shape(z0, a, l)) / ell
        };
        // Absolute small rotation of segment s: (−slope_y, slope_x) per unit disc offset.
        let tilt = |s: usize, x: f64, y: f64| [-slope(s) * y, slope(s) * x];
        let mut disp = vec![0.0; self.ndofs()];
        let mut vel = vec![0.0; self.ndofs()];
        disp[self.motor_dof] = q.theta;
        vel[self.motor_dof] = q.theta_rate;
        disp[self.axial_dof] = q.disc.z;
        vel[self.axial_dof] = q.disc_velocity.z;
        for s in 0..n {
            let above = |x: f64, y: f64| {
                if s + 1 == n {
                    [0.0, 0.0]
                } else {
                    tilt(s + 1, x, y)
                }
            };
            let (t, tp) = (tilt(s, q.disc.x, q.disc.y), above(q.disc.x, q.disc.y));
            let (w, wp) = (
                tilt(s, q.disc_velocity.x, q.disc_velocity.y),
                above(q.disc_velocity.x, q.disc_velocity.y),
            );
            let dof = self.joint_ang_dofs[s];
            for k in 0..2 {
                disp[dof + k] = t[k] - tp[k];
                vel[dof + k] = w[k] - wp[k];
            }
        }
        let top = self.joint_ang_dofs[n - 1];
        disp[top + 2] = q.psi();
        vel[top + 2] = q.psi_rate();
        let mb = self.mb_mut()?;
        mb.apply_displacements(&disp);
        mb.generalized_velocity_mut().copy_from_slice(&vel);
        let SegmentedMultibody {
            world, multibody, ..
        } = self;
        if let Some(mb) = world.multibody_joints.get_multibody_mut(*multibody) {
            mb.forward_kinematics(&world.bodies, true);
            mb.update_rigid_bodies(&mut world.bodies, false);
        }
        Ok(())
    }

    /// The motor angle θ and rate.
    fn motor(&self) -> (f64, f64) {
        let mb = self.mb();
        let theta = mb
            .link(self.motor_link)
            .map_or(0.0, |l| l.joint.coords()[5]);
        (theta, mb.generalized_velocity()[self.motor_dof])
    }

    /// The spin angle of segment s about its axis: θ plus the twists of the joints above it
    /// (exact to second order in the tilts) [rad].
    fn spin_angle(&self, s: usize) -> f64 {
        let mb = self.mb();
        let twist: f64 = self.segment_links[s..]
            .iter()
            .filter_map(|&id| mb.link(id))
            .map(|l| l.joint.coords()[5])
            .sum();
        self.motor().0 + twist
    }

    fn point_kinematics(
        &self,
        handle: RigidBodyHandle,
        local: Vector,
        angle: f64,
    ) -> StationKinematics {
        let Some(rb) = self.world.bodies.get(handle) else {
            return StationKinematics::default();
        };
        let pose = rb.position();
        let position = pose.transform_point(local);
        let axis = pose.rotation * Vector::Z;
        StationKinematics {
            position: na(position),
            velocity: na(rb.velocity_at_point(position)),
            angle,
            spin_rate: rb.angvel().dot(axis),
            tilt: [axis.x, axis.y],
        }
    }

    /// The stations' kinematics: the motor; the disc's centre on the axis; the shaft axis at the rub
    /// screw's height on its segment; the bottom node (the bit, in the bottom bearing).
    pub fn kinematics(&self, out: &mut StationSet) {
        let (theta, theta_rate) = self.motor();
        out[Station::Motor as usize] = StationKinematics {
            position: Vector3::new(0.0, 0.0, self.length),
            velocity: Vector3::zeros(),
            angle: theta,
            spin_rate: theta_rate,
            tilt: [0.0; 2],
        };
        let dp = self.disc_point;
        out[Station::Disc as usize] =
            self.point_kinematics(self.disc, Vector::ZERO, self.spin_angle(dp.segment));
        let rp = self.rub_screw_point;
        out[Station::RubScrew as usize] = self.point_kinematics(
            self.segments[rp.segment],
            Vector::new(0.0, 0.0, rp.height),
            self.spin_angle(rp.segment),
        );
        out[Station::Bit as usize] =
            self.point_kinematics(self.segments[0], Vector::ZERO, self.spin_angle(0));
    }

    /// The lumped view of the state: the disc centre's offset from its rest point (X, Y, Z), the
    /// motor angle θ and the disc's angle φ (for the signals and the summaries).
    pub fn state(&self, stations: &StationSet) -> LumpedState {
        let motor = &stations[Station::Motor as usize];
        let disc = &stations[Station::Disc as usize];
        LumpedState {
            disc: disc.position - Vector3::new(0.0, 0.0, self.disc_height),
            disc_velocity: disc.velocity,
            theta: motor.angle,
            theta_rate: motor.spin_rate,
            phi: disc.angle,
            phi_rate: disc.spin_rate,
        }
    }

    /// Node positions along the shaft, bottom (z ≈ 0) to top (z = L) [m], for the recording.
    pub fn nodes(&self, out: &mut Vec<[f64; 3]>) {
        out.clear();
        let ell = self.inertia.length;
        for h in &self.segments {
            if let Some(rb) = self.world.bodies.get(*h) {
                let p = rb.position().translation;
                out.push([p.x, p.y, p.z]);
            }
        }
        if let Some(rb) = self.segments.last().and_then(|h| self.world.bodies.get(*h)) {
            let p = rb.position().transform_point(Vector::new(0.0, 0.0, ell));
            out.push([p.x, p.y, p.z]);
        }
    }

    /// The relative bending rotation of segment s against the one above it (s + 1), in the upper
    /// segment's frame: its x, y components [rad], with the upper segment's rotation.
    fn bend(&self, s: usize) -> Option<([f64; 2], Rotation)> {
        let upper = self.world.bodies.get(self.segments[s + 1])?.rotation();
        let lower = self.world.bodies.get(self.segments[s])?.rotation();
        let rel = (upper.inverse() * *lower).to_scaled_axis();
        Some(([rel.x, rel.y], *upper))
    }

    /// Mechanical energy of the shaft [J]: kinetic energy of every body, gravity, and the springs
    /// (bending, torsion, axial). The force elements' energies (contacts, bearing) are added by
    /// the caller.
    pub fn energy(&self) -> f64 {
        let bodies = &self.world.bodies;
        let handles = self.segments.iter().chain([&self.disc, &self.motor]);
        let mut energy = 0.0;
        for h in handles {
            if let Some(rb) = bodies.get(*h) {
                energy += rb.kinetic_energy();
                if *h != self.motor {
                    energy += self.body_mass(*h) * self.gravity * rb.center_of_mass().z;
                }
            }
        }
        for s in 0..self.segments.len().saturating_sub(1) {
            if let Some(([bx, by], _)) = self.bend(s) {
                energy += 0.5 * self.bending * (bx * bx + by * by);
            }
        }
        let mb = self.mb();
        for &id in &self.segment_links {
            if let Some(l) = mb.link(id) {
                let c = l.joint.coords();
                energy += 0.5 * self.torsion * c[5] * c[5];
            }
        }
        if let Some(l) = self.segment_links.last().and_then(|&id| mb.link(id)) {
            let z = l.joint.coords()[2];
            energy += 0.5 * self.axial * z * z;
        }
        energy
    }

    /// Applies the stations' wrenches (each at its station's point, on the body that carries it),
    /// the bending springs and the lateral damping for the next step. rapier keeps user forces
    /// across steps: every body's are reset first.
    pub fn apply(&mut self, stations: &StationSet, wrenches: &WrenchSet) {
        for i in 0..self.segments.len() + 2 {
            let h = match i {
                i if i < self.segments.len() => self.segments[i],
                i if i == self.segments.len() => self.disc,
                _ => self.motor,
            };
            let mass = self.body_mass(h);
            if let Some(rb) = self.world.bodies.get_mut(h) {
                rb.reset_forces(false);
                rb.reset_torques(false);
                if h != self.motor {
                    // Stationary lateral damping −α m v at the centre of mass.
                    let v = rb.linvel();
                    rb.add_force(
                        -self.lateral_alpha * mass * Vector::new(v.x, v.y, 0.0),
                        false,
                    );
                }
            }
        }
        // The added mass has no weight: hold it up against the engine's gravity.
        for (i, &(m_a, at)) in self.added.iter().enumerate() {
            let h = if i < self.segments.len() {
                self.segments[i]
            } else {
                self.disc
            };
            if m_a > 0.0 {
                if let Some(rb) = self.world.bodies.get_mut(h) {
                    let point = rb.position().transform_point(at);
                    rb.add_force_at_point(Vector::new(0.0, 0.0, m_a * self.gravity), point, false);
                }
            }
        }
        let bodies = &mut self.world.bodies;
        let carriers = [
            (Station::Motor, self.motor),
            (Station::Disc, self.disc),
            (
                Station::RubScrew,
                self.segments[self.rub_screw_point.segment],
            ),
            (Station::Bit, self.segments[0]),
        ];
        for (station, handle) in carriers {
            let (k, w) = (&stations[station as usize], &wrenches[station as usize]);
            if let Some(rb) = bodies.get_mut(handle) {
                rb.add_force_at_point(glam(&w.force), glam(&k.position), false);
                rb.add_torque(glam(&w.torque), false);
            }
        }
        for s in 0..self.segments.len().saturating_sub(1) {
            let Some(([bx, by], upper)) = self.bend(s) else {
                continue;
            };
            let on_lower = upper * Vector::new(-self.bending * bx, -self.bending * by, 0.0);
            let bodies = &mut self.world.bodies;
            if let Some(rb) = bodies.get_mut(self.segments[s]) {
                rb.add_torque(on_lower, false);
            }
            if let Some(rb) = bodies.get_mut(self.segments[s + 1]) {
                rb.add_torque(-on_lower, false);
            }
        }
    }

    /// Advances one step of `dt`; a prescribed motor lands exactly on θ(t + dt).
    pub fn step(&mut self, theta_next: Option<f64>, dt: f64) -> Result<()> {
        if self.prescribed {
            if let Some(theta_next) = theta_next {
                let theta = self.motor().0;
                let md = self.motor_dof;
                let mb = self.mb_mut()?;
                mb.generalized_velocity_mut()[md] = (theta_next - theta) / dt;
            }
        }
        self.world.step();
        Ok(())
    }

    /// The torque a prescribed motor applies to follow its profile at angular acceleration
    /// `alpha` [rad/s²]: J_M θ̈ plus the top joint's torsion spring and damper, which it drives [N m].
    pub fn motor_torque_to_hold(&self, alpha: f64) -> f64 {
        let mb = self.mb();
        let Some(top) = self.segment_links.last().and_then(|&id| mb.link(id)) else {
            return 0.0;
        };
        let dof = self.joint_ang_dofs[self.segments.len() - 1] + 2;
        let twist = top.joint.coords()[5];
        let rate = mb.generalized_velocity()[dof];
        let j_m = self.world.bodies.get(self.motor).map_or(0.0, |rb| {
            rb.mass_properties().local_mprops.principal_inertia().z
        });
        j_m * alpha - self.torsion * twist - mb.damping()[dof] * rate
    }
}

/// J = πd⁴/32: polar second moment of area of a solid round shaft [m⁴].
fn polar_area_moment(diameter: f64) -> f64 {
    std::f64::consts::PI * diameter.powi(4) / 32.0
}
