//! The rig as a rapier3d-f64 multibody (the twin's dynamics).
//!
//! Tree, rooted at a fixed frame on the bottom support:
//! - `frame` → `motor`: revolute about z (θ), motor inertia J_M; a kinematic joint when the drive
//!   is prescribed (speed-controlled), a free joint otherwise;
//! - `frame` → `lateral` → `carrier` → `disc`: the lateral link translates in x, y (X, Y) and
//!   carries the liquid's added mass m_a (eq 40: it adds to the inertia of X and Y only, and gravity
//!   on it is held by the locked z); the carrier translates in z on it (Z) and carries the mass M;
//!   none of them rotates. The disc turns about z on the carrier (φ = θ + ψ) and carries the imbalance
//!   m_u at e as its centre-of-mass offset with inertia J_D about that centre, so that its inertia
//!   about the axis is J_D + m_u e² (eq 42) and the imbalance forces come from the engine's
//!   inertia (centrifugal and Coriolis terms), not from a force element.
//!
//! Gravity is the engine's, along −z. Springs, dampers and every other force come from the force
//! elements, applied as external forces on the link bodies before each step with one solver
//! iteration: rapier then integrates by symplectic Euler (no energy drift; a mode of frequency ω
//! oscillates at (2/dt) asin(ω dt/2) ≈ ω(1 + (ω·dt)²/24), which `tests/physics_crosschecks.rs`
//! checks to 1.3e-7). The engine's own joint springs are not used: they are implicit and damp
//! numerically near resonance.

use crate::error::{AssemblyError, Result, TwinError};
use crate::forces::PointImpulse;
use crate::model::{Drive, RigModel};
use crate::stations::{LumpedForces, LumpedShaft, LumpedState, Station, StationSet, WrenchSet};
use nalgebra::{DVector, Vector3};
use rapier3d_f64::prelude::*;

/// Mass given to the motor link for its (locked) translations \[kg\]; it has no effect on the motion.
pub(crate) const MOTOR_LINK_MASS: f64 = 1.0;

/// Index of the z-rotation coordinate in a joint's spatial coordinates.
const ANG_Z: usize = 5;

/// The rig multibody and the indices of its degrees of freedom.
pub struct RigMultibody {
    world: PhysicsWorld,
    multibody: MultibodyIndex,
    motor: RigidBodyHandle,
    carrier: RigidBodyHandle,
    disc: RigidBodyHandle,
    /// Generalized-velocity index of θ̇.
    motor_dof: usize,
    /// Generalized-velocity index of Ẋ (Ẏ follows).
    lateral_dof: usize,
    /// Generalized-velocity index of Ż.
    carrier_dof: usize,
    /// Generalized-velocity index of φ̇.
    disc_dof: usize,
    /// Link ids of the motor, the lateral link, the carrier and the disc.
    link_ids: [usize; 4],
    prescribed: bool,
    /// Scratch for the joint-space solves (the free DoFs' generalized forces).
    scratch: DVector<f64>,
    /// The size of the engine's factorisation of the joint-space inertia once it matched the
    /// free DoFs (reading it copies the L factor: once, not per solve).
    factor_size: Option<usize>,
}

/// A dynamic link body of the rig's multibodies: its mass properties, never asleep, fast spin allowed.
pub(crate) fn body(mass_props: MassProperties) -> RigidBody {
    RigidBodyBuilder::dynamic()
        .additional_mass_properties(mass_props)
        .can_sleep(false)
        .allow_fast_rotation(true)
        .build()
}

impl RigMultibody {
    /// Builds the multibody at rest in the undeflected configuration.
    pub fn new(model: &RigModel, drive: &Drive, dt: f64) -> Result<Self> {
        let p = model.params();
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -model.gravity());
        world.integration_parameters.dt = dt;
        world.integration_parameters.num_solver_iterations = 1;
        // Millimetre whirls at a few metres per second: lift the engine's speed cap out of reach.
        world.integration_parameters.normalized_max_linear_velocity = f64::MAX;

        let frame = world.bodies.insert(RigidBodyBuilder::fixed().build());
        let j_m = p.motor.inertia;
        let motor = world.bodies.insert(body(MassProperties::new(
            Vector::ZERO,
            MOTOR_LINK_MASS,
            Vector::new(j_m, j_m, j_m),
        )));
        // The lateral link's and the carrier's rotations are locked: their inertias only need to
        // be positive. Without liquid the lateral link keeps a trace of mass (a massless link is
        // singular): 1e-9 of M, far below any tolerance.
        let m = p.disc.mass;
        let m_a = model.lateral_added_mass;
        let lateral = world.bodies.insert(body(MassProperties::new(
            Vector::ZERO,
            if m_a > 0.0 { m_a } else { 1.0e-9 * m },
            Vector::new(1.0, 1.0, 1.0) * p.disc.polar_inertia,
        )));
        let carrier = world.bodies.insert(body(MassProperties::new(
            Vector::ZERO,
            m,
            Vector::new(1.0, 1.0, 1.0) * p.disc.polar_inertia,
        )));
        let [ex, ey] = model.imbalance_offset;
        let m_u = model.imbalance_mass();
        // A massless disc link is singular: with no imbalance the disc link still needs mass, so
        // the polar inertia J_D rides on it and the imbalance mass is at least a trace.
        let disc_link_mass = if m_u > 0.0 { m_u } else { 1.0e-9 * m };
        let disc = world.bodies.insert(body(MassProperties::new(
            Vector::new(ex, ey, 0.0),
            disc_link_mass,
            Vector::new(
                0.5 * p.disc.polar_inertia,
                0.5 * p.disc.polar_inertia,
                p.disc.polar_inertia,
            ),
        )));

        let spin_z =
            GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES & !JointAxesMask::ANG_Z)
                .build();
        let translate_xy =
            GenericJointBuilder::new(JointAxesMask::ANG_AXES | JointAxesMask::LIN_Z).build();
        let translate_z =
            GenericJointBuilder::new(JointAxesMask::LOCKED_FIXED_AXES & !JointAxesMask::LIN_Z)
                .build();
        let joints = &mut world.multibody_joints;
        let inserted = if drive.is_prescribed() {
            joints.insert_kinematic(frame, motor, spin_z, true)
        } else {
            joints.insert(frame, motor, spin_z, true)
        };
        let ok = inserted.is_some()
            && joints.insert(frame, lateral, translate_xy, true).is_some()
            && joints.insert(lateral, carrier, translate_z, true).is_some()
            && joints.insert(carrier, disc, spin_z, true).is_some();
        if !ok {
            return Err(AssemblyError::JointRefused {
                structure: "the rig tree",
            }
            .into());
        }

        let link = |h: RigidBodyHandle| {
            joints
                .rigid_body_link(h)
                .copied()
                .ok_or(AssemblyError::NotALink { structure: "rig" })
        };
        let (motor_link, lateral_link, carrier_link, disc_link) =
            (link(motor)?, link(lateral)?, link(carrier)?, link(disc)?);
        let multibody = motor_link.multibody;
        if [lateral_link, carrier_link, disc_link]
            .iter()
            .any(|l| l.multibody != multibody)
        {
            return Err(AssemblyError::NotOneMultibody {
                structure: "the rig",
            }
            .into());
        }
        let mb = world
            .multibody_joints
            .get_multibody_mut(multibody)
            .ok_or(AssemblyError::MissingMultibody)?;
        // Until the first forward kinematics the fixed root counts as 6 free DoFs.
        mb.forward_kinematics(&world.bodies, true);
        let dof = |id: usize| {
            mb.link(id)
                .map(|l| l.assembly_id())
                .ok_or(AssemblyError::MissingLink)
        };
        let (motor_dof, lateral_dof, carrier_dof, disc_dof) = (
            dof(motor_link.id)?,
            dof(lateral_link.id)?,
            dof(carrier_link.id)?,
            dof(disc_link.id)?,
        );
        // rapier gives every angular DoF a default damping of 0.1 N m s: the rig's damping is the
        // force elements' only.
        mb.damping_mut().fill(0.0);
        if mb.ndofs() != 5 {
            return Err(AssemblyError::DofCount {
                expected: 5,
                found: mb.ndofs(),
            }
            .into());
        }

        Ok(RigMultibody {
            world,
            multibody,
            motor,
            carrier,
            disc,
            motor_dof,
            lateral_dof,
            carrier_dof,
            disc_dof,
            link_ids: [
                motor_link.id,
                lateral_link.id,
                carrier_link.id,
                disc_link.id,
            ],
            prescribed: drive.is_prescribed(),
            scratch: DVector::zeros(5),
            factor_size: None,
        })
    }

    /// The change of the lumped velocities over a step of `dt` \[s\] under the generalized forces
    /// `g` alone: dt M⁻¹ g with M the engine's joint-space inertia (its factorisation from the
    /// last step, or from `set_state`); a prescribed motor's θ̇ does not change. Positions and θ
    /// are zero. `None` if the engine has no factorisation of the right size.
    pub fn velocity_change(&mut self, g: &LumpedForces, dt: f64) -> Option<LumpedState> {
        let (md, ld, cd, dd) = (
            self.motor_dof,
            self.lateral_dof,
            self.carrier_dof,
            self.disc_dof,
        );
        let mut full = [0.0; 5];
        full[md] = g.motor_torque;
        full[ld] = g.disc_force.x;
        full[ld + 1] = g.disc_force.y;
        full[cd] = g.disc_force.z;
        full[dd] = g.disc_torque;
        // The engine factorises the free DoFs only, in their order (a kinematic motor removed).
        let kept = |i: usize| !(self.prescribed && i == md);
        let n = (0..5).filter(|&i| kept(i)).count();
        if self.scratch.nrows() != n {
            self.scratch.resize_vertically_mut(n, 0.0);
        }
        for (row, i) in (0..5).filter(|&i| kept(i)).enumerate() {
            self.scratch[row] = full[i];
        }
        let mb = &self.world.multibody_joints[self.multibody];
        let lu = mb.inv_augmented_mass();
        if self.factor_size != Some(n) {
            if lu.l().nrows() != n {
                return None;
            }
            self.factor_size = Some(n);
        }
        if !lu.solve_mut(&mut self.scratch) {
            return None;
        }
        let mut dv = [0.0; 5];
        for (row, i) in (0..5).filter(|&i| kept(i)).enumerate() {
            dv[i] = dt * self.scratch[row];
        }
        Some(LumpedState {
            disc_velocity: Vector3::new(dv[ld], dv[ld + 1], dv[cd]),
            theta_rate: dv[md],
            phi_rate: dv[dd],
            ..LumpedState::default()
        })
    }

    /// What a free acceleration needs besides the applied forces (h of M q̈ = Q + h), as
    /// generalized forces: the centripetal force of the disc link's offset mass on the disc's
    /// centre, m_d φ̇² (c − o) on X and Y, with c the link's centre of mass and o the disc frame's
    /// origin (the carrier), both from the engine's bodies; and the engine's gravity on Z, on the
    /// carrier and the disc (the lateral link's weight is held by its locked z) \[N\].
    pub fn bias_forces(&self) -> LumpedForces {
        let (Some(disc), Some(carrier)) = (
            self.world.bodies.get(self.disc),
            self.world.bodies.get(self.carrier),
        ) else {
            return LumpedForces::default();
        };
        let w = disc.angvel().z;
        let offset = disc.center_of_mass() - carrier.translation();
        let f = disc.mass() * w * w;
        let weight = (disc.mass() + carrier.mass()) * self.world.gravity.z;
        LumpedForces {
            disc_force: Vector3::new(f * offset.x, f * offset.y, weight),
            ..LumpedForces::default()
        }
    }

    /// Factorises the joint-space inertia at the present configuration (for `velocity_change`
    /// within the step being prepared; the engine's step factorises its own again).
    pub fn refresh_inertia(&mut self) {
        let RigMultibody {
            world, multibody, ..
        } = self;
        if let Some(mb) = world.multibody_joints.get_multibody_mut(*multibody) {
            mb.dof_inverse_inertia(&world.bodies);
        }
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

    /// Sets the lumped state (positions by displacement from the current ones, velocities directly).
    pub fn set_state(&mut self, q: &LumpedState) -> Result<()> {
        let current = self.state();
        let (md, ld, cd, dd) = (
            self.motor_dof,
            self.lateral_dof,
            self.carrier_dof,
            self.disc_dof,
        );
        let mut disp = [0.0; 5];
        disp[md] = q.theta - current.theta;
        disp[ld] = q.disc.x - current.disc.x;
        disp[ld + 1] = q.disc.y - current.disc.y;
        disp[cd] = q.disc.z - current.disc.z;
        disp[dd] = q.phi - current.phi;
        let mb = self.mb_mut()?;
        mb.apply_displacements(&disp);
        let mut v = mb.generalized_velocity_mut();
        v[md] = q.theta_rate;
        v[ld] = q.disc_velocity.x;
        v[ld + 1] = q.disc_velocity.y;
        v[cd] = q.disc_velocity.z;
        v[dd] = q.phi_rate;
        let RigMultibody {
            world, multibody, ..
        } = self;
        // The bodies' mass properties as the engine's first step would set them (before it they
        // are zero, and so would be the joint-space inertia).
        for (_, rb) in world.bodies.iter_mut() {
            rb.recompute_mass_properties_from_colliders(&world.colliders);
        }
        if let Some(mb) = world.multibody_joints.get_multibody_mut(*multibody) {
            mb.forward_kinematics(&world.bodies, true);
            mb.update_rigid_bodies(&mut world.bodies, true);
            // Factorise the joint-space inertia now, for `velocity_change` before the first step.
            mb.dof_inverse_inertia(&world.bodies);
        }
        Ok(())
    }

    /// The lumped coordinates read from the multibody's joints.
    pub fn state(&self) -> LumpedState {
        let mb = self.mb();
        let coord = |id: usize, axis: usize| mb.link(id).map_or(0.0, |l| l.joint.coords()[axis]);
        let [motor_id, lateral_id, carrier_id, disc_id] = self.link_ids;
        let v = mb.generalized_velocity();
        let (md, ld, cd, dd) = (
            self.motor_dof,
            self.lateral_dof,
            self.carrier_dof,
            self.disc_dof,
        );
        LumpedState {
            disc: Vector3::new(
                coord(lateral_id, 0),
                coord(lateral_id, 1),
                coord(carrier_id, 2),
            ),
            disc_velocity: Vector3::new(v[ld], v[ld + 1], v[cd]),
            theta: coord(motor_id, ANG_Z),
            theta_rate: v[md],
            phi: coord(disc_id, ANG_Z),
            phi_rate: v[dd],
        }
    }

    /// Applies generalized forces for the next step: the disc force on the carrier, the disc
    /// torque on the disc, the motor torque on the motor. (rapier keeps user forces and torques
    /// across steps, and `reset_forces` clears only the forces: torques need `reset_torques`.)
    pub fn apply(&mut self, forces: &LumpedForces) {
        let f = forces.disc_force;
        let bodies = &mut self.world.bodies;
        if let Some(rb) = bodies.get_mut(self.carrier) {
            rb.reset_forces(false);
            rb.add_force(Vector::new(f.x, f.y, f.z), false);
        }
        if let Some(rb) = bodies.get_mut(self.disc) {
            rb.reset_torques(false);
            rb.add_torque(Vector::new(0.0, 0.0, forces.disc_torque), false);
        }
        if let Some(rb) = bodies.get_mut(self.motor) {
            rb.reset_torques(false);
            rb.add_torque(Vector::new(0.0, 0.0, forces.motor_torque), false);
        }
    }

    /// Advances one step of `dt`. With a prescribed drive, the motor's (kinematic) joint velocity is
    /// set so that θ lands exactly on the drive's θ(t + dt).
    pub fn step(&mut self, theta_next: Option<f64>, dt: f64) -> Result<()> {
        if self.prescribed {
            if let Some(theta_next) = theta_next {
                let theta = self.state().theta;
                let md = self.motor_dof;
                let mb = self.mb_mut()?;
                mb.generalized_velocity_mut()[md] = (theta_next - theta) / dt;
            }
        }
        self.world.step();
        Ok(())
    }
}

/// The lumped multibody's point motion over the coming step, for the velocity-level contact
/// friction (`forces::slip_friction`): a material point's velocity from the lumped coordinates
/// (the station map `LumpedShaft`) and its response to a force through the engine's joint-space
/// inertia (`RigMultibody::velocity_change`). The prediction is the velocity now plus what the
/// step's loads so far (`wrenches`, the engine's centripetal term and gravity) and the resolved
/// forces add: the slip the step ends with. Forces go into `wrenches`.
pub struct LumpedImpulse<'a> {
    mb: &'a mut RigMultibody,
    shaft: &'a LumpedShaft,
    /// The lumped state now.
    q: LumpedState,
    /// Velocity change the step's loads and the resolved forces add over it (velocities only).
    added: LumpedState,
    /// The last `velocity_per_force`'s lumped velocity changes per unit force.
    unit: [LumpedState; 2],
    dirs: [Vector3<f64>; 2],
    wrenches: &'a mut WrenchSet,
    stations: &'a StationSet,
    dt: f64,
}

impl<'a> LumpedImpulse<'a> {
    /// The point motion of `mb` at state `q` (stations `stations`) for a step of `dt` \[s\];
    /// resolved forces are added to `wrenches`.
    pub fn new(
        mb: &'a mut RigMultibody,
        shaft: &'a LumpedShaft,
        q: LumpedState,
        stations: &'a StationSet,
        wrenches: &'a mut WrenchSet,
        dt: f64,
    ) -> Self {
        let mut loads = shaft.generalized_forces(wrenches);
        loads.disc_force += mb.bias_forces().disc_force;
        let added = mb.velocity_change(&loads, dt).unwrap_or_default();
        LumpedImpulse {
            mb,
            shaft,
            q,
            added,
            unit: [LumpedState::default(); 2],
            dirs: [Vector3::zeros(); 2],
            wrenches,
            stations,
            dt,
        }
    }

    /// The velocity of `station`'s body point at `point` for the lumped velocities of `rates`
    /// at the present positions [m/s].
    fn point_velocity(
        &self,
        rates: &LumpedState,
        station: Station,
        point: &Vector3<f64>,
    ) -> Vector3<f64> {
        let q = LumpedState {
            disc_velocity: rates.disc_velocity,
            theta_rate: rates.theta_rate,
            phi_rate: rates.phi_rate,
            ..self.q
        };
        let mut k = StationSet::default();
        self.shaft.kinematics(&q, &mut k);
        let k = &k[station as usize];
        k.velocity + Vector3::z().cross(&(point - k.position)) * k.spin_rate
    }
}

fn add_rates(a: &LumpedState, b: &LumpedState, scale: f64) -> LumpedState {
    LumpedState {
        disc_velocity: a.disc_velocity + b.disc_velocity * scale,
        theta_rate: a.theta_rate + b.theta_rate * scale,
        phi_rate: a.phi_rate + b.phi_rate * scale,
        ..*a
    }
}

impl PointImpulse for LumpedImpulse<'_> {
    fn predicted_velocity(&mut self, station: Station, point: &Vector3<f64>) -> Vector3<f64> {
        let rates = add_rates(&self.q, &self.added, 1.0);
        self.point_velocity(&rates, station, point)
    }

    fn velocity_per_force(
        &mut self,
        station: Station,
        point: &Vector3<f64>,
        dirs: &[Vector3<f64>; 2],
    ) -> [Vector3<f64>; 2] {
        let origin = self.stations[station as usize].position;
        let mut out = [Vector3::zeros(); 2];
        for (i, d) in dirs.iter().enumerate() {
            let mut w = WrenchSet::default();
            w[station as usize].add_force_at(&origin, point, d);
            let g = self.shaft.generalized_forces(&w);
            self.unit[i] = self.mb.velocity_change(&g, self.dt).unwrap_or_default();
            out[i] = self.point_velocity(&self.unit[i], station, point);
        }
        self.dirs = *dirs;
        out
    }

    fn add_force(&mut self, station: Station, point: &Vector3<f64>, force: &Vector3<f64>) {
        let origin = self.stations[station as usize].position;
        self.wrenches[station as usize].add_force_at(&origin, point, force);
        for i in 0..2 {
            self.added = add_rates(&self.added, &self.unit[i], self.dirs[i].dot(force));
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
    use super::*;
    use crate::forces::ForceSet;
    use crate::model::RunSpec;
    use crate::Scenario;

    /// The velocity-level friction's prediction is the step's end: on the bench in a rolling
    /// whirl's state (the disc 1.5 mm off centre in a 0.1 mm clearance, 6 m/s round the bore,
    /// spinning at 1600 rpm), the predicted velocity of the rim point in contact against the
    /// engine's step taken with the same loads, the point's velocity from the rates it ends with
    /// at the positions it starts from. Measured 2.5e-5 m/s of a 6 m/s whirl: the imbalance's
    /// centrifugal force, which `bias_forces` reads from the disc body's spin, still at rest
    /// before the engine's first step (read from the joints instead, the rest is 5.2e-9 m/s);
    /// leaving out the step's own loads (the normal force of 28 kN and the springs) it missed by
    /// 0.25 m/s.
    #[test]
    fn the_point_prediction_is_the_velocity_the_step_ends_with() {
        let text = "preset = \"bench\"\n[casing]\nclearance = 1e-4\n\
                    [drive]\nprofile = \"constant\"\nspeed_rpm = 1600.0\n\
                    [simulation]\ndt = 1.25e-5\n";
        let scenario = Scenario::from_toml(text, "test", "test").unwrap();
        let spec = RunSpec::new(&scenario, None).unwrap();
        let (rig, dt) = (spec.rig(), 1.25e-5);
        let mut mb = RigMultibody::new(rig, &spec.drive, dt).unwrap();
        let alpha = 0.7f64;
        let n = Vector3::new(alpha.cos(), alpha.sin(), 0.0);
        let t = Vector3::z().cross(&n);
        let spin = 1600.0 * std::f64::consts::PI / 30.0;
        let q = LumpedState {
            disc: n * 1.5e-3,
            disc_velocity: t * -6.0 + n * 0.3,
            theta: 0.0,
            theta_rate: spin,
            phi: 0.0,
            phi_rate: spin + 2.0,
        };
        mb.set_state(&q).unwrap();
        mb.refresh_inertia();
        let q = mb.state();
        let shaft = LumpedShaft::new(rig);
        let mut stations = StationSet::default();
        shaft.kinematics(&q, &mut stations);
        let forces = ForceSet::for_rig(rig, spec.geometry(), &spec.drive, None);
        let mut state = vec![0.0; forces.state_len()];
        forces.init_state(&stations, &mut state);
        let (mut wrenches, mut slips) = (WrenchSet::default(), Vec::new());
        let mut rates = vec![0.0; forces.state_len()];
        forces.apply(
            0.0,
            &stations,
            &state,
            &mut wrenches,
            &mut slips,
            &mut rates,
        );
        let contact = slips.first().expect("the disc presses the casing");
        let point = contact.point;
        let mut impulse = LumpedImpulse::new(&mut mb, &shaft, q, &stations, &mut wrenches, dt);
        let predicted = impulse.predicted_velocity(Station::Disc, &point);
        let blind = impulse.point_velocity(&q, Station::Disc, &point);
        let loads = shaft.generalized_forces(&wrenches);
        mb.apply(&loads);
        let theta_next = spec.drive.motion(dt).map(|m| m.0);
        mb.step(theta_next, dt).unwrap();
        let q1 = mb.state();
        let ended = LumpedState {
            disc_velocity: q1.disc_velocity,
            theta_rate: q1.theta_rate,
            phi_rate: q1.phi_rate,
            ..q
        };
        let mut end = StationSet::default();
        shaft.kinematics(&ended, &mut end);
        let k = &end[Station::Disc as usize];
        let actual = k.velocity + Vector3::z().cross(&(point - k.position)) * k.spin_rate;
        let error = (predicted - actual).norm();
        println!(
            "F_N {:.0} N: predicted {predicted:?}, the step's {actual:?}: {error:.2e} m/s; \
             without the step's loads {:.3e} m/s off",
            contact.limit / rig.params().casing.contact.friction,
            (blind - actual).norm()
        );
        assert!(error < 2.5e-4, "{error}");
    }
}
