//! Contact queries of the rig's pairs: disc–casing bore, shaft–rub-screw tip, bit–rock, disc–tank
//! walls.
//!
//! In: the moving body's pose and velocities in the world frame. Out: a `Contact` with the signed
//! gap, the contact point on the moving body, the unit normal (from the moving body toward the
//! fixed one) and the moving body's material velocity at that point (the stators are fixed). No
//! allocation.
//!
//! Representations:
//! - Casing bore: parry has no hollow cylinder, and a TriMesh of one is slow (the disc's bounding
//!   box holds the whole ring) and faceted (0.47 µm depth error at 1024 segments, more than a 20 µm
//!   clearance allows). The query is exact instead: the disc's farthest point from the bore axis
//!   (the maximum of its `Cylinder`'s support function over horizontal directions: the direction
//!   of its centre's offset when untilted), against the bore radius R_d + δ. The tests validate it
//!   against a fine parry TriMesh of the bore.
//! - Rub screw and rock: convex pairs through parry's `query::contact` (shaft section as a short
//!   capsule against the screw's ball tip; the bit's rounded end, a ball of the shaft radius,
//!   against the rock cuboid): exact for convex shapes.

use crate::{RigGeometry, TankKind};
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::query;
use parry3d_f64::shape::{Ball, Capsule, SupportMap};
use std::f64::consts::FRAC_PI_2;

/// Unit horizontal direction of a point's offset from the shaft axis; a point on the axis takes
/// +x by convention (a centred disc touches all around).
fn offset_direction(p: Vector) -> Vector {
    let offset = Vector::new(p.x, p.y, 0.0);
    let r = offset.length();
    if r > 0.0 {
        offset / r
    } else {
        Vector::X
    }
}

/// Pose and velocities of a moving body at a station, in the world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyState {
    /// Reference point: the shaft axis at the station \[m\].
    pub position: Vector,
    /// Orientation: spin about z, and tilt for a flexible shaft.
    pub rotation: Rotation,
    /// Velocity of the reference point [m/s].
    pub velocity: Vector,
    /// Angular velocity [rad/s].
    pub angular_velocity: Vector,
}

impl BodyState {
    /// A body turned by `angle` about z, spinning at `spin_rate` [rad, rad/s].
    pub fn spinning(position: Vector, velocity: Vector, angle: f64, spin_rate: f64) -> Self {
        BodyState {
            position,
            rotation: Rotation::from_rotation_z(angle),
            velocity,
            angular_velocity: Vector::new(0.0, 0.0, spin_rate),
        }
    }

    /// Velocity of the body's material point at `point` [m/s].
    pub fn velocity_at(&self, point: Vector) -> Vector {
        self.velocity + self.angular_velocity.cross(point - self.position)
    }
}

/// One contact pair's geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Signed gap \[m\]: positive apart, negative in penetration.
    pub gap: f64,
    /// Contact point on the moving body's surface, world \[m\].
    pub point: Vector,
    /// Unit normal, world, from the moving body toward the fixed one; the normal force on the
    /// moving body is along −normal.
    pub normal: Vector,
    /// Velocity of the moving body's material point at `point`, relative to the fixed body [m/s].
    pub relative_velocity: Vector,
}

impl Contact {
    /// From parry's contact of the moving body (shape 1) with a fixed one (shape 2).
    fn from_parry(c: &query::Contact, body: &BodyState) -> Self {
        Contact {
            gap: c.dist,
            point: c.point1,
            normal: c.normal1,
            relative_velocity: body.velocity_at(c.point1),
        }
    }
}

/// Half-length of the shaft section tested against the rub screw, in tip radii.
const SHAFT_SECTION_HALF_LENGTH: f64 = 2.0;

/// Distance beyond which the convex queries report no contact \[m\].
const PREDICTION: f64 = 1.0;

/// Horizontal component of a body's axis below which it counts as untilted \[-\]: the closed forms
/// then err by at most this times the body's half-length (< 1e-16 m here).
const UNTILTED: f64 = 1e-14;

/// Grid of the rim-reach maximisation \[-\].
const RIM_GRID: usize = 36;

/// The maximum over horizontal directions u(ψ) = (cos ψ, sin ψ, 0) of the radial reach of the rim
/// circle at `t` along the axis `a` from the centre `c` (radius `radius`):
/// f(ψ) = c_t·u + radius·√(1 − k²), c_t = c + t a, k = u·a (smooth). Returns (f, u) at the maximum.
///
/// Write f = ρ cos(ψ − ψ_c) + h(ψ), ρ and ψ_c the rim centre's horizontal offset and direction,
/// h = radius·√(1 − k²). With τ = |a_xy| the tilt, |h'| ≤ H1 = radius·τ²/(2√(1 − τ²)) and
/// |h''| ≤ H2 = radius·(τ²/√(1 − τ²) + τ⁴/(1 − τ²)^{3/2}). f' vanishes only where
/// ρ|sin(ψ − ψ_c)| ≤ H1; near ψ_c there f'' ≤ −√(ρ² − H1²) + H2, negative once ρ > √(H1² + H2²)
/// (≈ 1.12 radius·τ²). Then f has a single maximum, within asin(H1/ρ) of ψ_c, and Newton's
/// method from ψ_c finds it in a few steps (a step out of the concave region falls back).
/// Otherwise (a centred, tilted disc: up to two maxima across the tilt) a grid and bisection on
/// the derivative find it.
fn maximise_rim_reach(c: Vector, a: Vector, radius: f64, t: f64) -> (f64, Vector) {
    let ct = c + t * a;
    let rho = ct.x.hypot(ct.y);
    let tilt2 = a.x * a.x + a.y * a.y;
    if tilt2 < 1.0 {
        let g = (1.0 - tilt2).sqrt();
        let h1 = radius * tilt2 / (2.0 * g);
        let h2 = radius * (tilt2 / g + tilt2 * tilt2 / (g * g * g));
        if rho > UNIMODAL_MARGIN * h1.hypot(h2) {
            let start = Vector::new(ct.x / rho, ct.y / rho, 0.0);
            if let Some(best) = newton_rim_reach(ct, a, radius, start) {
                return best;
            }
        }
    }
    let direction = |psi: f64| {
        let (sin, cos) = psi.sin_cos();
        Vector::new(cos, sin, 0.0)
    };
    let value = |psi: f64| {
        let u = direction(psi);
        let k = u.dot(a);
        ct.dot(u) + radius * (1.0 - k * k).max(0.0).sqrt()
    };
    let slope = |psi: f64| {
        let (sin, cos) = psi.sin_cos();
        let u = Vector::new(cos, sin, 0.0);
        let du = Vector::new(-sin, cos, 0.0);
        let k = u.dot(a);
        let dk = du.dot(a);
        ct.dot(du) - radius * k * dk / (1.0 - k * k).max(f64::MIN_POSITIVE).sqrt()
    };
    let step = std::f64::consts::TAU / RIM_GRID as f64;
    let mut best = (f64::NEG_INFINITY, 0.0);
    for i in 0..RIM_GRID {
        let psi = i as f64 * step;
        let f = value(psi);
        if f > best.0 {
            best = (f, psi);
        }
    }
    let (mut lo, mut hi) = (best.1 - step, best.1 + step);
    if slope(lo) > 0.0 && slope(hi) < 0.0 {
        // Bisection on the derivative: converges to a local maximum inside the bracket.
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if slope(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let psi = 0.5 * (lo + hi);
        let f = value(psi);
        if f > best.0 {
            best = (f, psi);
        }
    }
    (best.0, direction(best.1))
}

/// Safety factor on the single-maximum bound of `maximise_rim_reach` (rounding) \[-\].
const UNIMODAL_MARGIN: f64 = 1.01;

/// Newton's method on f'(ψ) = 0 for `maximise_rim_reach`'s f, from the direction `u` near the
/// maximum; `None` when it leaves the concave region or does not converge in 12 steps. It works
/// on the direction itself, u ← (u + s u')/√(1 + s²) for the Newton step s (a turn by atan s,
/// which is s to third order: the convergence stays quadratic), so no step takes a sine,
/// cosine or arctangent.
fn newton_rim_reach(ct: Vector, a: Vector, radius: f64, mut u: Vector) -> Option<(f64, Vector)> {
    for _ in 0..12 {
        let du = Vector::new(-u.y, u.x, 0.0);
        let (k, dk) = (u.dot(a), du.dot(a));
        let g = (1.0 - k * k).max(f64::MIN_POSITIVE).sqrt();
        // g = √(1 − k²), k'' = −k: g' = −k k'/g, g'' = (k² − k'²)/g − k² k'²/g³.
        let d1 = ct.dot(du) - radius * k * dk / g;
        let d2 = -ct.dot(u) + radius * ((k * k - dk * dk) / g - k * k * dk * dk / (g * g * g));
        if d2 >= 0.0 {
            return None;
        }
        let step = -d1 / d2;
        u = (u + du * step) / (1.0 + step * step).sqrt();
        if step.abs() <= 4e-15 {
            let k = u.dot(a);
            let f = ct.x * u.x + ct.y * u.y + radius * (1.0 - k * k).max(0.0).sqrt();
            return Some((f, u));
        }
    }
    None
}

impl RigGeometry {
    /// Disc against the casing bore (exact). `None` when the disc's contact point lies axially
    /// outside the casing ring.
    ///
    /// The disc's farthest point from the bore axis is the maximum over horizontal directions u of
    /// its support function c·u + R√(1 − (u·a)²) + H|u·a| (c its centre, a its axis, R its radius,
    /// H its half-thickness). An untilted disc reaches R beyond its centre in the direction of its
    /// offset, all along its rim line: the contact point is taken in its mid-plane. A tilted disc is
    /// maximised on each rim circle (u·a ≥ 0 and ≤ 0) by a grid and bisection on the derivative.
    pub fn casing_contact(&self, disc: &BodyState) -> Option<Contact> {
        let d = &self.dims;
        let support = self.disc_farthest_from_axis(disc);
        if (support.z - d.disc_height).abs() > 0.5 * d.casing_length {
            return None;
        }
        Some(self.against_bore(disc, support, self.casing_bore_radius))
    }

    /// A tilted disc's two rim circles against the casing bore, bottom then top: each rim's
    /// farthest point from the bore axis with its gap (the extremes of the disc's face line at
    /// the contact, for a contact distributed along it). `None` for an untilted disc (its face
    /// line is parallel to the bore: [`RigGeometry::casing_contact`]) and when a rim lies axially
    /// outside the casing ring. A disc tilted across its clearance reaches out with its rims on
    /// different sides.
    pub fn casing_rim_contacts(&self, disc: &BodyState) -> Option<[Contact; 2]> {
        let d = &self.dims;
        let centre = disc.position;
        let axis = disc.rotation * Vector::Z;
        if Vector::new(axis.x, axis.y, 0.0).length() < UNTILTED {
            return None;
        }
        let (radius, half) = (self.disc.radius, self.disc.half_height);
        let rim = |side: f64| {
            let (_, u) = maximise_rim_reach(centre, axis, radius, side * half);
            let radial = u - axis * u.dot(axis);
            let point = centre + radial.normalize() * radius + axis * (side * half);
            ((point.z - d.disc_height).abs() <= 0.5 * d.casing_length)
                .then(|| self.against_bore(disc, point, self.casing_bore_radius))
        };
        Some([rim(-1.0)?, rim(1.0)?])
    }

    /// The disc's point farthest from the shaft axis (see [`RigGeometry::casing_contact`]).
    fn disc_farthest_from_axis(&self, disc: &BodyState) -> Vector {
        let centre = disc.position;
        let axis = disc.rotation * Vector::Z;
        let radius = self.disc.radius;
        let tilt = Vector::new(axis.x, axis.y, 0.0).length();
        if tilt < UNTILTED {
            let radial = offset_direction(centre) - axis * offset_direction(centre).dot(axis);
            return centre + radial.normalize() * radius;
        }
        let half = self.disc.half_height;
        let mut best = (f64::NEG_INFINITY, Vector::X, 1.0);
        for side in [1.0, -1.0] {
            let (value, u) = maximise_rim_reach(centre, axis, radius, side * half);
            if value > best.0 {
                best = (value, u, side);
            }
        }
        let (_, u, side) = best;
        let radial = u - axis * u.dot(axis);
        centre + radial.normalize() * radius + axis * (side * half)
    }

    /// A disc point against a bore of radius `bore` about the shaft axis.
    fn against_bore(&self, disc: &BodyState, point: Vector, bore: f64) -> Contact {
        let radial = Vector::new(point.x, point.y, 0.0);
        let reach = radial.length();
        let normal = if reach > 0.0 {
            radial / reach
        } else {
            offset_direction(disc.position)
        };
        Contact {
            gap: bore - reach,
            point,
            normal,
            relative_velocity: disc.velocity_at(point),
        }
    }

    /// The disc against the tank's side walls. `None` when the disc's contact point lies above
    /// the tank's walls or below its floor.
    ///
    /// Representations: a cylindrical tank is a bore of radius W (parry has no hollow cylinder),
    /// queried exactly as the casing (the disc's farthest point from the axis). A rectangular
    /// tank's walls are planes (x = ±width/2, y = ±breadth/2): the disc's support point along
    /// each wall's outward normal (parry's `SupportMap` of the disc's `Cylinder`, exact) gives
    /// that wall's gap, and the nearest wall is the contact. The tests check both against parry's
    /// queries: the cylinder against fine TriMeshes, the box against its wall plates
    /// ([`crate::tank_wall_plates`]).
    pub fn tank_wall_contact(&self, disc: &BodyState) -> Option<Contact> {
        let d = &self.dims;
        let contact = match d.tank_kind {
            TankKind::Cylindrical => {
                let support = self.disc_farthest_from_axis(disc);
                self.against_bore(disc, support, d.tank_width)
            }
            TankKind::Rectangular => {
                let pose = self.world_from_disc_body(disc);
                let axis = disc.rotation * Vector::Z;
                let untilted = Vector::new(axis.x, axis.y, 0.0).length() < UNTILTED;
                let (hx, hy) = (0.5 * d.tank_width, 0.5 * d.tank_breadth);
                let mut best: Option<Contact> = None;
                for (normal, half) in [
                    (Vector::X, hx),
                    (-Vector::X, hx),
                    (Vector::Y, hy),
                    (-Vector::Y, hy),
                ] {
                    // An untilted disc touches a wall all along its rim line: take the point in
                    // its mid-plane, as for the casing (parry's support point is on a rim edge).
                    let point = if untilted {
                        disc.position + normal * self.disc.radius
                    } else {
                        self.disc.support_point(&pose, normal)
                    };
                    let gap = half - point.dot(normal);
                    if best.is_none_or(|b| gap < b.gap) {
                        best = Some(Contact {
                            gap,
                            point,
                            normal,
                            relative_velocity: disc.velocity_at(point),
                        });
                    }
                }
                best?
            }
        };
        let (floor, top) = (d.tank_floor, d.tank_floor + d.tank_height);
        (contact.point.z >= floor && contact.point.z <= top).then_some(contact)
    }

    /// Pose of the disc's parry `Cylinder` (axis along its local y) for a disc body state.
    pub fn world_from_disc_body(&self, disc: &BodyState) -> Pose {
        Pose::from_parts(
            disc.position,
            disc.rotation * Rotation::from_rotation_x(FRAC_PI_2),
        )
    }

    /// The disc's rim point opposite its farthest reach, against the bore: the second contact of a
    /// ring prestressed all around (preload above the clearance), where the far side of the rim
    /// still presses the bore. For an untilted disc offset by r from the axis the point lies at
    /// R_d − r from the axis on the other side, its gap is δ + r and its normal (toward the bore)
    /// points away from the offset. A tilted disc uses the same rim point in its mid-plane.
    pub fn casing_far_contact(&self, disc: &BodyState) -> Option<Contact> {
        let d = &self.dims;
        let centre = disc.position;
        let offset = Vector::new(centre.x, centre.y, 0.0);
        let r = offset.length();
        let dir = if r > 0.0 { offset / r } else { Vector::X };
        let axis = disc.rotation * Vector::Z;
        let radial = -dir - axis * (-dir).dot(axis);
        let point = centre + radial.normalize() * self.disc.radius;
        if (point.z - d.disc_height).abs() > 0.5 * d.casing_length {
            return None;
        }
        let reach = Vector::new(point.x, point.y, 0.0).length();
        Some(Contact {
            gap: self.casing_bore_radius - reach,
            point,
            normal: -dir,
            relative_velocity: disc.velocity_at(point),
        })
    }

    /// Shaft section at the rub screw's station against the screw's ball tip. A shaft section
    /// along world z (no tilt) has the closed form below; a tilted one goes through parry.
    pub fn rub_screw_contact(&self, shaft: &BodyState) -> Option<Contact> {
        let axis = shaft.rotation * Vector::Z;
        if Vector::new(axis.x, axis.y, 0.0).length() < UNTILTED {
            let tip = self.rub_screw_tip_in_world();
            let half = SHAFT_SECTION_HALF_LENGTH * crate::RUB_SCREW_TIP_RADIUS;
            if (tip.z - shaft.position.z).abs() > half {
                return None;
            }
            let radial = Vector::new(tip.x - shaft.position.x, tip.y - shaft.position.y, 0.0);
            let distance = radial.length();
            let normal = if distance > 0.0 {
                radial / distance
            } else {
                Vector::X
            };
            let point = Vector::new(shaft.position.x, shaft.position.y, tip.z)
                + normal * self.dims.shaft_radius;
            return Some(Contact {
                gap: distance - self.dims.shaft_radius - crate::RUB_SCREW_TIP_RADIUS,
                point,
                normal,
                relative_velocity: shaft.velocity_at(point),
            });
        }
        self.rub_screw_contact_parry(shaft)
    }

    /// The same pair through parry's convex contact query (a short capsule against the ball).
    pub fn rub_screw_contact_parry(&self, shaft: &BodyState) -> Option<Contact> {
        let half = SHAFT_SECTION_HALF_LENGTH * crate::RUB_SCREW_TIP_RADIUS;
        let tip = self.rub_screw_tip_in_world();
        // As the closed form: no contact when the tip lies axially beyond the section (the
        // capsule's caps are not the shaft).
        if (tip - shaft.position).dot(shaft.rotation * Vector::Z).abs() > half {
            return None;
        }
        let section = Capsule::new_z(half, self.dims.shaft_radius);
        let pose_section = Pose::from_parts(shaft.position, shaft.rotation);
        let pose_tip = Pose::from_translation(tip);
        let c = query::contact(
            &pose_section,
            &section,
            &pose_tip,
            &self.rub_screw_tip,
            PREDICTION,
        )
        .ok()
        .flatten()?;
        Some(Contact::from_parry(&c, shaft))
    }

    /// The bit's rounded end (a ball of the shaft radius at the shaft's bottom end) against the
    /// rock's top (parry, exact).
    pub fn rock_contact(&self, bit: &BodyState) -> Option<Contact> {
        let tip = Ball::new(self.dims.shaft_radius);
        let centre = bit.position + Vector::new(0.0, 0.0, self.dims.shaft_radius);
        let pose_tip = Pose::from_parts(centre, bit.rotation);
        let pose_rock = Pose::from_translation(self.rock_in_world());
        let c = query::contact(&pose_tip, &tip, &pose_rock, &self.rock, PREDICTION)
            .ok()
            .flatten()?;
        Some(Contact::from_parry(&c, bit))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The rim reach by a dense scan (2^16 directions) refined by golden-section search: an
    /// independent maximisation.
    fn scan(c: Vector, a: Vector, radius: f64, t: f64) -> f64 {
        let ct = c + t * a;
        let f = |psi: f64| {
            let (s, co) = psi.sin_cos();
            let k = co * a.x + s * a.y;
            ct.x * co + ct.y * s + radius * (1.0 - k * k).max(0.0).sqrt()
        };
        let n = 1 << 16;
        let step = std::f64::consts::TAU / n as f64;
        let best = (0..n)
            .map(|i| i as f64 * step)
            .max_by(|x, y| f(*x).total_cmp(&f(*y)))
            .unwrap_or(0.0);
        let (mut lo, mut hi) = (best - step, best + step);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..100 {
            let (x, y) = (hi - g * (hi - lo), lo + g * (hi - lo));
            if f(x) > f(y) {
                hi = y;
            } else {
                lo = x;
            }
        }
        f(0.5 * (lo + hi))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]
        /// Newton's shortcut and the grid agree with an independent dense maximisation, to 1e-15
        /// m, over offsets from 1 nm to 5 mm and tilts up to 0.3 rad (both branches are hit:
        /// the shortcut needs ρ > 1.12·R·τ², 1e-4 m at 0.05 rad).
        #[test]
        fn rim_reach_is_the_maximum(
            log_rho in -9.0f64..-2.3,
            angle in 0.0f64..std::f64::consts::TAU,
            tilt in prop_oneof![0.0f64..0.05, 0.05f64..0.3],
            tilt_angle in 0.0f64..std::f64::consts::TAU,
            side in prop_oneof![Just(1.0f64), Just(-1.0f64)],
        ) {
            let rho = 10f64.powf(log_rho);
            let c = Vector::new(rho * angle.cos(), rho * angle.sin(), 0.28);
            let a = Vector::new(
                tilt * tilt_angle.cos(),
                tilt * tilt_angle.sin(),
                (1.0 - tilt * tilt).sqrt(),
            );
            let (radius, t) = (0.0375, side * 0.0175);
            let (f, u) = maximise_rim_reach(c, a, radius, t);
            let reference = scan(c, a, radius, t);
            prop_assert!((f - reference).abs() <= 1e-15, "{f} vs {reference} (u = {u})");
            // The direction is unit and horizontal, and gives the reach it reports.
            let k = u.dot(a);
            let at_u = (c + t * a).dot(u) + radius * (1.0 - k * k).max(0.0).sqrt();
            prop_assert!((u.length() - 1.0).abs() <= 1e-15 && u.z == 0.0, "{u}");
            prop_assert!((at_u - f).abs() <= 1e-15, "{at_u} vs {f}");
        }
    }
}
