//! The segmented shaft as a rapier3d-f64 multibody (`simulation.segmented_solver = "rapier"`):
//! the tree of `super` with the engine's joints. The bending springs are explicit torques, the
//! torsion and axial springs and all joint dampers the engine's implicit joint springs.
//!
//! rapier's multibody assembles a dense joint-space mass matrix each step (links × DoFs²: 23
//! links and 65 DoFs at N = 21), about 0.6 ms a step for the bench: the articulated solver is the
//! default; this one is the independent implementation it is checked against.

use super::{step_damping, JointStart, SegmentedDynamics, ShaftLayout};
use crate::error::{AssemblyError, Result, TwinError};
use crate::forces::PointImpulse;
use crate::multibody::{body, MOTOR_LINK_MASS};
use crate::stations::{LumpedState, Station, StationKinematics, StationSet, WrenchSet};
use nalgebra::{DVector, Vector3};
use rapier3d_f64::prelude::*;

fn na(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

fn glam(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// Mass of the lateral link and, with a top bearing, of the motor's body, which follow the top
/// in its bearing \[kg\]: negligible beside the shaft's 1.7 kg (the engine's bodies need one; the
/// articulated solver's are massless).
const LATERAL_LINK_MASS: f64 = 1e-9;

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
    /// With a top bearing: the lateral link (frame → lateral → motor, prismatic along the fixed
    /// x and y; the bearing's springs explicit forces at the top node, its dampers the joint's)
    /// and its first generalized-velocity index.
    lateral: Option<(usize, usize)>,
    /// Link id of each segment, bottom first.
    segment_links: Vec<usize>,
    /// Generalized-velocity index of θ̇.
    motor_dof: usize,
    /// The top joint's axial slide.
    axial_dof: usize,
    /// First angular DoF of the joint at the top of each segment (x, y, z twist follow).
    joint_ang_dofs: Vec<usize>,
    /// The liquid's added mass on each segment, then on the disc \[kg\], and where it sits in the
    /// body's frame \[m\].
    added: Vec<(f64, Vector)>,
    /// What the shaft was built from (its inertias, springs, stations, damping).
    layout: ShaftLayout,
    /// The rig's dampers on the generalized velocities [N s/m, N m s/rad]: the engine's carry
    /// less on the torsion and the axial slide, whose implicit springs damp by hk themselves
    /// (`super::step_damping`).
    rig_damping: DVector<f64>,
    /// Link id of the disc.
    disc_link: usize,
    /// The prepared step \[s\] (`begin_step`).
    h: f64,
    /// `PointImpulse`: the joint-velocity change the resolved forces add over the step, the
    /// changes per unit force along the last directions, and those directions.
    added_rates: DVector<f64>,
    /// The bending joints' kinks \[rad\], their moments [N m] and each upper segment's rotation,
    /// s = 0 … N − 2, refilled each step (`ShaftLayout::bending_moments`).
    bend_kink: Vec<[f64; 2]>,
    bend_moment: Vec<[f64; 2]>,
    bend_frame: Vec<Option<Rotation>>,
    unit_rates: [DVector<f64>; 2],
    dirs: [Vector3<f64>; 2],
    /// The DoFs the engine factorises (all but a kinematic motor), in order, and a scratch
    /// vector for the solves.
    free_dofs: Vec<usize>,
    scratch: DVector<f64>,
}

impl SegmentedMultibody {
    /// Builds the chain at rest, upright, with the engine's step `dt` \[s\].
    pub(crate) fn from_layout(layout: ShaftLayout, dt: f64) -> Result<Self> {
        let segments = layout.segments;
        let inertia = layout.inertia;
        let ell = inertia.length;
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -layout.gravity);
        world.integration_parameters.dt = dt;
        world.integration_parameters.num_solver_iterations = 1;
        world.integration_parameters.normalized_max_linear_velocity = f64::MAX;

        let frame = world.bodies.insert(RigidBodyBuilder::fixed().build());
        let j_m = layout.motor_inertia;
        // With a top bearing the motor follows the top laterally: its rotor's mass has no part
        // in that (the articulated solver gives it none), so it is made negligible.
        let motor_mass = if layout.top_bearing.is_some() {
            LATERAL_LINK_MASS
        } else {
            MOTOR_LINK_MASS
        };
        let motor = world.bodies.insert(body(MassProperties::new(
            Vector::ZERO,
            motor_mass,
            Vector::new(j_m, j_m, j_m),
        )));
        let lateral_body = layout.top_bearing.map(|_| {
            world.bodies.insert(body(MassProperties::new(
                Vector::ZERO,
                LATERAL_LINK_MASS,
                Vector::new(LATERAL_LINK_MASS, LATERAL_LINK_MASS, LATERAL_LINK_MASS) * 1e-6,
            )))
        });
        // The liquid's added mass by strip theory, where it is: a point mass on each wetted body
        // (no weight: `apply` holds it up; no axial inertia: a negative armature on the slide).
        let mut added = Vec::with_capacity(segments + 1);
        let mut segment_bodies = Vec::with_capacity(segments);
        for s in 0..segments {
            let (m_a, h_a) = layout.added[s];
            let mut props = MassProperties::new(
                Vector::new(0.0, 0.0, 0.5 * ell),
                inertia.mass,
                Vector::new(
                    inertia.transverse_inertia,
                    inertia.transverse_inertia,
                    inertia.polar_inertia,
                ),
            );
            let at = Vector::new(0.0, 0.0, h_a);
            if m_a > 0.0 {
                props += MassProperties::new(at, m_a, Vector::ZERO);
            }
            added.push((m_a, at));
            segment_bodies.push(world.bodies.insert(body(props)));
        }
        let d = &layout.disc;
        let [ex, ey] = d.imbalance_offset;
        let m_u = d.imbalance_mass;
        let mut disc_props = MassProperties::new(
            Vector::ZERO,
            d.mass,
            Vector::new(d.diametral_inertia, d.diametral_inertia, d.polar_inertia),
        );
        if m_u > 0.0 {
            disc_props += MassProperties::new(Vector::new(ex, ey, 0.0), m_u, Vector::ZERO);
        }
        let (m_a, h_a) = layout.added[segments];
        let at = Vector::new(0.0, 0.0, h_a);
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
        for h in segment_bodies
            .iter()
            .chain([&motor, &disc])
            .chain(lateral_body.as_ref())
        {
            if let Some(rb) = bodies.get_mut(*h) {
                rb.recompute_mass_properties_from_colliders(colliders);
            }
        }
        let spin_z =
            GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES & !JointAxesMask::ANG_Z)
                .local_anchor1(Vector::new(0.0, 0.0, layout.length))
                .build();
        let top = GenericJointBuilder::new(JointAxesMask::LIN_X | JointAxesMask::LIN_Y)
            .local_anchor2(Vector::new(0.0, 0.0, ell))
            .build();
        let spherical = GenericJointBuilder::new(JointAxesMask::LIN_AXES)
            .local_anchor2(Vector::new(0.0, 0.0, ell))
            .build();
        let disc_segment = layout.disc_point.segment;
        let fixed = GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES)
            .local_anchor1(Vector::new(0.0, 0.0, layout.disc_point.height))
            .build();
        let joints = &mut world.multibody_joints;
        let mut ok = true;
        let motor_parent = match lateral_body {
            Some(lat) => {
                let slide_xy = GenericJointBuilder::new(
                    JointAxesMask::LOCKED_FIXED_AXES
                        & !(JointAxesMask::LIN_X | JointAxesMask::LIN_Y),
                )
                .build();
                ok &= joints.insert(frame, lat, slide_xy, true).is_some();
                lat
            }
            None => frame,
        };
        ok &= if layout.prescribed {
            joints.insert_kinematic(motor_parent, motor, spin_z, true)
        } else {
            joints.insert(motor_parent, motor, spin_z, true)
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
            return Err(AssemblyError::JointRefused {
                structure: "the segmented shaft",
            }
            .into());
        }
        let link = |h: RigidBodyHandle| {
            joints
                .rigid_body_link(h)
                .copied()
                .ok_or(AssemblyError::NotALink { structure: "shaft" })
        };
        let motor_link = link(motor)?;
        let multibody = motor_link.multibody;
        let lateral_link = match lateral_body {
            Some(h) => {
                let l = link(h)?;
                if l.multibody != multibody {
                    return Err(AssemblyError::NotOneMultibody {
                        structure: "the shaft and its top bearing",
                    }
                    .into());
                }
                Some(l.id)
            }
            None => None,
        };
        let mut segment_links = Vec::with_capacity(segments);
        for &h in &segment_bodies {
            let l = link(h)?;
            if l.multibody != multibody {
                return Err(AssemblyError::NotOneMultibody {
                    structure: "the shaft",
                }
                .into());
            }
            segment_links.push(l.id);
        }
        let disc_link = link(disc)?;
        if disc_link.multibody != multibody {
            return Err(AssemblyError::NotOneMultibody {
                structure: "the shaft and its disc",
            }
            .into());
        }
        let mb = world
            .multibody_joints
            .get_multibody_mut(multibody)
            .ok_or(AssemblyError::MissingMultibody)?;
        mb.forward_kinematics(&world.bodies, true);
        let assembly = |mb: &Multibody, id: usize| {
            mb.link(id)
                .map(|l| l.assembly_id())
                .ok_or(AssemblyError::MissingLink)
        };
        let motor_dof = assembly(mb, motor_link.id)?;
        let top_link = segment_links[segments - 1];
        let axial_dof = assembly(mb, top_link)?;
        let mut joint_ang_dofs = Vec::with_capacity(segments);
        for (s, &id) in segment_links.iter().enumerate() {
            // The top joint has the axial slide first.
            joint_ang_dofs.push(assembly(mb, id)? + usize::from(s + 1 == segments));
        }
        let lateral = match lateral_link {
            Some(id) => Some((id, assembly(mb, id)?)),
            None => None,
        };
        let expected = 1 + 1 + 3 * segments + if lateral.is_some() { 2 } else { 0 };
        if mb.ndofs() != expected {
            return Err(AssemblyError::DofCount {
                expected,
                found: mb.ndofs(),
            }
            .into());
        }
        // Implicit springs and dampers: torsion GJ/ℓ at every segment's top joint, the axial
        // spring on the slide; no default damping anywhere else. The engine's spring is
        // −k(q + hq̇), a damper hk of its own: its joint damper is what max(c, hk) leaves.
        mb.damping_mut().fill(0.0);
        let mut engine_damping = Vec::with_capacity(segments + 1);
        for (s, &id) in segment_links.iter().enumerate() {
            if let Some(l) = mb.link_mut(id) {
                l.joint.set_spring(5, layout.joint_torsion(s).0, 0.0);
            }
        }
        if let Some(l) = mb.link_mut(top_link) {
            l.joint.set_spring(2, layout.axial, 0.0);
        }
        for (s, &dof) in joint_ang_dofs.iter().enumerate() {
            mb.damping_mut()[dof + 2] = layout.joint_torsion(s).1;
            let (k_t, c_t) = layout.joint_torsion(s);
            engine_damping.push((dof + 2, step_damping(k_t, c_t, dt) - dt * k_t));
            // Material damping on the relative tilt of the interior joints (the top joint is a
            // pin: no bending spring, no damper).
            if layout.bends(s) {
                mb.damping_mut()[dof] = layout.bending_damping;
                mb.damping_mut()[dof + 1] = layout.bending_damping;
            }
        }
        mb.damping_mut()[axial_dof] = layout.axial_damping;
        engine_damping.push((
            axial_dof,
            step_damping(layout.axial, layout.axial_damping, dt) - dt * layout.axial,
        ));
        if let (Some((_, dof)), Some(b)) = (lateral, layout.top_bearing) {
            mb.damping_mut()[dof] = b.damping[0];
            mb.damping_mut()[dof + 1] = b.damping[1];
        }
        let rig_damping = mb.damping().clone();
        for (dof, c) in engine_damping {
            mb.damping_mut()[dof] = c;
        }
        mb.armature_mut()[axial_dof] = -layout.added_total();
        let free_dofs = (0..expected)
            .filter(|&k| !(layout.prescribed && k == motor_dof))
            .collect();
        Ok(SegmentedMultibody {
            world,
            multibody,
            motor,
            segments: segment_bodies,
            disc,
            motor_link: motor_link.id,
            lateral,
            segment_links,
            motor_dof,
            axial_dof,
            joint_ang_dofs,
            added,
            layout,
            rig_damping,
            disc_link: disc_link.id,
            h: dt,
            added_rates: DVector::zeros(expected),
            bend_kink: Vec::new(),
            bend_moment: Vec::new(),
            bend_frame: Vec::new(),
            unit_rates: [DVector::zeros(expected), DVector::zeros(expected)],
            dirs: [Vector3::zeros(); 2],
            free_dofs,
            scratch: DVector::zeros(expected),
        })
    }

    fn mb(&self) -> &Multibody {
        &self.world.multibody_joints[self.multibody]
    }

    fn mb_mut(&mut self) -> Result<&mut Multibody> {
        self.world
            .multibody_joints
            .get_multibody_mut(self.multibody)
            .ok_or(TwinError::Assembly(AssemblyError::MissingMultibody))
    }

    /// Number of segments.
    pub fn segment_count(&self) -> usize {
        self.segments.len()
    }

    /// Degrees of freedom of the multibody.
    pub fn ndofs(&self) -> usize {
        self.mb().ndofs()
    }

    /// The mass of a body of the shaft, from the model (rapier computes its bodies' mass
    /// properties only at the first step) \[kg\].
    fn body_mass(&self, h: RigidBodyHandle) -> f64 {
        if h == self.disc {
            self.layout.disc_mass()
        } else if h == self.motor {
            if self.lateral.is_some() {
                LATERAL_LINK_MASS
            } else {
                MOTOR_LINK_MASS
            }
        } else {
            self.layout.inertia.mass
        }
    }

    fn set_joints(&mut self, start: &JointStart) -> Result<()> {
        let mut disp = vec![0.0; self.ndofs()];
        let mut vel = vec![0.0; self.ndofs()];
        disp[self.motor_dof] = start.theta;
        vel[self.motor_dof] = start.theta_rate;
        disp[self.axial_dof] = start.axial;
        vel[self.axial_dof] = start.axial_rate;
        for (s, &dof) in self.joint_ang_dofs.iter().enumerate() {
            disp[dof..dof + 3].copy_from_slice(&start.rotation[s]);
            vel[dof..dof + 3].copy_from_slice(&start.rate[s]);
        }
        let mb = self.mb_mut()?;
        mb.apply_displacements(&disp);
        mb.generalized_velocity_mut().copy_from_slice(&vel);
        let SegmentedMultibody {
            world, multibody, ..
        } = self;
        if let Some(mb) = world.multibody_joints.get_multibody_mut(*multibody) {
            mb.forward_kinematics(&world.bodies, true);
            mb.update_rigid_bodies(&mut world.bodies, true);
            // Factorise the joint-space inertia now, for `PointImpulse` before the first step.
            mb.dof_inverse_inertia(&world.bodies);
            // The engine writes the bodies' velocities only in a step: set them from the body
            // Jacobians (centre-of-mass velocity, then angular), so that the first sample sees
            // the starting velocities.
            for id in 0..mb.num_links() {
                let Some(link) = mb.link(id) else { continue };
                let v = mb.body_jacobian(id) * mb.generalized_velocity();
                if let Some(rb) = world.bodies.get_mut(link.rigid_body_handle()) {
                    rb.set_linvel(Vector::new(v[0], v[1], v[2]), false);
                    rb.set_angvel(Vector::new(v[3], v[4], v[5]), false);
                }
            }
        }
        Ok(())
    }

    /// The top's lateral offset in its bearing, x and y \[m\], and its rate [m/s] (zero when
    /// the top is pinned).
    fn lateral_state(&self) -> ([f64; 2], [f64; 2]) {
        let mb = self.mb();
        match self.lateral.and_then(|(id, dof)| Some((mb.link(id)?, dof))) {
            Some((l, dof)) => {
                let c = l.joint.coords();
                let v = mb.generalized_velocity();
                ([c[0], c[1]], [v[dof], v[dof + 1]])
            }
            None => ([0.0; 2], [0.0; 2]),
        }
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
    /// (exact to second order in the tilts) \[rad\].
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
            tilt_rate: [rb.angvel().x, rb.angvel().y],
        }
    }

    /// The relative bending rotation of segment s against the one above it (s + 1), in the upper
    /// segment's frame: its x, y components \[rad\], with the upper segment's rotation.
    fn bend(&self, s: usize) -> Option<([f64; 2], Rotation)> {
        let upper = self.world.bodies.get(self.segments[s + 1])?.rotation();
        let lower = self.world.bodies.get(self.segments[s])?.rotation();
        let rel = (upper.inverse() * *lower).to_scaled_axis();
        Some(([rel.x, rel.y], *upper))
    }
}

impl SegmentedDynamics for SegmentedMultibody {
    fn shaft_mass(&self) -> f64 {
        self.segments.len() as f64 * self.layout.inertia.mass + self.layout.disc_mass()
    }

    fn set_state(&mut self, q: &LumpedState) -> Result<()> {
        let start = self.layout.joint_start(q);
        self.set_joints(&start)
    }

    fn kinematics(&self, out: &mut StationSet) {
        let (theta, theta_rate) = self.motor();
        let ([x, y], [vx, vy]) = self.lateral_state();
        out[Station::Motor as usize] = StationKinematics {
            position: Vector3::new(x, y, self.layout.length),
            velocity: Vector3::new(vx, vy, 0.0),
            angle: theta,
            spin_rate: theta_rate,
            tilt: [0.0; 2],
            tilt_rate: [0.0; 2],
        };
        let dp = self.layout.disc_point;
        out[Station::Disc as usize] =
            self.point_kinematics(self.disc, Vector::ZERO, self.spin_angle(dp.segment));
        let rp = self.layout.rub_screw_point;
        out[Station::RubScrew as usize] = self.point_kinematics(
            self.segments[rp.segment],
            Vector::new(0.0, 0.0, rp.height),
            self.spin_angle(rp.segment),
        );
        out[Station::Bit as usize] =
            self.point_kinematics(self.segments[0], Vector::ZERO, self.spin_angle(0));
    }

    fn nodes(&self, out: &mut Vec<[f64; 3]>) {
        out.clear();
        let ell = self.layout.inertia.length;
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

    fn energy(&self) -> f64 {
        let bodies = &self.world.bodies;
        let handles = self.segments.iter().chain([&self.disc, &self.motor]);
        let mut energy = 0.0;
        for h in handles {
            if let Some(rb) = bodies.get(*h) {
                energy += rb.kinetic_energy();
                if *h != self.motor {
                    energy += self.body_mass(*h) * self.layout.gravity * rb.center_of_mass().z;
                }
            }
        }
        let kinks: Vec<[f64; 2]> = (0..self.segments.len().saturating_sub(1))
            .map(|s| self.bend(s).map_or([0.0; 2], |(b, _)| b))
            .collect();
        energy += self
            .layout
            .bending_moments(&kinks, &mut vec![[0.0; 2]; kinks.len()]);
        let mb = self.mb();
        for (s, &id) in self.segment_links.iter().enumerate() {
            if let Some(l) = mb.link(id) {
                let c = l.joint.coords();
                energy += 0.5 * self.layout.joint_torsion(s).0 * c[5] * c[5];
            }
        }
        if let Some(l) = self.segment_links.last().and_then(|&id| mb.link(id)) {
            let z = l.joint.coords()[2];
            energy += 0.5 * self.layout.axial * z * z;
        }
        if let Some(b) = &self.layout.top_bearing {
            let ([x, y], _) = self.lateral_state();
            energy += 0.5 * (b.stiffness[0] * x * x + b.stiffness[1] * y * y);
        }
        energy
    }

    fn dissipation(&self) -> f64 {
        let mb = self.mb();
        let v = mb.generalized_velocity();
        let joints: f64 = self
            .rig_damping
            .iter()
            .zip(v.iter())
            .map(|(c, w)| c * w * w)
            .sum();
        let lateral: f64 = self
            .segments
            .iter()
            .chain([&self.disc])
            .filter_map(|&h| self.world.bodies.get(h).map(|rb| (h, rb.linvel())))
            .map(|(h, v)| self.layout.lateral_alpha * self.body_mass(h) * (v.x * v.x + v.y * v.y))
            .sum();
        joints + lateral
    }

    fn apply(&mut self, stations: &StationSet, wrenches: &WrenchSet) {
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
                        -self.layout.lateral_alpha * mass * Vector::new(v.x, v.y, 0.0),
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
                    rb.add_force_at_point(
                        Vector::new(0.0, 0.0, m_a * self.layout.gravity),
                        point,
                        false,
                    );
                }
            }
        }
        let bodies = &mut self.world.bodies;
        let carriers = [
            (Station::Motor, self.motor),
            (Station::Disc, self.disc),
            (
                Station::RubScrew,
                self.segments[self.layout.rub_screw_point.segment],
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
        // The top bearing's springs, explicit as the bending springs, at the top node on the
        // top segment (the engine's near-massless lateral body does not take a force stably).
        if let Some(b) = self.layout.top_bearing {
            let ([x, y], _) = self.lateral_state();
            let ell = self.layout.inertia.length;
            if let Some(rb) = self
                .segments
                .last()
                .and_then(|h| self.world.bodies.get_mut(*h))
            {
                let node = rb.position().transform_point(Vector::new(0.0, 0.0, ell));
                rb.add_force_at_point(
                    Vector::new(-b.stiffness[0] * x, -b.stiffness[1] * y, 0.0),
                    node,
                    false,
                );
            }
        }
        let joints = self.segments.len().saturating_sub(1);
        self.bend_kink.clear();
        self.bend_frame.clear();
        for s in 0..joints {
            let bend = self.bend(s);
            self.bend_kink.push(bend.map_or([0.0; 2], |b| b.0));
            self.bend_frame.push(bend.map(|b| b.1));
        }
        self.bend_moment.resize(joints, [0.0; 2]);
        self.layout
            .bending_moments(&self.bend_kink, &mut self.bend_moment);
        for s in 0..joints {
            let Some(upper) = self.bend_frame[s] else {
                continue;
            };
            let [mx, my] = self.bend_moment[s];
            let on_lower = upper * Vector::new(-mx, -my, 0.0);
            let bodies = &mut self.world.bodies;
            if let Some(rb) = bodies.get_mut(self.segments[s]) {
                rb.add_torque(on_lower, false);
            }
            if let Some(rb) = bodies.get_mut(self.segments[s + 1]) {
                rb.add_torque(-on_lower, false);
            }
        }
    }

    fn begin_step(&mut self, _theta_next: Option<f64>, dt: f64) -> Result<()> {
        self.h = dt;
        self.added_rates.fill(0.0);
        Ok(())
    }

    fn step(&mut self, theta_next: Option<f64>, dt: f64) -> Result<()> {
        if self.layout.prescribed {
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

    fn motor_torque_to_hold(&self, alpha: f64) -> f64 {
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
        let k_t = self.layout.joint_torsion(self.segments.len() - 1).0;
        j_m * alpha - k_t * twist - self.rig_damping[dof] * rate
    }
}

impl SegmentedMultibody {
    /// The body and link that carry a station.
    fn station_body(&self, station: Station) -> (RigidBodyHandle, usize) {
        let rp = self.layout.rub_screw_point.segment;
        match station {
            Station::Motor => (self.motor, self.motor_link),
            Station::Disc => (self.disc, self.disc_link),
            Station::RubScrew => (self.segments[rp], self.segment_links[rp]),
            Station::Bit => (self.segments[0], self.segment_links[0]),
        }
    }

    /// The velocity of `station`'s body point at the world point `point` \[m\] for the joint
    /// velocities `rates`: (J_v − [p − c]× J_ω) rates from the engine's body Jacobian (centre of
    /// mass c).
    fn point_velocity(
        &self,
        station: Station,
        point: &Vector3<f64>,
        rates: &DVector<f64>,
    ) -> Vector3<f64> {
        let (handle, link) = self.station_body(station);
        let Some(rb) = self.world.bodies.get(handle) else {
            return Vector3::zeros();
        };
        let arm = point - na(rb.center_of_mass());
        let j = self.mb().body_jacobian(link);
        let (lin, ang) = (j.fixed_rows::<3>(0) * rates, j.fixed_rows::<3>(3) * rates);
        lin - arm.cross(&ang)
    }

    /// Jᵀ d: the generalized force of a force `d` \[N\] at the world point `point` of `station`'s
    /// body, into `out`.
    fn point_force(
        &self,
        station: Station,
        point: &Vector3<f64>,
        d: &Vector3<f64>,
        out: &mut DVector<f64>,
    ) {
        out.fill(0.0);
        let (handle, link) = self.station_body(station);
        let Some(rb) = self.world.bodies.get(handle) else {
            return;
        };
        let arm = point - na(rb.center_of_mass());
        let j = self.mb().body_jacobian(link);
        out.gemv_tr(1.0, &j.fixed_rows::<3>(0), d, 0.0);
        out.gemv_tr(1.0, &j.fixed_rows::<3>(3), &arm.cross(d), 1.0);
    }
}

/// The engine multibody's point motion: the velocity now plus what the resolved forces add (the
/// step's other forces enter the friction one step later, as in the lumped multibody), the
/// response through the engine's joint-space inertia of the last step (with its implicit springs
/// and dampers, dt M⁻¹ Jᵀ), and a resolved force on the station's body for the engine's step.
impl PointImpulse for SegmentedMultibody {
    fn predicted_velocity(&mut self, station: Station, point: &Vector3<f64>) -> Vector3<f64> {
        let (handle, _) = self.station_body(station);
        let now = self
            .world
            .bodies
            .get(handle)
            .map_or(Vector3::zeros(), |rb| na(rb.velocity_at_point(glam(point))));
        now + self.point_velocity(station, point, &self.added_rates)
    }

    fn velocity_per_force(
        &mut self,
        station: Station,
        point: &Vector3<f64>,
        dirs: &[Vector3<f64>; 2],
    ) -> [Vector3<f64>; 2] {
        let mut out = [Vector3::zeros(); 2];
        let mut g = std::mem::take(&mut self.scratch);
        for (i, d) in dirs.iter().enumerate() {
            let mut rates = std::mem::take(&mut self.unit_rates[i]);
            self.point_force(station, point, d, &mut g);
            // The engine factorises the free DoFs only, in order (a kinematic motor removed):
            // gather them at the front, solve, scatter back.
            for (row, &k) in self.free_dofs.iter().enumerate() {
                g[row] = g[k];
            }
            let n = self.free_dofs.len();
            let lu = self.mb().inv_augmented_mass();
            let ok = lu.l().nrows() == n && lu.solve_mut(&mut g.rows_mut(0, n));
            rates.fill(0.0);
            if ok {
                for (row, &k) in self.free_dofs.iter().enumerate() {
                    rates[k] = self.h * g[row];
                }
            }
            out[i] = self.point_velocity(station, point, &rates);
            self.unit_rates[i] = rates;
        }
        self.scratch = g;
        self.dirs = *dirs;
        out
    }

    fn add_force(&mut self, station: Station, point: &Vector3<f64>, force: &Vector3<f64>) {
        let (handle, _) = self.station_body(station);
        if let Some(rb) = self.world.bodies.get_mut(handle) {
            rb.add_force_at_point(glam(force), glam(point), false);
        }
        for i in 0..2 {
            let c = self.dirs[i].dot(force);
            self.added_rates.axpy(c, &self.unit_rates[i], 1.0);
        }
    }
}
