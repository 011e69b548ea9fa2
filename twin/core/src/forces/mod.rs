//! Force elements: passive-force callbacks in the MuJoCo sense, one per file.
//!
//! An element reads the stations' kinematics and the time, adds wrenches at stations, and may carry
//! states of its own (sloshing modes will) whose rates it writes. Both dynamics call the same
//! elements through `ForceSet`, so a force is written once.

mod bearing;
mod bit_rock;
mod hammer;
mod motor_torque;
mod observation;
mod rub;
mod shaft_spring;
pub mod slip_friction;
mod slosh;
pub mod spin_friction;
mod torsion_spring;

pub use bearing::Bearing;
pub use bit_rock::{BitContact, BitRock};
pub use hammer::Hammer;
pub use motor_torque::MotorTorque;
pub use observation::Observation;
pub use rub::{contact_force, Rub, RubForce, RubPair};
pub use shaft_spring::ShaftSpring;
pub use slip_friction::{PointImpulse, SlipFriction, SlipOutcome};
pub use slosh::FluidSlosh;
pub use spin_friction::{FrictionOutcome, SpinFriction};
pub use torsion_spring::TorsionSpring;

use crate::model::{Drive, RigModel};
use crate::stations::{StationSet, WrenchSet};
use geometry::RigGeometry;

/// One force element.
pub trait ForceElement: Send + Sync {
    /// Short name (summaries, errors).
    fn name(&self) -> &'static str;

    /// Number of states the element integrates itself \[-\].
    fn state_len(&self) -> usize {
        0
    }

    /// Whether the states are second order: positions, then as many velocities, whose rates are
    /// the velocities and the accelerations. A fixed-step dynamics advances them by symplectic
    /// Euler (velocities first), others by explicit Euler.
    fn second_order(&self) -> bool {
        false
    }

    /// Writes the element's initial states at the stations' initial kinematics.
    fn init_state(&self, _stations: &StationSet, _state: &mut [f64]) {}

    /// Adds the element's wrenches at time `t` \[s\] to `wrenches`, the dry friction of its
    /// sliding contacts to `slips` (which the dynamics resolve: `slip_friction`), and writes its
    /// state rates.
    fn apply(
        &self,
        t: f64,
        stations: &StationSet,
        state: &[f64],
        wrenches: &mut WrenchSet,
        slips: &mut Vec<SlipFriction>,
        state_rate: &mut [f64],
    );

    /// Power the element dissipates at the stations' kinematics \[W\] (≥ 0: dampers, contact
    /// damping, viscous bit torque; the friction it offers in `slips` is the dynamics').
    fn dissipation(&self, _t: f64, _stations: &StationSet, _state: &[f64]) -> f64 {
        0.0
    }

    /// Energy stored in the element \[J\] (springs; zero for dissipative or driving elements).
    fn potential_energy(&self, _t: f64, _stations: &StationSet, _state: &[f64]) -> f64 {
        0.0
    }

    /// Dry friction on a station's spin that the dynamics resolve with an exact stick phase
    /// (`spin_friction::resolve`); not included in `apply`.
    fn spin_friction(&self, _t: f64, _stations: &StationSet) -> Option<SpinFriction> {
        None
    }

    /// The torque a torque-driven motor's element puts on the motor station about +z \[N m\]
    /// (`None` for every other element): the drive's power, every step.
    fn drive_torque(&self, _stations: &StationSet) -> Option<f64> {
        None
    }

    /// Adds what the element reports besides its loads (contact forces, the bit's contact, the
    /// motor's torque, sloshing modes) to `out`, for the signals.
    fn observe(&self, _t: f64, _stations: &StationSet, _state: &[f64], _out: &mut Observation) {}
}

/// The rig's force elements and the layout of their states in one vector.
pub struct ForceSet {
    elements: Vec<Box<dyn ForceElement>>,
    /// Start of each element's states in the concatenated state vector.
    offsets: Vec<usize>,
    state_len: usize,
}

impl ForceSet {
    /// A set of elements.
    pub fn new(elements: Vec<Box<dyn ForceElement>>) -> Self {
        let mut offsets = Vec::with_capacity(elements.len());
        let mut state_len = 0;
        for e in &elements {
            offsets.push(state_len);
            state_len += e.state_len();
        }
        ForceSet {
            elements,
            offsets,
            state_len,
        }
    }

    /// The elements of a rig model: the shaft's lateral/axial springs and dampers (eq 2–5), the
    /// torsional spring and damper (eq 2, 5), the rub of the disc on the casing and of the
    /// shaft on the rub screw (eq 6–11), the bit on the rock (eq 12, 15) unless its weight model is
    /// `none`, and the motor's torque (eq 13 or a characteristic) for a torque-driven drive.
    /// `step`: a fixed-step dynamics' step \[s\] (the rub's transport over it), `None` in
    /// continuous time.
    pub fn for_rig(
        model: &RigModel,
        geometry: &RigGeometry,
        drive: &Drive,
        step: Option<f64>,
    ) -> Self {
        let mut elements: Vec<Box<dyn ForceElement>> = vec![
            Box::new(ShaftSpring::new(model)),
            Box::new(TorsionSpring::new(model)),
            Box::new(Rub::new(model, geometry, RubPair::Casing).with_step(step)),
            Box::new(Rub::new(model, geometry, RubPair::RubScrew).with_step(step)),
        ];
        if let Some(bit) = BitRock::new(model, geometry) {
            elements.push(Box::new(bit));
        }
        if let Some(modes) = &model.slosh {
            elements.push(Box::new(FluidSlosh::new(modes)));
        }
        if let Some(h) = &model.params().hammer {
            elements.push(Box::new(Hammer::new(h)));
        }
        match drive.motor_law() {
            None | Some(crate::model::MotorLaw::Free) => {}
            Some(law) => elements.push(Box::new(MotorTorque::new(law))),
        }
        Self::new(elements)
    }

    /// The elements of the segmented shaft (`segmented/`), whose bending, torsion and axial
    /// springs belong to the multibody: the bottom bearing, the two rub pairs at their stations,
    /// the bit on the rock, and the motor's torque for a torque-driven drive; `step` \[s\] as for
    /// [`ForceSet::for_rig`].
    pub fn for_segmented(
        model: &RigModel,
        geometry: &RigGeometry,
        drive: &Drive,
        step: Option<f64>,
    ) -> Self {
        let mut elements: Vec<Box<dyn ForceElement>> = vec![
            Box::new(Bearing::new(model)),
            Box::new(Rub::new(model, geometry, RubPair::Casing).with_step(step)),
            Box::new(Rub::new(model, geometry, RubPair::RubScrew).with_step(step)),
        ];
        if let Some(bit) = BitRock::new(model, geometry) {
            elements.push(Box::new(bit));
        }
        if let Some(h) = &model.params().hammer {
            elements.push(Box::new(Hammer::new(h)));
        }
        match drive.motor_law() {
            None | Some(crate::model::MotorLaw::Free) => {}
            Some(law) => elements.push(Box::new(MotorTorque::new(law))),
        }
        Self::new(elements)
    }

    /// The spin friction an element offers (at most one: the bit's).
    pub fn spin_friction(&self, t: f64, stations: &StationSet) -> Option<SpinFriction> {
        self.elements
            .iter()
            .find_map(|e| e.spin_friction(t, stations))
    }

    /// What the elements report at the stations' kinematics, into `out` (cleared first).
    pub fn observe(&self, t: f64, stations: &StationSet, state: &[f64], out: &mut Observation) {
        out.clear();
        for (e, &o) in self.elements.iter().zip(&self.offsets) {
            e.observe(t, stations, &state[o..o + e.state_len()], out);
        }
    }

    /// The torque-driven motor's torque on the motor station \[N m\], if the set has one.
    pub fn drive_torque(&self, stations: &StationSet) -> Option<f64> {
        self.elements.iter().find_map(|e| e.drive_torque(stations))
    }

    /// Total number of element states.
    pub fn state_len(&self) -> usize {
        self.state_len
    }

    /// Names of the elements.
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.elements.iter().map(|e| e.name())
    }

    /// Initial element states at the stations' initial kinematics.
    pub fn init_state(&self, stations: &StationSet, state: &mut [f64]) {
        for (e, &o) in self.elements.iter().zip(&self.offsets) {
            e.init_state(stations, &mut state[o..o + e.state_len()]);
        }
    }

    /// Advances the element states by one fixed step `dt` \[s\] from their rates: symplectic Euler
    /// for second-order elements (velocities first, then positions with the new velocities), so
    /// that an oscillator's energy stays bounded; explicit Euler for the others.
    pub fn advance(&self, state: &mut [f64], rate: &[f64], dt: f64) {
        for (e, &o) in self.elements.iter().zip(&self.offsets) {
            let n = e.state_len();
            let (s, r) = (&mut state[o..o + n], &rate[o..o + n]);
            if e.second_order() {
                let half = n / 2;
                for i in half..n {
                    s[i] += dt * r[i];
                }
                for i in 0..half {
                    s[i] += dt * s[half + i];
                }
            } else {
                for (x, v) in s.iter_mut().zip(r) {
                    *x += dt * v;
                }
            }
        }
    }

    /// Clears `wrenches` and `slips` and sums every element's contribution: the wrenches, and
    /// the sliding contacts' dry friction that the dynamics resolve (`slip_friction`).
    pub fn apply(
        &self,
        t: f64,
        stations: &StationSet,
        state: &[f64],
        wrenches: &mut WrenchSet,
        slips: &mut Vec<SlipFriction>,
        state_rate: &mut [f64],
    ) {
        *wrenches = WrenchSet::default();
        slips.clear();
        for (e, &o) in self.elements.iter().zip(&self.offsets) {
            let n = e.state_len();
            e.apply(
                t,
                stations,
                &state[o..o + n],
                wrenches,
                slips,
                &mut state_rate[o..o + n],
            );
        }
    }

    /// Sum of the elements' dissipated powers \[W\].
    pub fn dissipation(&self, t: f64, stations: &StationSet, state: &[f64]) -> f64 {
        self.elements
            .iter()
            .zip(&self.offsets)
            .map(|(e, &o)| e.dissipation(t, stations, &state[o..o + e.state_len()]))
            .sum()
    }

    /// Sum of the elements' stored energies \[J\].
    pub fn potential_energy(&self, t: f64, stations: &StationSet, state: &[f64]) -> f64 {
        self.elements
            .iter()
            .zip(&self.offsets)
            .map(|(e, &o)| e.potential_energy(t, stations, &state[o..o + e.state_len()]))
            .sum()
    }
}
