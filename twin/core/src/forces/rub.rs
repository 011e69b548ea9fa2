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

/// One contact's forces, in the world frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RubForce {
    /// Signed gap \[m\].
    pub gap: f64,
    /// Penetration p = δ_ax − gap, zero when apart \[m\].
    pub penetration: f64,
    /// F_N ≥ 0 \[N\].
    pub normal_force: f64,
    /// Friction force vector on the moving body \[N\].
    pub friction: Vector3<f64>,
    /// Total force on the moving body (−F_N n + friction) \[N\].
    pub force: Vector3<f64>,
    /// Contact point \[m\].
    pub point: Vector3<f64>,
    /// Sliding velocity at the contact point [m/s].
    pub slip: Vector3<f64>,
    /// Contact normal, unit, from the moving body towards the obstacle \[-\].
    pub normal: Vector3<f64>,
    /// Approach speed along the normal, v·n [m/s].
    pub approach: f64,
}

impl RubForce {
    /// Whether the bodies touch.
    pub fn in_contact(&self) -> bool {
        self.normal_force > 0.0
    }

    /// Power the contact's normal damping dissipates \[W\] (≥ 0): the part of F_N above the
    /// elastic K_s·p (`stiffness` [N/m]) times the approach speed.
    pub fn damping_dissipation(&self, stiffness: f64) -> f64 {
        if self.in_contact() {
            (self.normal_force - stiffness * self.penetration) * self.approach
        } else {
            0.0
        }
    }

    /// The contact's friction as the dynamics resolve it (`None` when apart or frictionless),
    /// for the body at `station` under the law `law`.
    pub fn slip_friction(
        &self,
        pair: RubPair,
        station: Station,
        law: &ContactParams,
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
    let slip = v - n * approach;
    let friction = if normal_force > 0.0 && law.friction > 0.0 {
        law_force(
            law.friction * normal_force,
            law.slip_velocity,
            law.friction_model,
            &n,
            &slip,
        )
    } else {
        Vector3::zeros()
    };
    RubForce {
        gap: c.gap,
        penetration,
        normal_force,
        friction,
        force: -n * normal_force + friction,
        point,
        slip,
        normal: n,
        approach,
    }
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
        }
    }

    /// The pair.
    pub fn pair(&self) -> RubPair {
        self.pair
    }

    /// The station's body: spinning about z, tilted onto the section's axis when it is tilted
    /// (the segmented shaft), with the section's whole angular velocity (its spin about that
    /// axis and its tilting rate: the rim of a rocking disc slides axially at the tilting rate
    /// times its radius).
    fn body(k: &StationKinematics) -> BodyState {
        let upright = BodyState::spinning(
            to_glam(&k.position),
            to_glam(&k.velocity),
            k.angle,
            k.spin_rate,
        );
        if k.tilt == [0.0; 2] {
            return upright;
        }
        let axis = to_glam(&k.axis());
        BodyState {
            rotation: parry3d_f64::math::Rotation::from_rotation_arc(GVector::Z, axis)
                * upright.rotation,
            angular_velocity: to_glam(&k.angular_velocity()),
            ..upright
        }
    }

    /// The gap when the pair surely cannot touch, from the station's horizontal offset alone
    /// (exact for an upright section); `None` when they may touch, and for a tilted section
    /// (which the full query handles).
    fn gap_if_apart(&self, k: &StationKinematics) -> Option<f64> {
        if k.tilt != [0.0; 2] {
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

    /// The contact's forces for the stations' kinematics (zero force when apart or out of reach).
    pub fn evaluate(&self, stations: &StationSet) -> RubForce {
        let k = &stations[self.pair.station() as usize];
        if let Some(gap) = self.gap_if_apart(k) {
            return RubForce {
                gap,
                ..RubForce::default()
            };
        }
        let body = Self::body(k);
        let contact = match self.pair {
            RubPair::Casing => self.geometry.casing_contact(&body),
            RubPair::RubScrew => self.geometry.rub_screw_contact(&body),
        };
        match contact {
            Some(c) => contact_force(&self.law, self.preload, &c),
            None => RubForce {
                gap: f64::INFINITY,
                ..RubForce::default()
            },
        }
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
        let position = stations[station as usize].position;
        for f in std::iter::once(self.evaluate(stations)).chain(self.evaluate_far(stations)) {
            if !f.in_contact() {
                continue;
            }
            // The normal force here; the friction through the dynamics (`slip_friction`).
            let normal = -f.normal * f.normal_force;
            let arm = f.point - position;
            let w = &mut wrenches[station as usize];
            w.force += normal;
            w.torque += arm.cross(&normal);
            slips.extend(f.slip_friction(self.pair, station, &self.law));
        }
    }

    fn dissipation(&self, _t: f64, stations: &StationSet, _: &[f64]) -> f64 {
        std::iter::once(self.evaluate(stations))
            .chain(self.evaluate_far(stations))
            .map(|f| f.damping_dissipation(self.law.stiffness))
            .sum()
    }

    fn potential_energy(&self, _t: f64, stations: &StationSet, _: &[f64]) -> f64 {
        std::iter::once(self.evaluate(stations))
            .chain(self.evaluate_far(stations))
            .map(|f| 0.5 * self.law.stiffness * f.penetration * f.penetration)
            .sum()
    }

    /// The pair's contact for the recording: the near contact, with the far one's normal force,
    /// friction and force added when a prestressed ring touches on both sides.
    fn observe(&self, _t: f64, stations: &StationSet, _: &[f64], out: &mut Observation) {
        let mut f = self.evaluate(stations);
        if let Some(far) = self.evaluate_far(stations) {
            f.normal_force += far.normal_force;
            f.friction += far.friction;
            f.force += far.force;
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

    /// A tilted disc rocking at ω_t = (0, w, 0) while it spins at Ω, pressed into the casing at
    /// its corner: the rim slides with the spin's R Ω circumferentially and −w R axially (ω × r,
    /// r ≈ R x̂ from the axis), the friction opposes that slip (measured within 0.5 % of both).
    /// Without the tilting rate in the station's angular velocity the axial slip was zero.
    #[test]
    fn a_rocking_disc_slides_axially_at_its_rim() {
        let text = "preset = \"bench\"\n[casing]\nclearance = 1e-4\n\
                    [simulation]\nmodel = \"segmented\"\ndt = 1.25e-5\n";
        let scenario = Scenario::from_toml(text, "test", "test").unwrap();
        let spec = RunSpec::new(&scenario, Some(ModelKind::Segmented)).unwrap();
        let rub = Rub::new(spec.rig(), spec.geometry(), RubPair::Casing);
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
        assert!(f.friction.dot(&f.slip) < 0.0);
    }
}
