//! The segmented shaft by Featherstone's articulated-body algorithm (`simulation.segmented_solver
//! = "articulated"`, the default): the tree of `super` in joint coordinates, O(N) per step.
//!
//! The chain, top first: `lateral` (massless, prismatic along the fixed x and y: the top
//! bearing's play, locked when the top is pinned) → `motor` (revolute about z at z = L) → `slide`
//! (massless, prismatic along the motor's axis: the axial slide Z) → `segment[N−1]` (spherical,
//! the pin) → … → `segment[0]` (spherical). A top bearing (`shaft.top_bearing_stiffness`) is the
//! lateral joint's spring along x and y, explicit as the bending springs and the bottom bearing
//! (no numerical damping; the step check covers it), and its damper, implicit. The disc is rigidly part of its segment's body, so each body's spatial inertia is
//! its segment, the liquid's point mass on it and, on the disc's segment, the disc with its
//! imbalance and its liquid.
//!
//! Frames: a segment's body frame has its origin at the segment's top node (its joint) and its z
//! axis along the segment, so its bottom node is at (0, 0, −ℓ). Spatial vectors are Featherstone's
//! [ω; v] and [n; f] in a body's frame, about the frame's origin. A spherical joint's velocity is
//! the child's angular velocity relative to its parent, in the child's frame: its motion subspace
//! is [1; 0] and constant, so the joint adds no velocity-product term of its own.
//!
//! One step (semi-implicit Euler, as the rapier solver): the articulated-body algorithm (RBDA,
//! Featherstone 2008, Table 7.1) gives the joint accelerations for the current positions and
//! velocities, with the base accelerating upward at g in place of gravity; velocities advance
//! first, then positions with the new velocities (joint rotations by the exponential map). The
//! bending springs are explicit joint torques; the joint dampers are implicit (backward Euler on
//! the velocity: a damper c on a joint DoF adds hc to its joint-space inertia D and −c q̇ to its
//! force, exact for joint dampers in this algorithm and free; MuJoCo treats joint damping the
//! same way). The torsion springs of the short segments are too stiff for an explicit step
//! (N = 21: about 2.3e5 rad/s, ωh ≈ 2.9 at the bench's step). They and the axial slide's spring
//! are explicit springs on a damper of max(c, hk) (`step_damping`): stiffness-proportional damping
//! β = c/k ≥ h/2 keeps an explicit spring stable at any ω (the step's characteristic polynomial
//! (1 + hβω²)z² − (2 + hβω² − h²ω²)z + 1 has both roots inside the unit circle when
//! h²ω²(1 − 2β/h) < 4). Where the rig's own damper is at least hk (the bench: β_T = C_T/K_T =
//! 5.4e-5 s against h = 1.25e-5 s) the step carries exactly the rig's damping; below it, the
//! difference is numerical damping, which the energy balance shows (it counts the rig's dampers
//! only). The implicit spring −k(q + hq̇) taken before added hk to the damper at any c: on the
//! bench in heavy rub that was 0.5 % (torsion) and 0.8 % (the axial slide, resolved at
//! ωh = 0.011) of the drive work, dissipated by nothing in the rig.
//!
//! The velocity-product terms (gyroscopic, centrifugal, Coriolis: each body's bias force
//! v ×* I v and each joint's velocity-product acceleration v ×m v_J) are taken at the step's
//! midpoint velocity, v + h a/2: a first pass gives the accelerations with them at v (the
//! velocity-level friction predicts from it), a second pass the step's with them at v + h a₀/2,
//! a₀ the first pass's accelerations with the loads the friction resolved (an explicit
//! midpoint, RK2, for these terms; the articulated inertias depend on the positions only and
//! serve both passes; the loads' accelerations are linear in them and added back). The midpoint
//! is what keeps symplectic Euler stable with gyroscopic terms: on the linearised chain (N = 21,
//! 1600 rpm, h = 1.25e-5 s) the θ-method on them grows the whirl at about 32(θ − ½)·Ω/(167.6
//! rad/s) per second (θ = 0 explicit, θ = 1 the linearly implicit step this solver took before,
//! whose undamped bench diverged in 0.06 s), and θ = ½ is neutral; the explicit midpoint's own
//! error grows a rotation at h³g⁴/8 (g = J_p Ω/J_d: 1.6e-3 /s for the bench's disc at 10 000
//! rpm). Undamped, the bench's energy then drifts by 9.5e-11 (1600 rpm) and 1.6e-8 (10 000 rpm)
//! of itself per revolution at the usual step (`tests/segmented_energy.rs`; before, the undamped
//! chain diverged there). A midpoint that left out the friction's loads (60 kN of rub at 6 kN of
//! friction) put 2.5–5 % of the drive work into a heavy-rub whirl at the bench's step. The
//! second pass (velocities and loads only) costs 5 % on a heavy-rub run (the bench at 100 µm,
//! 1 s: 1.05 → 1.10 s) and 21 % on a bare step (9.2 → 11.1 µs at N = 21).
//!
//! A prescribed motor's acceleration is known: (θ̇(t + h) − θ̇(t))/h with θ̇(t + h) the rate that
//! lands on the profile's next angle; the chain below it responds through its inertia.
//!
//! The bit's dry friction (`hold_spin`): the bias pass and pass 3 run a second time for a unit
//! torque about the bit body's axis alone (same articulated inertias, no velocity terms, the base
//! and a prescribed motor at rest). Both passes are linear in the loads, so the step's joint
//! accelerations are the free ones plus the friction torque times that response; the torque is the
//! exact stop of `forces::spin_friction::resolve` for the bit's free spin acceleration and its gain.

mod dynamics;
mod passes;
mod point;
mod spatial;
mod units;

use super::{step_damping, JointStart, SegmentedDynamics, ShaftLayout};
use crate::error::{AssemblyError, Result};
use crate::forces::spin_friction::{self, FrictionOutcome, SpinFriction};
use crate::stations::{LumpedState, Station, StationKinematics, StationSet, WrenchSet};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

type V3 = Vector3<f64>;
type M3 = Matrix3<f64>;

use passes::Pass;
use spatial::{
    quaternion_from_rotation_vector, right_jacobian_inverse_t_mul, rotation_vector_from_quaternion,
    Force, Inertia, Motion, Placement,
};

/// One body of the chain and its per-step quantities.
#[derive(Clone, Copy, Debug)]
struct Link {
    /// The body's spatial inertia about its origin, in its frame (constant).
    inertia: Inertia,
    /// Its frame in its parent's.
    placement: Placement,
    /// world_from_body rotation and the body's origin in the world \[m\].
    world_from_body: M3,
    origin_in_world: V3,
    /// Spatial velocity in the body's frame.
    vel: Motion,
    /// Velocity-product acceleration v ×m v_J.
    bias_acc: Motion,
    /// Articulated inertia (pass 2) and its reduction across the body's joint.
    ia: Inertia,
    reduced: Inertia,
    /// External force on the body, in its frame about its origin.
    ext: Force,
}

/// The joint-space quantities of a spherical joint after pass 2.
#[derive(Clone, Copy, Debug)]
struct SphericalSolve {
    /// D⁻¹ [1/(kg m²)].
    d_inv: M3,
    /// U = I^A S by blocks (S = [1; 0]): [A; D].
    ua: M3,
    ud: M3,
}

impl SphericalSolve {
    fn zero() -> Self {
        SphericalSolve {
            d_inv: M3::zeros(),
            ua: M3::zeros(),
            ud: M3::zeros(),
        }
    }
}

/// The joint-space quantities of a one-DoF joint after pass 2.
#[derive(Clone, Copy, Debug, Default)]
struct AxisSolve {
    /// U = I^A S.
    big_u: Force,
    /// Sᵀ I^A, as a force-shaped vector (Uᵀ when I^A is symmetric).
    row: Force,
    /// D = Sᵀ U (+ implicit terms).
    d: f64,
}

const LATERAL: usize = 0;
const MOTOR: usize = 1;
const SLIDE: usize = 2;
/// The first segment's link (the top segment).
const TOP: usize = 3;

/// The joint-space quantities of the lateral joint after pass 2 (a top bearing).
#[derive(Clone, Copy, Debug, Default)]
struct LateralSolve {
    /// D⁻¹ of its two translations, with the bearing's implicit spring and damper [1/kg].
    d_inv: nalgebra::Matrix2<f64>,
    /// Sᵀ I^A for x and y, as force-shaped vectors.
    rows: [Force; 2],
}

/// The segmented shaft, advanced by the articulated-body algorithm.
#[derive(Clone)]
pub struct ArticulatedShaft {
    layout: ShaftLayout,
    /// The lateral joint, motor, slide, then the segments top (s = N − 1) to bottom (s = 0).
    links: Vec<Link>,
    /// The top's lateral offset x, y in the top bearing \[m\] and its rate [m/s] (zero when the
    /// top is pinned).
    lateral: [f64; 2],
    lateral_rate: [f64; 2],
    lateral_solve: LateralSolve,
    /// θ \[rad\] and θ̇ [rad/s].
    theta: f64,
    theta_rate: f64,
    /// The axial slide Z \[m\] and Ż [m/s].
    axial: f64,
    axial_rate: f64,
    /// Each joint's rotation (child relative to parent), bottom joint (s = 0) first.
    joint_rotation: Vec<UnitQuaternion<f64>>,
    /// Each joint's relative angular velocity in the child's frame [rad/s], bottom first.
    joint_rate: Vec<V3>,
    /// Each joint's rotation vector (x, y tilt, z twist) \[rad\], from `forward`, bottom first.
    joint_log: Vec<V3>,
    /// Twist of the joints from the top down to each joint, inclusive \[rad\], from `forward`.
    twist_above: Vec<f64>,
    /// The bending joints' kinks (x, y of `joint_log`) \[rad\] and their moments [N m] at the
    /// step's start (`ShaftLayout::bending_moments`), s = 0 … N − 2.
    bend_kink: Vec<[f64; 2]>,
    bend_moment: Vec<[f64; 2]>,
    /// Pass-2 results of the spherical joints, by link.
    spherical: Vec<SphericalSolve>,
    motor_solve: AxisSolve,
    slide_solve: AxisSolve,
    /// The free motion's pass, and the response to a unit spin torque at a station.
    free: Pass,
    unit: Pass,
    /// The responses to unit forces at a point (`PointImpulse::velocity_per_force`, solved down
    /// to the point's link only).
    point_units: units::UnitPair,
    /// The joint and body accelerations of the contact forces resolved so far in the step (the
    /// sums of their unit responses), which the next contacts' predictions see and
    /// `apply_contact_forces` takes into the step; whether there are any.
    contact_qdd: Vec<V3>,
    contact_acc: Vec<Motion>,
    contact_pending: bool,
    /// The link, its point \[m\] (link frame) and the world directions of the last unit
    /// responses (`point_units`, solved for every link).
    unit_at: Option<(usize, V3, [V3; 2])>,
    /// The joints' rates at the start of the step, which their dampers act on while the second
    /// pass sees the midpoint rates [rad/s], the axial slide's and the lateral joint's [m/s],
    /// and the motor's [rad/s].
    step_joint_rate: Vec<V3>,
    step_axial_rate: f64,
    step_lateral_rate: [f64; 2],
    step_theta_rate: f64,
    /// A prescribed motor's work over the last step \[J\].
    step_drive_work: Option<f64>,
    /// The joint accelerations the step's resolved loads add (the contacts' friction, the bit's
    /// stick): the second pass recomputes the free motion and adds them back.
    load_qdd: Vec<V3>,
    /// Each body's velocity-product acceleration accumulated down the chain at the step's
    /// start, body frame: the part of the first pass's spatial accelerations that the joint
    /// accelerations do not give.
    velocity_product: Vec<Motion>,
    /// Each joint's own force in the step (springs at the start's positions, dampers on the
    /// start's rates), by link: \[N m\] for the segments' and the motor's, \[N\] for the slide's
    /// and the lateral joint's (`joint_forces`).
    joint_force: Vec<V3>,
    /// The prepared step \[s\].
    h: f64,
    /// Whether `free` already holds this step's accelerations (`begin_step`).
    prepared: bool,
}

/// The spatial axis of the motor's revolute joint and of the axial slide.
const SPIN_AXIS: Motion = Motion {
    w: V3::new(0.0, 0.0, 1.0),
    v: V3::new(0.0, 0.0, 0.0),
};
const SLIDE_AXIS: Motion = Motion {
    w: V3::new(0.0, 0.0, 0.0),
    v: V3::new(0.0, 0.0, 1.0),
};
/// The lateral joint's two axes, the fixed x and y.
const LATERAL_AXES: [Motion; 2] = [
    Motion {
        w: V3::new(0.0, 0.0, 0.0),
        v: V3::new(1.0, 0.0, 0.0),
    },
    Motion {
        w: V3::new(0.0, 0.0, 0.0),
        v: V3::new(0.0, 1.0, 0.0),
    },
];

impl ArticulatedShaft {
    /// Builds the chain at rest, upright.
    pub(crate) fn new(layout: ShaftLayout) -> Self {
        let n = layout.segments;
        let ell = layout.inertia.length;
        let seg = &layout.inertia;
        let d = &layout.disc;
        let identity = Placement {
            e: M3::identity(),
            rz: 0.0,
        };
        let link = |inertia: Inertia| Link {
            inertia,
            placement: identity,
            world_from_body: M3::identity(),
            origin_in_world: V3::zeros(),
            vel: Motion::default(),
            bias_acc: Motion::default(),
            ia: Inertia::zero(),
            reduced: Inertia::zero(),
            ext: Force::default(),
        };
        let j_m = layout.motor_inertia;
        let mut links = Vec::with_capacity(n + TOP);
        links.push(link(Inertia::zero()));
        // The motor's rotor turns about its axis; it does not follow the top in its bearing.
        links.push(link(Inertia::rigid(
            0.0,
            V3::zeros(),
            M3::from_diagonal_element(j_m),
        )));
        links.push(link(Inertia::zero()));
        for s in (0..n).rev() {
            let mut inertia = Inertia::rigid(
                seg.mass,
                V3::new(0.0, 0.0, -0.5 * ell),
                M3::from_diagonal(&V3::new(
                    seg.transverse_inertia,
                    seg.transverse_inertia,
                    seg.polar_inertia,
                )),
            );
            let (m_a, h_a) = layout.added[s];
            if m_a > 0.0 {
                inertia = inertia.add(&Inertia::rigid(
                    m_a,
                    V3::new(0.0, 0.0, h_a - ell),
                    M3::zeros(),
                ));
            }
            if s == layout.disc_point.segment {
                let z = layout.disc_point.height - ell;
                inertia = inertia.add(&Inertia::rigid(
                    d.mass,
                    V3::new(0.0, 0.0, z),
                    M3::from_diagonal(&V3::new(
                        d.diametral_inertia,
                        d.diametral_inertia,
                        d.polar_inertia,
                    )),
                ));
                let [ex, ey] = d.imbalance_offset;
                if d.imbalance_mass > 0.0 {
                    inertia = inertia.add(&Inertia::rigid(
                        d.imbalance_mass,
                        V3::new(ex, ey, z),
                        M3::zeros(),
                    ));
                }
                let (m_a, h_a) = layout.added[n];
                if m_a > 0.0 {
                    inertia = inertia.add(&Inertia::rigid(
                        m_a,
                        V3::new(0.0, 0.0, z + h_a),
                        M3::zeros(),
                    ));
                }
            }
            links.push(link(inertia));
        }
        let mut shaft = ArticulatedShaft {
            links,
            lateral: [0.0; 2],
            lateral_rate: [0.0; 2],
            lateral_solve: LateralSolve::default(),
            theta: 0.0,
            theta_rate: 0.0,
            axial: 0.0,
            axial_rate: 0.0,
            joint_rotation: vec![UnitQuaternion::identity(); n],
            joint_rate: vec![V3::zeros(); n],
            step_joint_rate: vec![V3::zeros(); n],
            step_axial_rate: 0.0,
            step_lateral_rate: [0.0; 2],
            step_theta_rate: 0.0,
            joint_log: vec![V3::zeros(); n],
            twist_above: vec![0.0; n],
            bend_kink: vec![[0.0; 2]; n.saturating_sub(1)],
            bend_moment: vec![[0.0; 2]; n.saturating_sub(1)],
            spherical: vec![SphericalSolve::zero(); n + TOP],
            motor_solve: AxisSolve::default(),
            slide_solve: AxisSolve::default(),
            free: Pass::new(n + TOP),
            unit: Pass::new(n + TOP),
            point_units: units::UnitPair::new(n + TOP),
            contact_qdd: vec![V3::zeros(); n + TOP],
            contact_acc: vec![Motion::default(); n + TOP],
            contact_pending: false,
            unit_at: None,
            step_drive_work: None,
            load_qdd: vec![V3::zeros(); n + TOP],
            velocity_product: vec![Motion::default(); n + TOP],
            joint_force: vec![V3::zeros(); n + TOP],
            h: 0.0,
            prepared: false,
            layout,
        };
        shaft.forward();
        shaft
    }

    /// Segment s's link.
    fn link_of(&self, s: usize) -> usize {
        self.layout.segments + TOP - 1 - s
    }

    /// Segment of link k ≥ TOP.
    fn segment_of(&self, k: usize) -> usize {
        self.layout.segments + TOP - 1 - k
    }

    /// Pass 1: every body's frame, world pose, velocity and velocity-product acceleration from
    /// the joints' coordinates and rates.
    fn forward(&mut self) {
        let ell = self.layout.inertia.length;
        let length = self.layout.length;
        let mut parent_rot = M3::identity();
        let mut parent_pos = V3::zeros();
        let mut parent_vel = Motion::default();
        let mut twist = 0.0;
        for s in (0..self.layout.segments).rev() {
            let log = rotation_vector_from_quaternion(&self.joint_rotation[s]);
            twist += log.z;
            self.joint_log[s] = log;
            self.twist_above[s] = twist;
        }
        for k in 0..self.links.len() {
            let placement = match k {
                // The lateral link's frame is the fixed frame moved by (x, y, 0): the placement
                // carries no rotation and the base has no angular motion, so only its origin
                // (below) sees the offset.
                LATERAL => Placement {
                    e: M3::identity(),
                    rz: 0.0,
                },
                MOTOR => {
                    let (s, c) = self.theta.sin_cos();
                    Placement {
                        e: M3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
                        rz: length,
                    }
                }
                SLIDE => Placement {
                    e: M3::identity(),
                    rz: self.axial,
                },
                _ => Placement {
                    e: *self.joint_rotation[self.segment_of(k)]
                        .to_rotation_matrix()
                        .matrix(),
                    rz: if k == TOP { 0.0 } else { -ell },
                },
            };
            let vj = self.joint_motion(k);
            let l = &mut self.links[k];
            l.origin_in_world = parent_pos + parent_rot.column(2) * placement.rz;
            if k == LATERAL {
                l.origin_in_world += V3::new(self.lateral[0], self.lateral[1], 0.0);
            }
            l.world_from_body = parent_rot * placement.e;
            l.vel = placement.motion_to_child(&parent_vel).add(&vj);
            l.bias_acc = l.vel.cross(&vj);
            l.placement = placement;
            parent_rot = l.world_from_body;
            parent_pos = l.origin_in_world;
            parent_vel = l.vel;
        }
    }

    /// Link k's joint velocity v_J, in its frame: the joint's rates along its motion subspace.
    fn joint_motion(&self, k: usize) -> Motion {
        match k {
            LATERAL => Motion {
                w: V3::zeros(),
                v: V3::new(self.lateral_rate[0], self.lateral_rate[1], 0.0),
            },
            MOTOR => Motion {
                w: V3::new(0.0, 0.0, self.theta_rate),
                v: V3::zeros(),
            },
            SLIDE => Motion {
                w: V3::zeros(),
                v: V3::new(0.0, 0.0, self.axial_rate),
            },
            _ => Motion {
                w: self.joint_rate[self.segment_of(k)],
                v: V3::zeros(),
            },
        }
    }

    /// Pass 1's velocities and velocity-product accelerations alone, for the joints' current
    /// rates at unchanged positions (the placements of the last `forward`).
    fn refresh_velocities(&mut self) {
        let mut parent_vel = Motion::default();
        for k in 0..self.links.len() {
            let vj = self.joint_motion(k);
            let l = &mut self.links[k];
            l.vel = l.placement.motion_to_child(&parent_vel).add(&vj);
            l.bias_acc = l.vel.cross(&vj);
            parent_vel = l.vel;
        }
    }

    /// The spin angle of segment s about its axis: θ plus the twists of the joints above it
    /// \[rad\].
    fn spin_angle(&self, s: usize) -> f64 {
        self.theta + self.twist_above[s]
    }

    /// A point fixed on link k, at `local` in its frame \[m\].
    fn point_kinematics(&self, k: usize, local: V3, angle: f64) -> StationKinematics {
        let l = &self.links[k];
        let axis = l.world_from_body.column(2).into_owned();
        let w = l.world_from_body * l.vel.w;
        StationKinematics {
            position: l.origin_in_world + l.world_from_body * local,
            velocity: l.world_from_body * (l.vel.v + l.vel.w.cross(&local)),
            angle,
            spin_rate: l.vel.w.z,
            tilt: [axis.x, axis.y],
            tilt_rate: [w.x, w.y],
        }
    }

    /// Adds a world force `force` \[N\] at the world point `point` \[m\] and a world torque `torque`
    /// [N m] to link k's external force.
    fn push_world(&mut self, k: usize, point: &V3, force: &V3, torque: &V3) {
        let l = &mut self.links[k];
        let moment = (point - l.origin_in_world).cross(force) + torque;
        l.ext.n += l.world_from_body.tr_mul(&moment);
        l.ext.f += l.world_from_body.tr_mul(force);
    }

    /// At the point `local` of link k \[m\]: the stationary lateral damping −α m v of a body of
    /// `mass` \[kg\] centred there, and the upward m_a g that holds a weightless added mass `added`
    /// \[kg\] there.
    fn hold(&mut self, k: usize, local: V3, mass: f64, added: f64) {
        let (alpha, g) = (self.layout.lateral_alpha, self.layout.gravity);
        let l = &mut self.links[k];
        let v = l.world_from_body * (l.vel.v + l.vel.w.cross(&local));
        let force = V3::new(-alpha * mass * v.x, -alpha * mass * v.y, added * g);
        // In the link's frame, about its origin: the force at `local`.
        let f = l.world_from_body.tr_mul(&force);
        l.ext.n += local.cross(&f);
        l.ext.f += f;
    }

    /// Where the disc's centre of mass (with its imbalance) is on its link \[m\].
    fn disc_com_local(&self) -> V3 {
        let d = &self.layout.disc;
        let m = self.layout.disc_mass();
        let [ex, ey] = d.imbalance_offset;
        let share = if m > 0.0 { d.imbalance_mass / m } else { 0.0 };
        V3::new(
            share * ex,
            share * ey,
            self.layout.disc_point.height - self.layout.inertia.length,
        )
    }

    /// The motor's joint acceleration for the step: prescribed, the rate change that lands on
    /// the profile's next angle [rad/s²]; `None` when the motor is driven by its torque.
    fn motor_acc(&self, theta_next: Option<f64>, h: f64) -> Option<f64> {
        match (self.layout.prescribed, theta_next) {
            (true, Some(next)) => Some(((next - self.theta) / h - self.theta_rate) / h),
            (true, None) => Some(0.0),
            (false, _) => None,
        }
    }

    /// Integrates the step with the joint accelerations in `self.free`: velocities first, then
    /// positions with the new velocities.
    fn integrate(&mut self, theta_next: Option<f64>, h: f64) {
        let lateral = self.free.qdd[LATERAL];
        for (i, a) in [lateral.x, lateral.y].into_iter().enumerate() {
            self.lateral_rate[i] += h * a;
            self.lateral[i] += h * self.lateral_rate[i];
        }
        self.theta_rate += h * self.free.qdd[MOTOR].z;
        self.theta += h * self.theta_rate;
        if let (true, Some(next)) = (self.layout.prescribed, theta_next) {
            self.theta = next;
        }
        self.axial_rate += h * self.free.qdd[SLIDE].z;
        self.axial += h * self.axial_rate;
        for k in TOP..self.links.len() {
            let s = self.segment_of(k);
            self.joint_rate[s] += h * self.free.qdd[k];
            let w = self.joint_rate[s];
            let q = &mut self.joint_rotation[s];
            *q *= quaternion_from_rotation_vector(&(h * w));
            q.renormalize_fast();
        }
        self.forward();
    }

    /// The link that carries a station.
    fn station_link(&self, station: Station) -> usize {
        let lay = &self.layout;
        match station {
            Station::Motor => MOTOR,
            Station::Disc => self.link_of(lay.disc_point.segment),
            Station::RubScrew => self.link_of(lay.rub_screw_point.segment),
            Station::Bit => self.link_of(0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::passes::reduce_spherical;
    use super::*;
    use nalgebra::{Matrix6, Vector6};

    fn inertia6(i: &Inertia) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&i.a);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&i.b);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&i.d);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&i.c);
        m
    }

    /// Featherstone's motion transform parent → child as a 6×6 matrix, built from its definition:
    /// ω_c = Eᵀ ω_p, v_c = Eᵀ (v_p − r × ω_p).
    fn motion6(p: &Placement) -> Matrix6<f64> {
        let et = p.e.transpose();
        let rx = V3::new(0.0, 0.0, p.rz).cross_matrix();
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&et);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&et);
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-et * rx));
        x
    }

    fn sample() -> (Inertia, Placement) {
        let body = Inertia::rigid(
            1.3,
            V3::new(0.002, -0.001, -0.013),
            M3::new(3e-4, 1e-5, 2e-6, 1e-5, 2.5e-4, -3e-6, 2e-6, -3e-6, 8e-4),
        );
        let e = *UnitQuaternion::from_scaled_axis(V3::new(0.03, -0.02, 0.7))
            .to_rotation_matrix()
            .matrix();
        (body, Placement { e, rz: -0.0267 })
    }

    /// The block formulas against the 6×6 products: Xᵀ I X, X m, Xᵀ f (to 1e-15 relative).
    #[test]
    fn spatial_transforms_match_their_matrices() {
        let (body, p) = sample();
        let x = motion6(&p);
        let expected = x.transpose() * inertia6(&body) * x;
        let got = inertia6(&p.inertia_to_parent(&body));
        assert!(
            (got - expected).norm() <= 1e-15 * expected.norm(),
            "{got} vs {expected}"
        );
        let m = Motion {
            w: V3::new(0.3, -1.2, 40.0),
            v: V3::new(0.01, 0.02, -0.03),
        };
        let mc = p.motion_to_child(&m);
        let expected = x * Vector6::new(m.w.x, m.w.y, m.w.z, m.v.x, m.v.y, m.v.z);
        let got = Vector6::new(mc.w.x, mc.w.y, mc.w.z, mc.v.x, mc.v.y, mc.v.z);
        assert!((got - expected).norm() <= 1e-15 * expected.norm());
        let f = Force {
            n: V3::new(0.1, 0.2, -0.3),
            f: V3::new(5.0, -4.0, 30.0),
        };
        let fp = p.force_to_parent(&f);
        let expected = x.transpose() * Vector6::new(f.n.x, f.n.y, f.n.z, f.f.x, f.f.y, f.f.z);
        let got = Vector6::new(fp.n.x, fp.n.y, fp.n.z, fp.f.x, fp.f.y, fp.f.z);
        assert!((got - expected).norm() <= 1e-15 * expected.norm());
        // Power is frame-independent: (X m)·f_c = m·(Xᵀ f_c).
        assert!((mc.dot(&f) - m.dot(&fp)).abs() <= 1e-15 * m.dot(&fp).abs().max(1.0));
    }

    /// A spherical joint's reduction against its 6×6 definition I^A − U D_j⁻¹ Uᵀ (U = I^A S,
    /// S = [1; 0], D_j = Sᵀ I^A S + Δ) with implicit dampers Δ: measured 1.0e-17 of |I^A|.
    /// Without them it leaves no angular stiffness (a spherical joint transmits only force): I^a
    /// maps any pure rotation about the joint to zero force.
    #[test]
    fn spherical_reduction_is_its_definition_and_transmits_force_only() {
        let (body, _) = sample();
        let full = inertia6(&body);
        let mut s6 = nalgebra::Matrix6x3::zeros();
        s6.fixed_view_mut::<3, 3>(0, 0).copy_from(&M3::identity());
        for implicit in [V3::new(2e-5, 2e-5, 5e-5), V3::zeros()] {
            let d = body.a + M3::from_diagonal(&implicit);
            let d_inv = d.try_inverse().unwrap();
            let u = full * s6;
            let expected = full - u * d_inv * u.transpose();
            let got = inertia6(&reduce_spherical(&body, &d_inv, &implicit));
            let error = (got - expected).norm() / full.norm();
            println!("Δ = {implicit:?}: {error:.2e}");
            assert!(error < 1e-16, "{error}");
        }
        let d_inv = body.a.try_inverse().unwrap();
        let reduced = reduce_spherical(&body, &d_inv, &V3::zeros());
        let f = reduced.mul(&Motion {
            w: V3::new(1.0, -2.0, 0.5),
            v: V3::zeros(),
        });
        assert!(f.n.norm() < 1e-12 && f.f.norm() < 1e-12, "{f:?}");
        // A translation still meets the body's mass (less what the free rotation relieves).
        let f = reduced.mul(&Motion {
            w: V3::zeros(),
            v: V3::new(1.0, 0.0, 0.0),
        });
        assert!(f.f.x > 0.0 && f.f.x < 1.3);
    }

    /// The series exponential and logarithm of SO(3) against nalgebra's closed forms, on both
    /// sides of their switch (|θ| = 1e-3) and at a step's turn (2e-3 rad) and a bending
    /// rotation (1e-5 rad): measured within 3.1e-20 (quaternion) and 2.5e-16 relative (rotation
    /// vector, also from −q).
    #[test]
    fn the_small_angle_exponential_and_logarithm_are_the_closed_forms() {
        let (mut worst_q, mut worst_log) = (0.0f64, 0.0f64);
        for scale in [1e-9, 1e-5, 4e-4, 9.9e-4, 1.01e-3, 2e-3, 0.3] {
            for dir in [V3::new(0.3, -0.8, 0.5), V3::new(-0.1, 0.05, -0.99), V3::z()] {
                let theta = dir.normalize() * scale;
                let q = super::spatial::quaternion_from_rotation_vector(&theta);
                let exact = UnitQuaternion::from_scaled_axis(theta);
                worst_q = worst_q.max((q.coords - exact.coords).norm());
                let back = super::spatial::rotation_vector_from_quaternion(&exact);
                worst_log = worst_log.max((back - theta).norm() / scale);
                let flipped = UnitQuaternion::new_unchecked(-exact.into_inner());
                let back = super::spatial::rotation_vector_from_quaternion(&flipped);
                worst_log = worst_log.max((back - theta).norm() / scale);
            }
        }
        println!("exp {worst_q:.2e}, log {worst_log:.2e} relative");
        assert!(
            worst_q < 3e-19 && worst_log < 2.5e-15,
            "{worst_q} {worst_log}"
        );
    }

    /// J_r⁻ᵀ(θ): for a joint at the rotation vector θ turning at the body rate ω,
    /// ⟨J_r⁻ᵀ(θ) g, ω⟩ = ⟨g, θ̇⟩ with θ̇ from log(exp(θ) exp(εω)) by central differences, on both
    /// sides of the series' switch (|θ| = 0.01): measured 1.5e-10 relative.
    #[test]
    fn the_joint_springs_see_the_rotation_vectors_rate() {
        let g = V3::new(0.3, -1.2, 0.7);
        let w = V3::new(-0.4, 0.9, 2.0);
        for theta in [
            V3::new(0.002, -0.004, 0.003),
            V3::new(0.006, 0.005, -0.007),
            V3::new(0.3, -0.5, 0.8),
        ] {
            let q = UnitQuaternion::from_scaled_axis(theta);
            let eps = 1e-6;
            let at = |s: f64| (q * UnitQuaternion::from_scaled_axis(w * s)).scaled_axis();
            let rate = (at(eps) - at(-eps)) / (2.0 * eps);
            let lhs = super::spatial::right_jacobian_inverse_t_mul(&theta, &g).dot(&w);
            let rhs = g.dot(&rate);
            println!("|θ| = {:.4}: {lhs:.12} against {rhs:.12}", theta.norm());
            assert!(
                (lhs - rhs).abs() < 1.5e-9 * rhs.abs().max(1.0),
                "{lhs} {rhs}"
            );
        }
    }
    /// A force's work in the step is its product with its material point's velocity from the
    /// joints' rates at the step's end through the start's kinematics, J(q)·q̇': the friction's
    /// dissipation takes that velocity as the predicted one less `kinematic_part` (the body
    /// frame's turn and the chain's velocity-product accelerations over the step). Checked on the
    /// bench shaft whirling, tilted and spinning at 1600 rpm, a rim point loaded with 40 N: the
    /// step taken, the start's shaft given the end's rates. Measured 2.7e-6 m/s at a 6.3 m/s
    /// surface speed; 1.4e-3 m/s with the frame's turn alone.
    #[test]
    fn the_work_velocity_is_the_end_rates_through_the_start_kinematics() {
        use crate::forces::PointImpulse;
        use crate::segmented::whirl_probe;
        let spec = whirl_probe::bench();
        let h = spec.sim().dt;
        let layout = ShaftLayout::new(spec.rig(), spec.drive(), 21).unwrap();
        let mut shaft = ArticulatedShaft::new(layout);
        let (mut worst, mut worst_turn, mut speed) = (0.0f64, 0.0f64, 0.0f64);
        whirl_probe::run(&spec, &mut shaft, |shaft, next, _, point, radial| {
            let k = shaft.station_link(Station::Disc);
            let r = shaft.local_point(k, &point);
            let start = shaft.clone();
            shaft.add_force(
                Station::Disc,
                &point,
                &(V3::new(-radial.y, radial.x, 0.0) * 40.0),
            );
            let predicted = shaft.predicted_velocity(Station::Disc, &point);
            let kinematic = shaft.kinematic_part(Station::Disc, &point);
            let turn = shaft.frame_turn(k, &r);
            shaft.step(next, h).unwrap();
            let mut probe = start;
            probe.joint_rate.copy_from_slice(&shaft.joint_rate);
            probe.theta_rate = shaft.theta_rate;
            probe.axial_rate = shaft.axial_rate;
            probe.lateral_rate = shaft.lateral_rate;
            probe.refresh_velocities();
            let actual = probe.point_motion(k, &probe.links[k].vel, &r);
            worst = worst.max((predicted - kinematic - actual).norm());
            worst_turn = worst_turn.max((predicted - turn - actual).norm());
            speed = speed.max(actual.norm());
        });
        println!(
            "work velocity: {worst:.3e} m/s ({worst_turn:.3e} with the frame's turn alone) at \
             {speed:.2} m/s"
        );
        assert!(worst < 2.5e-5 && worst_turn > 1e-4, "{worst} {worst_turn}");
    }
}
