//! Dry friction at a sliding contact (the rub, eq 6–11), resolved at velocity level in a fixed-step
//! dynamics.
//!
//! The rub's friction opposes the sliding velocity u of the body's material point at the contact,
//! smoothed below the `slip_velocity` scale v_s: F = −μF_N ∇ψ(u), with ψ(u) = √(|u|² + v_s²)
//! (Coulomb) or √(u_c² + v_s²) + √(u_a² + v_s²) on the circumferential and axial parts (the paper's
//! eq 9). Below v_s it is a viscous coefficient μF_N/v_s: 1.2e7 N s/m at 60 kN on the bench. Taken
//! explicitly on a body of inverse mass w at the contact, it is stable only for μF_N w h/v_s < 2,
//! three decades past the bench's step in a rolling whirl. A fixed-step dynamics therefore
//! resolves it like the bit's stick (`spin_friction`): the friction of a step is the one the law
//! gives at the slip velocity the step ends with,
//!
//! ```text
//!   u = v + K F(u),    F(u) = −μF_N ∇ψ(u),
//! ```
//!
//! with v the slip the step would end with without this friction and K = h W the change of the
//! contact point's velocity per unit force over the step (W its inverse inertia there, which the
//! dynamics give through [`PointImpulse`]). ψ is convex, so the equation has one root for any
//! positive-definite K and a stiff regularisation cannot blow up: backward Euler on the friction,
//! the rest of the step unchanged. Contacts are resolved one after another, each with the velocity
//! the ones before it left (a Gauss–Seidel sweep): every impulse dissipates.
//!
//! In continuous time (the reference model's adaptive integrator) the friction is the law at the
//! present slip, `resolve` with `None`.

use crate::forces::rub::RubPair;
use crate::params::FrictionModel;
use crate::stations::Station;
use nalgebra::{Matrix2, Vector2, Vector3};

type V3 = Vector3<f64>;

/// One contact's dry friction, as a contact element offers it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlipFriction {
    /// The rub pair whose contact this is.
    pub pair: RubPair,
    /// The station whose body carries the material point.
    pub station: Station,
    /// The contact point, world frame \[m\].
    pub point: V3,
    /// The contact normal, world frame, unit, from the body towards the obstacle \[-\].
    pub normal: V3,
    /// μF_N: the friction force while sliding \[N\] (> 0).
    pub limit: f64,
    /// v_s: the smoothing scale of the law [m/s] (> 0).
    pub slip_velocity: f64,
    /// The law.
    pub model: FrictionModel,
    /// The material point's sliding velocity now, tangential part, world frame [m/s].
    pub slip: V3,
    /// The slip's change over the coming step as the contact point moves over the surfaces,
    /// world frame \[m/s\]: with the bodies' velocities held, the contact after the step is at
    /// other material points, whose slip differs (a rolling disc's contact runs round its rim).
    /// A fixed step adds it to the material point's predicted slip (zero in continuous time).
    pub transport: V3,
}

/// The tangent basis of a contact with unit normal `n`: the circumferential direction, then the
/// axial one (the shaft axis projected on the tangent plane), unit and orthogonal to `n`.
pub fn tangent_basis(n: &V3) -> [V3; 2] {
    let ez = V3::z();
    let axial = (ez - n * ez.dot(n))
        .try_normalize(1e-12)
        .unwrap_or_else(|| {
            // A normal along the axis (a face contact): any tangent pair.
            let x = V3::x();
            (x - n * x.dot(n)).normalize()
        });
    [n.cross(&axial), axial]
}

/// The law at a contact of normal `n`: the paper's split needs an axial direction, so a face
/// contact (normal along the axis, e.g. the bit on the rock) has all its slip circumferential:
/// one smoothed Coulomb friction.
fn model_at(model: FrictionModel, n: &V3) -> FrictionModel {
    let ez = V3::z();
    if (ez - n * ez.dot(n)).norm() <= 1e-12 {
        FrictionModel::Coulomb
    } else {
        model
    }
}

/// The friction law's force for a contact of normal `normal` sliding at `slip` [m/s] (tangential):
/// −μF_N ∇ψ(slip), with `limit` = μF_N \[N\], v_s = `slip_velocity` [m/s] and the law `model`.
#[inline]
pub fn law_force(
    limit: f64,
    slip_velocity: f64,
    model: FrictionModel,
    normal: &V3,
    slip: &V3,
) -> V3 {
    if model == FrictionModel::Coulomb || model_at(model, normal) == FrictionModel::Coulomb {
        // Isotropic: the slip itself is the direction, no basis needed.
        return -slip * (limit / (slip.norm_squared() + slip_velocity * slip_velocity).sqrt());
    }
    let [t0, t1] = tangent_basis(normal);
    let u = Vector2::new(slip.dot(&t0), slip.dot(&t1));
    let g = gradient(slip_velocity, FrictionModel::Paper, &u).0;
    -(t0 * g.x + t1 * g.y) * limit
}

/// ∇ψ(u) and its Hessian for the slip u in the tangent basis.
fn gradient(
    slip_velocity: f64,
    model: FrictionModel,
    u: &Vector2<f64>,
) -> (Vector2<f64>, Matrix2<f64>) {
    let vs2 = slip_velocity * slip_velocity;
    match model {
        FrictionModel::Coulomb => {
            let s2 = u.norm_squared() + vs2;
            let s = s2.sqrt();
            let hess = (Matrix2::identity() * s2 - u * u.transpose()) / (s2 * s);
            (u / s, hess)
        }
        FrictionModel::Paper => {
            let (s0, s1) = ((u.x * u.x + vs2).sqrt(), (u.y * u.y + vs2).sqrt());
            (
                Vector2::new(u.x / s0, u.y / s1),
                Matrix2::new(vs2 / (s0 * s0 * s0), 0.0, 0.0, vs2 / (s1 * s1 * s1)),
            )
        }
    }
}

/// What a dynamics offers the velocity-level friction: the motion of a material point over the
/// step it is about to take, and forces added to that step.
pub trait PointImpulse {
    /// The velocity at the end of the step [m/s], world frame, of `station`'s body point at the
    /// world point `point` \[m\], with the loads the step has so far.
    fn predicted_velocity(&mut self, station: Station, point: &V3) -> V3;
    /// The change of that velocity over the step per unit force along each of `dirs` (world unit
    /// vectors) at the same point [m/s per N]. A following [`PointImpulse::add_force`] at the same
    /// station and point must lie in the span of `dirs`.
    fn velocity_per_force(&mut self, station: Station, point: &V3, dirs: &[V3; 2]) -> [V3; 2];
    /// Adds `force` \[N\] at `point` on `station`'s body to the step.
    fn add_force(&mut self, station: Station, point: &V3, force: &V3);
    /// The part of [`PointImpulse::predicted_velocity`] that the configuration's own motion over
    /// the step gives the point, J̇q̇ h [m/s]: the body frame's turn (ω × v h) and, in a chain,
    /// the joints' velocity-product accelerations. The force's work in the step is its product
    /// with the rest, J(q)·q̇ at the step's end through the start's kinematics (zero where the
    /// prediction is that already).
    fn kinematic_part(&mut self, _station: Station, _point: &V3) -> V3 {
        V3::zeros()
    }
}

/// A resolved contact friction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlipOutcome {
    /// The contact.
    pub contact: SlipFriction,
    /// The friction force on the body, world frame \[N\].
    pub force: V3,
    /// The sliding velocity the force belongs to (at the end of the step, at the contact then;
    /// now in continuous time), world frame [m/s].
    pub slip: V3,
    /// The velocity of the material point the force acts on at the end of the step, tangential
    /// part (`slip` without the contact point's motion over the step), world frame [m/s].
    pub point_slip: V3,
}

impl SlipOutcome {
    /// The power the friction takes from the rig \[W\]: over a fixed step its impulse works on the
    /// mean of its material point's sliding velocities at the step's start and end,
    /// −F·(u₀ + u)/2 (in continuous time the law's −F·u, ≥ 0).
    pub fn dissipation(&self) -> f64 {
        -0.5 * self.force.dot(&(self.point_slip + self.contact.slip))
    }
}

impl SlipFriction {
    /// The tangent basis (`tangent_basis`).
    pub fn basis(&self) -> [V3; 2] {
        tangent_basis(&self.normal)
    }

    fn gradient(&self, u: &Vector2<f64>) -> (Vector2<f64>, Matrix2<f64>) {
        gradient(self.slip_velocity, model_at(self.model, &self.normal), u)
    }

    /// The law's force for a tangential slip u in the tangent basis \[N\].
    fn law(&self, u: &Vector2<f64>) -> Vector2<f64> {
        -self.limit * self.gradient(u).0
    }

    /// The friction force at the present slip \[N\] (the explicit law, continuous time).
    pub fn force_now(&self) -> V3 {
        law_force(
            self.limit,
            self.slip_velocity,
            self.model,
            &self.normal,
            &self.slip,
        )
    }
}

/// Newton iterations of the implicit law at most; it converges in a handful.
const MAX_ITERATIONS: usize = 60;

/// Solves u = v + K F(u) for the slip u at the end of the step, tangent basis: `predicted` v
/// [m/s], `response` K [m/s per N] (its symmetric part is used; positive semi-definite). Newton on
/// G(u) = u − v − K F(u), whose Jacobian 1 + μF_N K ∇²ψ is regular, with backtracking on |G|.
pub fn solve_slip(
    friction: &SlipFriction,
    predicted: Vector2<f64>,
    response: Matrix2<f64>,
) -> Vector2<f64> {
    let k = (response + response.transpose()) * 0.5;
    let residual = |u: &Vector2<f64>| u - predicted - k * friction.law(u);
    let tol = 1e-13 * (friction.slip_velocity + predicted.norm());
    // Start from the explicit estimate, clipped to what the friction can stop.
    let mut u = predicted + k * friction.law(&predicted);
    if u.dot(&predicted) < 0.0 {
        u = Vector2::zeros();
    }
    let mut g = residual(&u);
    for _ in 0..MAX_ITERATIONS {
        if g.norm() <= tol {
            break;
        }
        let (_, hess) = friction.gradient(&u);
        let jac = Matrix2::identity() + k * hess * friction.limit;
        let Some(step) = jac.lu().solve(&(-g)) else {
            break;
        };
        let mut t = 1.0;
        let mut accepted = false;
        for _ in 0..40 {
            let trial = u + step * t;
            let gt = residual(&trial);
            if gt.norm() < g.norm() {
                u = trial;
                g = gt;
                accepted = true;
                break;
            }
            t *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    u
}

/// Resolves one contact's friction: with `dt` the fixed step \[s\], the force of the law at the
/// slip the step ends with, given the dynamics' point motion (`PointImpulse`), which takes the
/// force into the step; with `None`, the law at the present slip (continuous time), which the
/// caller applies.
pub fn resolve(friction: &SlipFriction, dynamics: Option<&mut dyn PointImpulse>) -> SlipOutcome {
    let Some(dynamics) = dynamics else {
        return SlipOutcome {
            contact: *friction,
            force: friction.force_now(),
            slip: friction.slip,
            point_slip: friction.slip,
        };
    };
    let dirs = friction.basis();
    let (station, point) = (friction.station, friction.point);
    let material = dynamics.predicted_velocity(station, &point);
    let r = dynamics.velocity_per_force(station, &point, &dirs);
    let response = Matrix2::new(
        dirs[0].dot(&r[0]),
        dirs[0].dot(&r[1]),
        dirs[1].dot(&r[0]),
        dirs[1].dot(&r[1]),
    );
    let v = material + friction.transport;
    let predicted = Vector2::new(v.dot(&dirs[0]), v.dot(&dirs[1]));
    let u = solve_slip(friction, predicted, response);
    let f = friction.law(&u);
    let slip = dirs[0] * u.x + dirs[1] * u.y;
    let tangential = |w: &V3| dirs[0] * w.dot(&dirs[0]) + dirs[1] * w.dot(&dirs[1]);
    let unseen = friction.transport + dynamics.kinematic_part(station, &point);
    let resolved = SlipOutcome {
        contact: *friction,
        force: dirs[0] * f.x + dirs[1] * f.y,
        slip,
        point_slip: slip - tangential(&unseen),
    };
    dynamics.add_force(station, &point, &resolved.force);
    resolved
}

/// Resolves every contact in turn (each sees the forces of the ones before it), appending the
/// outcomes to `out`.
pub fn resolve_all(
    contacts: &[SlipFriction],
    dynamics: &mut dyn PointImpulse,
    out: &mut Vec<SlipOutcome>,
) {
    for c in contacts {
        out.push(resolve(c, Some(&mut *dynamics)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn contact(model: FrictionModel) -> SlipFriction {
        SlipFriction {
            pair: RubPair::Casing,
            station: Station::Disc,
            point: V3::new(0.0375, 0.0, 0.28),
            normal: V3::x(),
            limit: 0.2 * 6.0e4,
            slip_velocity: 1.0e-3,
            model,
            slip: V3::new(0.0, 2.0, 0.1),
            transport: V3::zeros(),
        }
    }

    /// A point mass m at the contact: K = (h/m) 1. The root satisfies the implicit law to
    /// rounding, slides with the full μF_N when the step cannot stop it, and stops to within the
    /// regularisation when it can.
    #[test]
    fn the_implicit_law_holds_at_the_root() {
        for model in [FrictionModel::Coulomb, FrictionModel::Paper] {
            let c = contact(model);
            let k = Matrix2::identity() * (1.25e-5 / 1.2);
            // Sliding fast: the step cannot stop it (K μF_N = 0.125 m/s < 2 m/s).
            let v = Vector2::new(2.0, 0.5);
            let u = solve_slip(&c, v, k);
            let res = u - v - k * c.law(&u);
            assert!(res.norm() < 1e-12, "{model:?}: residual {res}");
            assert!(u.x > 1.8 && u.x < 2.0 && u.y > 0.3 && u.y < 0.5, "{u}");
            // Slow: the step stops it (v = 0.05 m/s < 0.125 m/s), the slip ends within v_s·(v/Kμ F_N).
            let v = Vector2::new(0.05, -0.02);
            let u = solve_slip(&c, v, k);
            let res = u - v - k * c.law(&u);
            assert!(res.norm() < 1e-12, "{model:?}: residual {res}");
            assert!(u.norm() < 1e-3, "{model:?}: {u}");
            // Friction opposes the final slip.
            assert!(c.law(&u).dot(&u) < 0.0);
        }
    }

    /// An anisotropic, stiff response (10⁴ times the law's own scale) still converges.
    #[test]
    fn a_stiff_anisotropic_response_converges() {
        let c = contact(FrictionModel::Coulomb);
        let k = Matrix2::new(3.0, 0.4, 0.4, 0.5) * 1e-5;
        for v in [
            Vector2::new(1e-6, 0.0),
            Vector2::new(-0.3, 0.2),
            Vector2::new(7.0, -1.0),
        ] {
            let u = solve_slip(&c, v, k);
            let res = u - v - k * c.law(&u);
            assert!(res.norm() < 1e-12 * (1.0 + v.norm()), "{v}: residual {res}");
        }
    }
}
