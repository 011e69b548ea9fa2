//! Rub: the penalty contact of the disc with the casing bore and of the shaft with the rub screw
//! (eq 6–11), with Coulomb friction against the sliding velocity at the contact point.
//!
//! Normal force F_N = K_s·p + clamp(c·v_n, −K_s·p, K_s·p), p = δ_ax − gap the penetration
//! (eq 6, 9, 10: contact when Δ > δ − δ_ax), v_n the approach speed along the normal (contact
//! damping c, zero in the paper's model; capped by the elastic force so that F_N is continuous at
//! onset and never pulls). Friction opposes the sliding velocity v of the body's material point at the
//! contact point (the disc's surface speed from spin plus its whirl and axial motion), smoothed as
//! μF_N v/√(|v|² + v_s²) with v_s the `slip_velocity` scale: it never does positive work. The
//! element applies the normal force and offers the friction as a [`SlipFriction`], which the
//! dynamics resolve (`slip_friction`: at velocity level in a fixed step, the law at the present
//! slip in continuous time). The
//! force acts at the contact point; its moment about the station gives the friction torque on the
//! spin (the physical form of eq 14, R × μF_N). A ring prestressed all around (δ_ax > δ, eq 11's
//! third case) also presses the far side of the rim (`Rub::evaluate_far`): the two contacts give the
//! restoring force −2K_s Δ near the centre, where eq 9 as printed is singular.
//!
//! A tilted disc (the segmented shaft) touches the bore along its face: `line_contact_force`
//! spreads K_s over the face line between the rims' farthest points and puts on each rim the
//! gradient of the stored energy, so that the contact stays conservative as it passes from one rim
//! to the other. A fixed step also needs the contact's transport, the slip's change over the step
//! as the contact point runs over the surfaces (`SlipFriction::transport`).

use super::slip_friction::{law_force, SlipFriction};
use super::{ForceElement, Observation};
use crate::model::RigModel;
use crate::params::ContactParams;
use crate::stations::{Station, StationKinematics, StationSet, WrenchSet};
use geometry::{BodyState, Contact, RigGeometry};
use nalgebra::Vector3;
use parry3d_f64::math::Vector as GVector;

/// Margin of the quick separation test \[m\]: far below any clearance, far above rounding.
const APART_MARGIN: f64 = 1.0e-9;

/// The least cosine between a line contact's rim normals for one face contact (60°) \[-\].
const ONE_SIDE: f64 = 0.5;

/// The contact's turn per step \[rad\] up to which a fixed step's friction takes its whole
/// transport, and from which none (linear between): a rolling whirl resolved by 60 steps or more
/// per turn of its contact (the bench's heavy rub at 1.25e-5 s turns 0.05 rad a step) against one
/// the step does not resolve.
const TRANSPORT_TURN: [f64; 2] = [0.1, 0.2];

/// Which pair a rub element handles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RubPair {
    /// The disc against the casing bore.
    Casing,
    /// The shaft at the rub screw's station against the screw tip.
    RubScrew,
}

impl RubPair {
    /// The station the pair acts at.
    pub fn station(self) -> Station {
        match self {
            RubPair::Casing => Station::Disc,
            RubPair::RubScrew => Station::RubScrew,
        }
    }

    /// Lower-case name (entity paths, summaries).
    pub fn name(self) -> &'static str {
        match self {
            RubPair::Casing => "casing",
            RubPair::RubScrew => "rub_screw",
        }
    }
}

/// One contact's normal force and kinematics, in the world frame. Its friction is resolved by
/// the dynamics (`RubForce::slip_friction`, `slip_friction::resolve`), not part of it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RubForce {
    /// Signed gap \[m\].
    pub gap: f64,
    /// Penetration p = δ_ax − gap, zero when apart \[m\].
    pub penetration: f64,
    /// F_N ≥ 0 \[N\].
    pub normal_force: f64,
    /// The normal force on the moving body \[N\]: −F_N n at a point contact; a tilted disc's
    /// line contact puts its share on each rim, along each rim's normal (`RimLoads`), and this
    /// is their sum.
    pub normal_load: Vector3<f64>,
    /// Contact point \[m\].
    pub point: Vector3<f64>,
    /// Sliding velocity at the contact point [m/s].
    pub slip: Vector3<f64>,
    /// Contact normal, unit, from the moving body towards the obstacle \[-\].
    pub normal: Vector3<f64>,
    /// Power the contact's normal damping dissipates \[W\] (≥ 0): the part of F_N above the
    /// elastic one times the approach speed v·n.
    pub damping_power: f64,
    /// Elastic energy stored in the contact \[J\].
    pub stored: f64,
}

/// A tilted disc's contact along its face line: the normal force (elastic and damping) on each
/// rim's farthest point, bottom then top, world frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RimLoads {
    /// The rims' farthest points \[m\].
    pub points: [Vector3<f64>; 2],
    /// The normal force on the moving body at each \[N\].
    pub forces: [Vector3<f64>; 2],
}

impl RubForce {
    /// Whether the bodies touch.
    pub fn in_contact(&self) -> bool {
        self.normal_force > 0.0
    }

    /// The law's friction at the present slip, on the moving body \[N\] (what continuous time
    /// applies; zero apart or frictionless): −μF_N ∇ψ(slip) (`slip_friction::law_force`).
    pub fn law_friction(&self, law: &ContactParams) -> Vector3<f64> {
        if self.in_contact() && law.friction > 0.0 {
            law_force(
                law.friction * self.normal_force,
                law.slip_velocity,
                law.friction_model,
                &self.normal,
                &self.slip,
            )
        } else {
            Vector3::zeros()
        }
    }

    /// The contact's friction as the dynamics resolve it (`None` when apart or frictionless),
    /// for the body at `station` under the law `law`; `transport` is the slip's rate of change
    /// over the coming step as the contact point moves over the surfaces \[m/s\]
    /// (`SlipFriction::transport`).
    pub fn slip_friction(
        &self,
        pair: RubPair,
        station: Station,
        law: &ContactParams,
        transport: Vector3<f64>,
    ) -> Option<SlipFriction> {
        (self.in_contact() && law.friction > 0.0).then_some(SlipFriction {
            pair,
            station,
            point: self.point,
            normal: self.normal,
            limit: law.friction * self.normal_force,
            slip_velocity: law.slip_velocity,
            model: law.friction_model,
            slip: self.slip,
            transport,
        })
    }
}

fn to_na(v: GVector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

fn to_glam(v: &Vector3<f64>) -> GVector {
    GVector::new(v.x, v.y, v.z)
}

/// The contact law of eq 6–11 on a contact's geometry. `preload` is δ_ax \[m\].
pub fn contact_force(law: &ContactParams, preload: f64, c: &Contact) -> RubForce {
    let n = to_na(c.normal);
    let v = to_na(c.relative_velocity);
    let point = to_na(c.point);
    let penetration = (preload - c.gap).max(0.0);
    let approach = v.dot(&n);
    // The damping force is capped by the elastic one: the normal force then starts from zero at
    // onset (continuous), never pulls (F_N ≥ 0), and the damper only dissipates.
    let normal_force = if penetration > 0.0 {
        let elastic = law.stiffness * penetration;
        elastic + (law.damping * approach).clamp(-elastic, elastic)
    } else {
        0.0
    };
    let elastic = law.stiffness * penetration;
    RubForce {
        gap: c.gap,
        penetration,
        normal_force,
        normal_load: -n * normal_force,
        point,
        slip: v - n * approach,
        normal: n,
        damping_power: if normal_force > 0.0 {
            (normal_force - elastic) * approach
        } else {
            0.0
        },
        stored: 0.5 * elastic * penetration,
    }
}

/// The share of a line contact's elastic force on each end, and its stored energy, for the
/// penetrations `p` = (p₀, p₁) at the ends of a face line with the penetration linear between
/// them: with σ ∈ [0, 1] along the line and p(σ) = p₀(1 − σ) + p₁σ,
/// (∫max(p, 0)(1 − σ) dσ, ∫max(p, 0)σ dσ, ½∫max(p, 0)² dσ) \[m, m, m²\]. Times K_s they are the
/// normal forces on the ends and the energy of a stiffness K_s spread evenly along the line:
/// the forces are the energy's gradient in (p₀, p₁), which is continuous as the contact shortens
/// and as it passes from one end to the other.
pub fn line_shares(p: [f64; 2]) -> ([f64; 2], f64) {
    let [a, b] = p;
    match (a > 0.0, b > 0.0) {
        (true, true) => (
            [a / 3.0 + b / 6.0, a / 6.0 + b / 3.0],
            (a * a + a * b + b * b) / 6.0,
        ),
        (false, false) => ([0.0; 2], 0.0),
        _ => {
            // In contact over the length f from the deeper end d, p = d(1 − x/f).
            let (d, other) = if a > 0.0 { (a, b) } else { (b, a) };
            let f = d / (d - other);
            let near = d * f * (0.5 - f / 6.0);
            let far = d * f * f / 6.0;
            let stored = d * d * f / 6.0;
            if a > 0.0 {
                ([near, far], stored)
            } else {
                ([far, near], stored)
            }
        }
    }
}

/// The contact law of eq 6–11 spread along a tilted disc's face line, between its rims'
/// farthest points `rims` (bottom, top) on `body`: the stiffness K_s spread evenly along the
/// line (an untilted disc's law, K_s p, when both rims penetrate equally), the damping on the
/// approach at the centre of pressure, split like the elastic force, and the friction at that
/// centre. The normal forces on the rims are the stored energy's gradient: no energy comes from
/// the contact passing from one rim to the other (a single point at the deeper rim would jump
/// there), nor from the rims reaching out on different sides (a disc tilted across its
/// clearance, where the friction goes to the rim that carries more). `preload` is δ_ax \[m\].
pub fn line_contact_force(
    law: &ContactParams,
    preload: f64,
    rims: &[Contact; 2],
    body: &BodyState,
) -> (RubForce, RimLoads) {
    let p = rims.map(|c| preload - c.gap);
    let (shares, stored) = line_shares(p);
    let (points, normals) = (rims.map(|c| to_na(c.point)), rims.map(|c| to_na(c.normal)));
    let gap = rims[0].gap.min(rims[1].gap);
    let elastic = law.stiffness * (shares[0] + shares[1]);
    if elastic <= 0.0 {
        let deeper = usize::from(p[1] > p[0]);
        let v = to_na(rims[deeper].relative_velocity);
        let n = normals[deeper];
        let apart = RubForce {
            gap,
            point: points[deeper],
            normal: n,
            slip: v - n * v.dot(&n),
            ..RubForce::default()
        };
        return (
            apart,
            RimLoads {
                points,
                forces: [Vector3::zeros(); 2],
            },
        );
    }
    // The friction acts at the centre of pressure on the face line; with the rims reaching out
    // on sides apart (a disc tilted across its clearance) at the rim that carries more.
    let sigma = shares[1] / (shares[0] + shares[1]);
    let (point, n) = if normals[0].dot(&normals[1]) >= ONE_SIDE {
        let n = (normals[0] * (1.0 - sigma) + normals[1] * sigma)
            .try_normalize(1e-12)
            .unwrap_or(normals[0]);
        (points[0] + (points[1] - points[0]) * sigma, n)
    } else {
        let i = usize::from(sigma > 0.5);
        (points[i], normals[i])
    };
    let v = to_na(body.velocity_at(to_glam(&point)));
    let approach = v.dot(&n);
    let normal_force = elastic + (law.damping * approach).clamp(-elastic, elastic);
    let scale = normal_force / elastic;
    let forces = [0, 1].map(|i| -normals[i] * (law.stiffness * shares[i] * scale));
    let f = RubForce {
        gap,
        penetration: p[0].max(p[1]).max(0.0),
        normal_force,
        normal_load: forces[0] + forces[1],
        point,
        slip: v - n * approach,
        normal: n,
        damping_power: (normal_force - elastic) * approach,
        stored: law.stiffness * stored,
    };
    (f, RimLoads { points, forces })
}

/// The rub of one pair as a force element.
pub struct Rub {
    pair: RubPair,
    geometry: RigGeometry,
    law: ContactParams,
    preload: f64,
    /// Reference point of the quick separation test in the x–y plane: the bore axis (casing) or
    /// the screw tip's centre (rub screw) \[m\].
    centre: [f64; 2],
    /// A fixed-step dynamics' step, over which the friction's transport is taken \[s\]; `None`
    /// in continuous time.
    step: Option<f64>,
    /// Horizontal distance of the station from `centre` at which contact becomes possible, less
    /// (casing) or more (rub screw) the margin \[m\].
    touch: f64,
}

impl Rub {
    /// The rub element of a pair of a rig.
    pub fn new(model: &RigModel, geometry: &RigGeometry, pair: RubPair) -> Self {
        let p = model.params();
        let (law, preload) = match pair {
            RubPair::Casing => (p.casing.contact.clone(), p.casing.preload),
            RubPair::RubScrew => (p.rub_screw.contact.clone(), p.rub_screw.preload),
        };
        let d = &geometry.dims;
        let (centre, touch) = match pair {
            RubPair::Casing => (
                [0.0, 0.0],
                geometry.casing_bore_radius - preload - d.disc_radius - APART_MARGIN,
            ),
            RubPair::RubScrew => {
                let tip = geometry.rub_screw_tip_in_world();
                (
                    [tip.x, tip.y],
                    d.shaft_radius + geometry::RUB_SCREW_TIP_RADIUS + preload + APART_MARGIN,
                )
            }
        };
        Rub {
            pair,
            geometry: geometry.clone(),
            law,
            preload,
            centre,
            touch,
            step: None,
        }
    }

    /// The element for a fixed-step dynamics of step `step` \[s\] (`Some`): its friction comes
    /// with the contact's transport over the step (`SlipFriction::transport`).
    pub fn with_step(self, step: Option<f64>) -> Self {
        Rub { step, ..self }
    }

    /// The pair.
    pub fn pair(&self) -> RubPair {
        self.pair
    }

    /// The station's body: upright, or tilted onto the section's axis when it is tilted (the
    /// segmented shaft), with the section's whole angular velocity (its spin about that axis and
    /// its tilting rate: the rim of a rocking disc slides axially at the tilting rate times its
    /// radius). Both pairs' shapes (the disc, the shaft's section) are round about the body's
    /// axis, so its orientation leaves out the spin angle: the contact is the same at any.
    fn body(k: &StationKinematics) -> BodyState {
        let upright = BodyState {
            position: to_glam(&k.position),
            rotation: parry3d_f64::math::Rotation::IDENTITY,
            velocity: to_glam(&k.velocity),
            angular_velocity: GVector::new(0.0, 0.0, k.spin_rate),
        };
        if !k.is_tilted() {
            return upright;
        }
        let axis = to_glam(&k.axis());
        BodyState {
            rotation: parry3d_f64::math::Rotation::from_rotation_arc(GVector::Z, axis),
            angular_velocity: to_glam(&k.angular_velocity()),
            ..upright
        }
    }

    /// The gap when the pair surely cannot touch, from the station's horizontal offset alone
    /// (exact for an upright section); `None` when they may touch, and for a tilted section
    /// (which the full query handles).
    fn gap_if_apart(&self, k: &StationKinematics) -> Option<f64> {
        if k.is_tilted() {
            return None;
        }
        // Contact needs the (untilted) reach past `touch` from the reference point `centre`.
        let (dx, dy) = (k.position.x - self.centre[0], k.position.y - self.centre[1]);
        let r2 = dx * dx + dy * dy;
        let apart = match self.pair {
            // A prestressed ring (touch ≤ 0) touches at every offset.
            RubPair::Casing => self.touch > 0.0 && r2 < self.touch * self.touch,
            RubPair::RubScrew => r2 > self.touch * self.touch,
        };
        if !apart {
            return None;
        }
        let r = r2.sqrt();
        Some(match self.pair {
            RubPair::Casing => self.touch - r + self.preload + APART_MARGIN,
            RubPair::RubScrew => r - self.touch + self.preload + APART_MARGIN,
        })
    }

    /// The far-side contact of a ring prestressed all around (preload above the clearance): the
    /// rim opposite the near contact still presses the bore while the offset is below the
    /// interference δ_ax − δ, so that the net radial force is −2K_s Δ there (no singularity at the
    /// centre, unlike eq 9 as printed) and −K_s (Δ + δ_ax − δ) beyond. `None` otherwise.
    pub fn evaluate_far(&self, stations: &StationSet) -> Option<RubForce> {
        if self.pair != RubPair::Casing || self.preload <= self.geometry.dims.casing_clearance {
            return None;
        }
        let k = &stations[self.pair.station() as usize];
        let c = self.geometry.casing_far_contact(&Self::body(k))?;
        let f = contact_force(&self.law, self.preload, &c);
        f.in_contact().then_some(f)
    }

    /// How the slip at the (near or far) contact of `normal` changes over a step `h` \[s\] as the
    /// contact point moves over the surfaces \[m/s\]: the slip at the contact of the body moved
    /// along its velocities for h, the velocities held, less `slip` (the slip now). A rolling
    /// disc's contact runs round its rim and the bore: the material point in contact after the
    /// step is another one, with another slip. Weighted down to zero for a contact turning more
    /// per step than the step resolves (`TRANSPORT_TURN`).
    fn transport(
        &self,
        k: &StationKinematics,
        far: bool,
        h: f64,
        (normal, slip): (&Vector3<f64>, &Vector3<f64>),
    ) -> Vector3<f64> {
        let moved = k.advanced(h);
        let body = Self::body(&moved);
        let moved = if far {
            self.geometry
                .casing_far_contact(&body)
                .map(|c| contact_force(&self.law, self.preload, &c))
        } else {
            self.query(&body, moved.is_tilted(), None)
        }
        .map(|f| (f.normal, f.slip));
        moved.map_or_else(Vector3::zeros, |(moved_normal, m)| {
            // Only a turn the step resolves: the contact's slip after a turn of more than
            // TRANSPORT_TURN[1] per step is no first-order prediction of it.
            let turn = normal.angle(&moved_normal);
            let [full, none] = TRANSPORT_TURN;
            let weight = ((none - turn) / (none - full)).clamp(0.0, 1.0);
            (m - slip) * weight
        })
    }

    /// The contact's forces for the stations' kinematics (zero force when apart or out of reach).
    pub fn evaluate(&self, stations: &StationSet) -> RubForce {
        self.contact(stations, None)
    }

    /// [`Rub::evaluate`]; a tilted disc's line contact also says in `loads` where it puts its
    /// normal force (left as it is otherwise).
    #[inline(always)]
    fn contact(&self, stations: &StationSet, loads: Option<&mut Option<RimLoads>>) -> RubForce {
        let k = &stations[self.pair.station() as usize];
        if let Some(gap) = self.gap_if_apart(k) {
            return RubForce {
                gap,
                ..RubForce::default()
            };
        }
        self.reachable(k, loads)
    }

    /// [`Rub::contact`] once the quick test could not rule the contact out: apart from it (not
    /// inlined) the quick test stays a few instructions.
    #[inline(never)]
    fn reachable(&self, k: &StationKinematics, loads: Option<&mut Option<RimLoads>>) -> RubForce {
        let body = Self::body(k);
        self.query(&body, k.is_tilted(), loads).unwrap_or(RubForce {
            gap: f64::INFINITY,
            ..RubForce::default()
        })
    }

    /// The near contact of the pair's body `body` (`tilted`: a tilted section, whose casing
    /// contact is a face line, which also says in `loads` where it puts its normal force);
    /// `None` out of reach.
    fn query(
        &self,
        body: &BodyState,
        tilted: bool,
        loads: Option<&mut Option<RimLoads>>,
    ) -> Option<RubForce> {
        if self.pair == RubPair::Casing && tilted {
            if let Some(rims) = self.geometry.casing_rim_contacts(body) {
                let (f, rim_loads) = line_contact_force(&self.law, self.preload, &rims, body);
                if let Some(out) = loads {
                    *out = Some(rim_loads);
                }
                return Some(f);
            }
        }
        let contact = match self.pair {
            RubPair::Casing => self.geometry.casing_contact(body),
            RubPair::RubScrew => self.geometry.rub_screw_contact(body),
        };
        contact.map(|c| contact_force(&self.law, self.preload, &c))
    }
}

impl ForceElement for Rub {
    fn name(&self) -> &'static str {
        match self.pair {
            RubPair::Casing => "rub_casing",
            RubPair::RubScrew => "rub_screw",
        }
    }

    fn apply(
        &self,
        _t: f64,
        stations: &StationSet,
        _: &[f64],
        wrenches: &mut WrenchSet,
        slips: &mut Vec<SlipFriction>,
        _: &mut [f64],
    ) {
        let station = self.pair.station();
        let k = &stations[station as usize];
        let position = k.position;
        let mut rims = None;
        let near = self.contact(stations, Some(&mut rims));
        let far = self.evaluate_far(stations);
        for (f, is_far) in [(Some(near), false), (far, true)] {
            let Some(f) = f.filter(RubForce::in_contact) else {
                continue;
            };
            // The normal force here; the friction through the dynamics (`slip_friction`).
            let w = &mut wrenches[station as usize];
            match rims.filter(|_| !is_far) {
                Some(r) => {
                    for (point, force) in r.points.iter().zip(&r.forces) {
                        w.add_force_at(&position, point, force);
                    }
                }
                None => w.add_force_at(&position, &f.point, &(-f.normal * f.normal_force)),
            }
            if self.law.friction > 0.0 {
                let transport = self.step.map_or_else(Vector3::zeros, |h| {
                    self.transport(k, is_far, h, (&f.normal, &f.slip))
                });
                slips.extend(f.slip_friction(self.pair, station, &self.law, transport));
            }
        }
    }

    fn dissipation(&self, _t: f64, stations: &StationSet, _: &[f64]) -> f64 {
        if self.law.damping == 0.0 {
            return 0.0;
        }
        std::iter::once(self.evaluate(stations))
            .chain(self.evaluate_far(stations))
            .map(|f| f.damping_power)
            .sum()
    }

    fn potential_energy(&self, _t: f64, stations: &StationSet, _: &[f64]) -> f64 {
        std::iter::once(self.evaluate(stations))
            .chain(self.evaluate_far(stations))
            .map(|f| f.stored)
            .sum()
    }

    /// The pair's contact for the recording: the near contact, with the far one's normal force
    /// added when a prestressed ring touches on both sides.
    fn observe(&self, _t: f64, stations: &StationSet, _: &[f64], out: &mut Observation) {
        let mut f = self.evaluate(stations);
        if let Some(far) = self.evaluate_far(stations) {
            f.normal_force += far.normal_force;
            f.normal_load += far.normal_load;
        }
        out.rubs.push((self.pair, f));
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
    use super::*;
    use crate::model::RunSpec;
    use crate::{ModelKind, Scenario};

    /// The segmented bench in a 0.1 mm clearance, and its casing pair.
    fn segmented_bench_casing() -> (RunSpec, Rub) {
        let text = "preset = \"bench\"\n[casing]\nclearance = 1e-4\n\
                    [simulation]\nmodel = \"segmented\"\ndt = 1.25e-5\n";
        let scenario = Scenario::from_toml(text, "test", "test").unwrap();
        let spec = RunSpec::new(&scenario, Some(ModelKind::Segmented)).unwrap();
        let rub = Rub::new(spec.rig(), spec.geometry(), RubPair::Casing);
        (spec, rub)
    }

    /// A tilted disc rocking at ω_t = (0, w, 0) while it spins at Ω, pressed into the casing at
    /// its corner: the rim slides with the spin's R Ω circumferentially and −w R axially (ω × r,
    /// r ≈ R x̂ from the axis), the friction opposes that slip (measured within 0.5 % of both).
    /// Without the tilting rate in the station's angular velocity the axial slip was zero.
    #[test]
    fn a_rocking_disc_slides_axially_at_its_rim() {
        let (spec, rub) = segmented_bench_casing();
        let p = spec.rig().params();
        let (radius, spin, rock) = (p.disc.radius, 160.0, 200.0);
        let tilt = 0.01f64;
        let mut stations = StationSet::default();
        stations[Station::Disc as usize] = StationKinematics {
            position: Vector3::new(2.0e-4, 0.0, p.disc.height),
            velocity: Vector3::zeros(),
            angle: 0.0,
            spin_rate: spin,
            tilt: [tilt.sin(), 0.0],
            tilt_rate: [0.0, rock],
        };
        let f = rub.evaluate(&stations);
        assert!(f.in_contact(), "gap {}", f.gap);
        let (along, axial) = (f.slip.y, f.slip.z);
        println!("slip circumferential {along:.5} m/s, axial {axial:.5} m/s");
        assert!((along / (spin * radius) - 1.0).abs() < 0.02, "{along}");
        assert!((axial / (-rock * radius) - 1.0).abs() < 0.02, "{axial}");
        assert!(f.law_friction(&p.casing.contact).dot(&f.slip) < 0.0);
    }

    /// The line contact's shares and energy against a fine midpoint quadrature of
    /// ∫max(p, 0)(1 − σ), ∫max(p, 0)σ and ½∫max(p, 0)² (both ends in, one end in, neither): the
    /// closed forms agree to the rule's own error (measured 2.1e-10 of the deeper end's p, at
    /// 20 000 points); and the shares are the energy's gradient (central differences, measured
    /// 2.3e-10).
    #[test]
    fn the_line_shares_are_the_integrals_and_the_energy_gradient() {
        let quad = |p: [f64; 2]| {
            let n = 20_000;
            let (mut a, mut b, mut e) = (0.0, 0.0, 0.0);
            for i in 0..n {
                let s = (i as f64 + 0.5) / n as f64;
                let v = (p[0] * (1.0 - s) + p[1] * s).max(0.0);
                a += v * (1.0 - s) / n as f64;
                b += v * s / n as f64;
                e += 0.5 * v * v / n as f64;
            }
            ([a, b], e)
        };
        for p in [
            [2e-3, 1e-3],
            [1e-3, 2.5e-3],
            [1.5e-3, -0.5e-3],
            [-2e-3, 0.7e-3],
            [-1e-3, -2e-3],
        ] {
            let (shares, stored) = line_shares(p);
            let (q, qe) = quad(p);
            let scale = p[0].abs().max(p[1].abs());
            let mut worst = [0.0f64; 2];
            for i in 0..2 {
                worst[0] = worst[0].max((shares[i] - q[i]).abs() / scale);
            }
            worst[0] = worst[0].max((stored - qe).abs() / (scale * scale));
            let h = 1e-7;
            for i in 0..2 {
                let (mut up, mut down) = (p, p);
                up[i] += h;
                down[i] -= h;
                let grad = (line_shares(up).1 - line_shares(down).1) / (2.0 * h);
                worst[1] = worst[1].max((grad - shares[i]).abs() / scale);
            }
            println!(
                "{p:?}: against the quadrature {:.1e}, the gradient {:.1e}",
                worst[0], worst[1]
            );
            assert!(worst[0] < 2e-9 && worst[1] < 2e-9, "{p:?}: {worst:?}");
        }
        // Both ends equally deep: the point law's K_s p and ½K_s p².
        let (shares, stored) = line_shares([1e-3, 1e-3]);
        assert!((shares[0] + shares[1] - 1e-3).abs() < 1e-18);
        assert!((stored - 0.5e-6).abs() < 1e-20);
    }

    /// The segmented bench's casing against a tilted disc: the line contact's normal forces are
    /// the gradient of its stored energy in the disc's pose. Moving the disc by ε along x, y and
    /// tilting it about y, central differences of the energy against the force along x, y and
    /// the moment about y at the disc's centre: measured within 1.5e-8 of F_N (of F_N t for the
    /// moment, t the disc's thickness).
    #[test]
    fn the_line_contact_is_conservative() {
        let (spec, rub) = segmented_bench_casing();
        let p = spec.rig().params();
        let pose = |x: f64, y: f64, tilt: f64| {
            let mut stations = StationSet::default();
            stations[Station::Disc as usize] = StationKinematics {
                position: Vector3::new(x, y, p.disc.height),
                velocity: Vector3::zeros(),
                angle: 0.0,
                spin_rate: 0.0,
                tilt: [tilt.sin(), 0.0],
                tilt_rate: [0.0, 0.0],
            };
            stations
        };
        // Both rims in, then only the top one (the tilt lifts the bottom rim out).
        for (x, y, tilt) in [(1.4e-4, 0.3e-4, 0.002), (1.2e-4, 0.0, 0.005)] {
            let stations = pose(x, y, tilt);
            let mut loads = None;
            let f = rub.contact(&stations, Some(&mut loads));
            let loads = loads.expect("a tilted disc's line contact");
            assert!(f.in_contact());
            let centre = stations[Station::Disc as usize].position;
            let moment: Vector3<f64> = loads
                .points
                .iter()
                .zip(&loads.forces)
                .map(|(r, f)| (r - centre).cross(f))
                .sum();
            let energy = |s: &StationSet| rub.evaluate(s).stored;
            let h = 1e-9;
            let dx = (energy(&pose(x + h, y, tilt)) - energy(&pose(x - h, y, tilt))) / (2.0 * h);
            let dy = (energy(&pose(x, y + h, tilt)) - energy(&pose(x, y - h, tilt))) / (2.0 * h);
            let ht = 1e-8;
            let dt = (energy(&pose(x, y, tilt + ht)) - energy(&pose(x, y, tilt - ht))) / (2.0 * ht);
            let fx = loads.forces[0].x + loads.forces[1].x;
            let fy = loads.forces[0].y + loads.forces[1].y;
            println!(
                "tilt {tilt}: F_x {fx:.6} N against −∂U/∂x {:.6}, F_y {fy:.6} against {:.6}, \
                 M_y {:.6} N m against −∂U/∂γ {:.6}; bottom/top {:.1}/{:.1} N",
                -dx,
                -dy,
                moment.y,
                -dt,
                loads.forces[0].norm(),
                loads.forces[1].norm()
            );
            let scale = f.normal_force;
            let errors = [
                (fx + dx).abs() / scale,
                (fy + dy).abs() / scale,
                (moment.y + dt).abs() / (scale * p.disc.thickness),
            ];
            println!("relative to F_N (and F_N t): {errors:?}");
            assert!(errors.iter().all(|&e| e < 1.5e-7), "{errors:?}");
        }
    }

    /// An upright disc at offset r in direction n, its centre moving at v, spinning at ω: the
    /// slip at its contact is s(n) = v − n (v·n) + ωR t, t = ẑ × n. Over a step h the contact runs
    /// round the bore to the direction n' of the moved centre c + v h, and the transport is
    /// s(n') − s(n) (measured 4.4e-15 relative); its circumferential part is −(v·n) α̇ h to first
    /// order, α̇ = (v·t)/r the rate the contact turns.
    #[test]
    fn the_transport_of_a_rolling_contact_is_its_turn_over_the_step() {
        let text = "preset = \"bench\"\n[casing]\nclearance = 1e-4\n";
        let scenario = Scenario::from_toml(text, "test", "test").unwrap();
        let spec = RunSpec::new(&scenario, Some(ModelKind::Multibody)).unwrap();
        let h = 1.25e-5;
        let rub = Rub::new(spec.rig(), spec.geometry(), RubPair::Casing).with_step(Some(h));
        let p = spec.rig().params();
        let alpha = 0.7f64;
        let r = 1.5e-3;
        let n = Vector3::new(alpha.cos(), alpha.sin(), 0.0);
        let t = Vector3::z().cross(&n);
        let (v, spin) = (t * -6.0 + n * 0.3, 167.0);
        let mut stations = StationSet::default();
        stations[Station::Disc as usize] = StationKinematics {
            position: n * r + Vector3::new(0.0, 0.0, p.disc.height),
            velocity: v,
            angle: 0.0,
            spin_rate: spin,
            tilt: [0.0; 2],
            tilt_rate: [0.0; 2],
        };
        let mut wrenches = WrenchSet::default();
        let mut slips = Vec::new();
        rub.apply(0.0, &stations, &[], &mut wrenches, &mut slips, &mut []);
        let s = slips.first().expect("in contact, with friction");
        let slip_at =
            |n: Vector3<f64>| v - n * v.dot(&n) + Vector3::z().cross(&n) * (spin * p.disc.radius);
        let moved = n * r + v * h;
        let n1 = Vector3::new(moved.x, moved.y, 0.0).normalize();
        let expected = slip_at(n1) - slip_at(n);
        let error = (s.transport - expected).norm() / expected.norm();
        let first_order = -v.dot(&n) * v.dot(&t) / r * h;
        println!(
            "transport {:?} against {:?}: {error:.2e}; along t {:.6} m/s, first order {first_order:.6}",
            s.transport,
            expected,
            s.transport.dot(&t)
        );
        assert!(
            (s.transport - expected).norm() < 4e-14 * expected.norm(),
            "{} against {}",
            s.transport,
            expected
        );
    }
}
