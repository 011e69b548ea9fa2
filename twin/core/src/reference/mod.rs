//! The reference model: the paper's 5-DOF equations, derived again by Lagrange and integrated by
//! an adaptive Dormand–Prince 5(4) with dense output. Independent of rapier; it proves the
//! multibody right.
//!
//! Coordinates q = (X, Y, Z, θ, ψ), φ = θ + ψ, a = R(φ) e, a′ = da/dφ = (−a_y, a_x).
//! From T of eq 1 taken exactly in ψ, T = ½m|Ẋ|² + ½m_a(Ẋ² + Ẏ²) + ½Jφ̇² + ½J_M θ̇² +
//! m_u φ̇ (Ẋ a′_x + Ẏ a′_y), with m = M + m_u, the liquid's added mass m_a on X, Y (eq 40,
//! m_x = m + m_a) and J = J_D + m_u e², Lagrange's equations are M(q) q̈ = Q + h with
//!
//! ```text
//!        | m_x    0      0    −m_u a_y    −m_u a_y |          | m_u φ̇² a_x |
//!        | 0      m_x    0     m_u a_x     m_u a_x |          | m_u φ̇² a_y |
//! M(q) = | 0      0      m     0           0       |,   h =   | 0          |
//!        | ·      ·      0     J + J_M     J       |          | 0          |
//!        | ·      ·      0     J           J       |          | 0          |
//! ```
//!
//! (symmetric). Against the paper: (42) m_θψ = m_ψψ = J_D + m_u e² agrees; (44)–(45) m_θX, m_θY
//! agree to first order in ψ; (46)–(47) m_ψX, m_ψY use θ where φ belongs (they equal m_θX, m_θY);
//! (43) m_θθ carries m_u e²(1 + ψ²), an artefact of expanding a′ to first order in ψ before
//! squaring, exactly J_M + J; (48) agrees; (49) K_ψψ = K_T − m_u e² θ and (50) Q_θ = 2m_u e² ψψ̇θ
//! follow from that artefact and vanish in the exact form; (51)–(52) agree with h to first order
//! (they drop the ψ̇² part of φ̇²); the printed matrix (41) couples Z to θ, X and Y, which T does not.
//! Q holds the force elements' generalized forces and gravity −m g on Z.

use crate::dopri5::OdeSystem;
use crate::forces::{
    slip_friction, spin_friction, ForceSet, FrictionOutcome, SlipFriction, SlipOutcome,
};
use crate::model::{Drive, RigModel};
use crate::stations::{LumpedForces, LumpedShaft, LumpedState, Station, StationSet, WrenchSet};
use nalgebra::{Vector3, Vector5};

/// Number of mechanical states: (X, Y, Z, θ, ψ) and their rates.
pub const MECH_STATES: usize = 10;

/// The lumped equations of motion as an ODE system.
pub struct LumpedOde<'a> {
    rig: &'a RigModel,
    drive: Drive,
    shaft: LumpedShaft,
    forces: &'a ForceSet,
    stations: StationSet,
    wrenches: WrenchSet,
    slips: Vec<SlipFriction>,
    outcomes: Vec<SlipOutcome>,
    /// Loads from outside the rig, added to the elements' (`with_external`).
    external: Option<WrenchSet>,
}

impl<'a> LumpedOde<'a> {
    /// The system of a rig, its drive and its force elements.
    pub fn new(rig: &'a RigModel, drive: Drive, forces: &'a ForceSet) -> Self {
        LumpedOde {
            rig,
            drive,
            shaft: LumpedShaft::new(rig),
            forces,
            stations: StationSet::default(),
            wrenches: WrenchSet::default(),
            slips: Vec::new(),
            outcomes: Vec::new(),
            external: None,
        }
    }

    /// The same system with loads from outside the rig at the stations (each a force at the
    /// station's point and a torque), added to the elements' before the bit's friction is resolved.
    pub fn with_external(mut self, external: Option<WrenchSet>) -> Self {
        self.external = external;
        self
    }

    /// Unpacks the state vector at time t (a prescribed drive overrides θ and θ̇).
    pub fn lumped_state(&self, t: f64, y: &[f64]) -> LumpedState {
        Self::unpack(self.drive.motion(t), y)
    }

    /// Unpacks a state vector (a prescribed drive's `motion` overrides θ and θ̇).
    pub fn unpack_state(motion: Option<(f64, f64, f64)>, y: &[f64]) -> LumpedState {
        Self::unpack(motion, y)
    }

    fn unpack(motion: Option<(f64, f64, f64)>, y: &[f64]) -> LumpedState {
        let (theta, theta_rate) = match motion {
            Some((th, w, _)) => (th, w),
            None => (y[3], y[8]),
        };
        LumpedState {
            disc: Vector3::new(y[0], y[1], y[2]),
            disc_velocity: Vector3::new(y[5], y[6], y[7]),
            theta,
            theta_rate,
            phi: theta + y[4],
            phi_rate: theta_rate + y[9],
        }
    }

    /// Packs a lumped state (and the elements' states) into a state vector.
    pub fn pack(q: &LumpedState, element_state: &[f64], y: &mut [f64]) {
        y[..MECH_STATES].copy_from_slice(&[
            q.disc.x,
            q.disc.y,
            q.disc.z,
            q.theta,
            q.psi(),
            q.disc_velocity.x,
            q.disc_velocity.y,
            q.disc_velocity.z,
            q.theta_rate,
            q.psi_rate(),
        ]);
        y[MECH_STATES..].copy_from_slice(element_state);
    }

    /// The lumped state and the stations' kinematics at state y and time t.
    pub fn stations_at(&mut self, t: f64, y: &[f64]) -> (LumpedState, &StationSet) {
        let q = self.lumped_state(t, y);
        self.shaft.kinematics(&q, &mut self.stations);
        (q, &self.stations)
    }

    /// The drive.
    pub fn drive(&self) -> &Drive {
        &self.drive
    }

    /// The station map.
    pub fn shaft(&self) -> &LumpedShaft {
        &self.shaft
    }
}

impl OdeSystem for LumpedOde<'_> {
    fn dim(&self) -> usize {
        MECH_STATES + self.forces.state_len()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let motion = self.drive.motion(t);
        let q = Self::unpack(motion, y);
        self.shaft.kinematics(&q, &mut self.stations);
        let (mech_rate, element_rate) = dydt.split_at_mut(MECH_STATES);
        let step = LumpedStep {
            rig: self.rig,
            shaft: &self.shaft,
            forces: self.forces,
            motion,
            dt: None,
        };
        step.wrenches(
            t,
            &q,
            &self.stations,
            &y[MECH_STATES..],
            &mut self.wrenches,
            &mut self.slips,
            &mut self.outcomes,
            self.external.as_ref(),
            element_rate,
        );
        let acc = accelerations(
            self.rig,
            &q,
            &self.shaft.generalized_forces(&self.wrenches),
            motion,
        );
        mech_rate[0] = y[5];
        mech_rate[1] = y[6];
        mech_rate[2] = y[7];
        mech_rate[3] = q.theta_rate;
        mech_rate[4] = y[9];
        mech_rate[5] = acc.linear.x;
        mech_rate[6] = acc.linear.y;
        mech_rate[7] = acc.linear.z;
        mech_rate[8] = acc.theta;
        mech_rate[9] = acc.psi;
    }
}

/// Accelerations of the lumped coordinates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LumpedAcceleration {
    /// (Ẍ, Ÿ, Z̈) [m/s²].
    pub linear: Vector3<f64>,
    /// θ̈ [rad/s²].
    pub theta: f64,
    /// ψ̈ [rad/s²].
    pub psi: f64,
}

impl LumpedAcceleration {
    /// The spin acceleration of a station: θ̈ at the motor, φ̈ = θ̈ + ψ̈ elsewhere [rad/s²].
    pub fn spin(&self, station: Station) -> f64 {
        match station {
            Station::Motor => self.theta,
            _ => self.theta + self.psi,
        }
    }
}

/// Solves M(q) q̈ = Q + h for q̈, with Q the elements' generalized forces `g` plus gravity −m g
/// on Z; a prescribed drive's `motion` fixes θ̈.
pub fn accelerations(
    rig: &RigModel,
    q: &LumpedState,
    g: &LumpedForces,
    motion: Option<(f64, f64, f64)>,
) -> LumpedAcceleration {
    let m = rig.moving_mass;
    // X and Y also carry the liquid's added mass (eq 40).
    let mx = rig.lateral_mass();
    let j = rig.spin_inertia;
    let j_m = rig.motor_inertia();
    let m_u = rig.imbalance_mass();
    let (a, _) = rig.imbalance_arm(q.phi);
    let centrifugal = m_u * q.phi_rate * q.phi_rate;
    // Generalized forces in (X, Y, Z, θ, ψ): Q_θ = Q_θ|φ + Q_φ, Q_ψ = Q_φ; plus h.
    let rhs = Vector5::new(
        g.disc_force.x + centrifugal * a[0],
        g.disc_force.y + centrifugal * a[1],
        g.disc_force.z - m * rig.gravity(),
        g.motor_torque + g.disc_torque,
        g.disc_torque,
    );
    // M has the bordered form [diag(m_x, m_x, m), B; Bᵀ, A] with B's columns (b, b) for θ and ψ,
    // b = m_u a′ = (−m_u a_y, m_u a_x, 0): eliminate the translations (Schur complement
    // S = A − bᵀb/m_x) and back-substitute. Exact, and no factorisation per call.
    let b = [-m_u * a[1], m_u * a[0]];
    let bb_m = (b[0] * b[0] + b[1] * b[1]) / mx;
    let b_r_m = (b[0] * rhs[0] + b[1] * rhs[1]) / mx;
    let (theta_acc, psi_acc) = match motion {
        // θ prescribed: θ̈ = α is known; one equation (the ψ row) remains.
        Some((_, _, alpha)) => {
            let s_psi = j - bb_m;
            let psi_acc = (rhs[4] - j * alpha - b_r_m + bb_m * alpha) / s_psi;
            (alpha, psi_acc)
        }
        None => {
            // S = [[J + J_M − bb/m, J − bb/m], [J − bb/m, J − bb/m]], det = J_M (J − bb/m).
            let (s11, s12) = (j + j_m - bb_m, j - bb_m);
            let (r_theta, r_psi) = (rhs[3] - b_r_m, rhs[4] - b_r_m);
            let det = s11 * s12 - s12 * s12;
            let theta_acc = (s12 * r_theta - s12 * r_psi) / det;
            let psi_acc = (s11 * r_psi - s12 * r_theta) / det;
            (theta_acc, psi_acc)
        }
    };
    let phi_acc = theta_acc + psi_acc;
    LumpedAcceleration {
        linear: Vector3::new(
            (rhs[0] - b[0] * phi_acc) / mx,
            (rhs[1] - b[1] * phi_acc) / mx,
            rhs[2] / m,
        ),
        theta: theta_acc,
        psi: psi_acc,
    }
}

/// One evaluation of the lumped rig's forces, shared by both dynamics: the elements' wrenches
/// with the spin friction resolved against the lumped inertia (exact stick, `spin_friction`).
/// The multibody is the same lumped system, so its friction is resolved with these equations
/// too; `dt` is its fixed step (`None`: continuous time, the reference model).
pub struct LumpedStep<'a> {
    /// The rig.
    pub rig: &'a RigModel,
    /// The station map.
    pub shaft: &'a LumpedShaft,
    /// The force elements.
    pub forces: &'a ForceSet,
    /// A prescribed drive's (θ, θ̇, θ̈) now.
    pub motion: Option<(f64, f64, f64)>,
    /// The fixed step \[s\], or `None`.
    pub dt: Option<f64>,
}

impl LumpedStep<'_> {
    /// Fills `wrenches` (and the elements' state rates) at time t, and `slips` with the sliding
    /// contacts' friction; clears `outcomes`. In continuous time (`dt` = `None`) that friction is
    /// the law at the present slip: it goes into `wrenches` and `outcomes`. A fixed-step dynamics
    /// resolves it at velocity level (`slip_friction::resolve_all` into `outcomes`) before
    /// `resolve_spin`.
    #[allow(clippy::too_many_arguments)]
    pub fn loads(
        &self,
        t: f64,
        stations: &StationSet,
        element_state: &[f64],
        wrenches: &mut WrenchSet,
        slips: &mut Vec<SlipFriction>,
        outcomes: &mut Vec<SlipOutcome>,
        element_rate: &mut [f64],
    ) {
        self.forces
            .apply(t, stations, element_state, wrenches, slips, element_rate);
        outcomes.clear();
        if self.dt.is_none() {
            for c in slips.iter() {
                let o = slip_friction::resolve(c, None);
                let station = c.station as usize;
                wrenches[station].add_force_at(&stations[station].position, &c.point, &o.force);
                outcomes.push(o);
            }
        }
    }

    /// Resolves the spin friction an element offers (the bit's) against the lumped inertia for
    /// the wrenches so far and adds it to them; returns it.
    pub fn resolve_spin(
        &self,
        t: f64,
        q: &LumpedState,
        stations: &StationSet,
        wrenches: &mut WrenchSet,
    ) -> Option<FrictionOutcome> {
        let friction = self.forces.spin_friction(t, stations)?;
        let station = friction.station as usize;
        let free = accelerations(
            self.rig,
            q,
            &self.shaft.generalized_forces(wrenches),
            self.motion,
        );
        let mut unit = *wrenches;
        unit[station].torque.z += 1.0;
        let pushed = accelerations(
            self.rig,
            q,
            &self.shaft.generalized_forces(&unit),
            self.motion,
        );
        let free_acc = free.spin(friction.station);
        let outcome = spin_friction::resolve(
            &friction,
            stations[station].spin_rate,
            free_acc,
            pushed.spin(friction.station) - free_acc,
            self.dt,
        );
        wrenches[station].torque.z += outcome.torque;
        Some(outcome)
    }

    /// Continuous time: `loads`, the `external` loads added, then `resolve_spin`; returns the
    /// resolved spin friction, if an element offers one.
    #[allow(clippy::too_many_arguments)]
    pub fn wrenches(
        &self,
        t: f64,
        q: &LumpedState,
        stations: &StationSet,
        element_state: &[f64],
        wrenches: &mut WrenchSet,
        slips: &mut Vec<SlipFriction>,
        outcomes: &mut Vec<SlipOutcome>,
        external: Option<&WrenchSet>,
        element_rate: &mut [f64],
    ) -> Option<FrictionOutcome> {
        self.loads(
            t,
            stations,
            element_state,
            wrenches,
            slips,
            outcomes,
            element_rate,
        );
        if let Some(external) = external {
            crate::stations::add_wrenches(wrenches, external);
        }
        self.resolve_spin(t, q, stations, wrenches)
    }
}
