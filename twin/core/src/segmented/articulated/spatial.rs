//! Spatial algebra of the articulated solver (Featherstone's notation, 3×3 blocks): motion and
//! force vectors in a body's frame, spatial inertias by blocks, and the placement of a body's
//! frame in its parent's with the transforms it induces.

use super::{M3, V3};
use nalgebra::{Quaternion, UnitQuaternion};

/// A spatial motion vector in a body's frame: angular velocity ω [rad/s] and the velocity of the
/// frame's origin v [m/s] (or their rates).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Motion {
    pub(super) w: V3,
    pub(super) v: V3,
}

/// A spatial force in a body's frame: the moment about the frame's origin n [N m] and the force
/// f \[N\].
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Force {
    pub(super) n: V3,
    pub(super) f: V3,
}

impl Motion {
    /// The motion cross product self ×m m.
    #[inline]
    pub(super) fn cross(&self, m: &Motion) -> Motion {
        Motion {
            w: self.w.cross(&m.w),
            v: self.w.cross(&m.v) + self.v.cross(&m.w),
        }
    }

    /// The force cross product self ×* f.
    #[inline]
    pub(super) fn cross_force(&self, f: &Force) -> Force {
        Force {
            n: self.w.cross(&f.n) + self.v.cross(&f.f),
            f: self.w.cross(&f.f),
        }
    }

    /// The power of a force on this motion \[W\].
    #[inline]
    pub(super) fn dot(&self, f: &Force) -> f64 {
        self.w.dot(&f.n) + self.v.dot(&f.f)
    }

    #[inline]
    pub(super) fn add(&self, m: &Motion) -> Motion {
        Motion {
            w: self.w + m.w,
            v: self.v + m.v,
        }
    }
}

impl Force {
    #[inline]
    pub(super) fn add(&self, f: &Force) -> Force {
        Force {
            n: self.n + f.n,
            f: self.f + f.f,
        }
    }
}

/// A (possibly articulated) spatial inertia about a frame's origin, in that frame, by blocks:
/// [n; f] = [A B; D C] [ω; v] ([kg m²], [kg m], [kg m], \[kg\]). A rigid body's is symmetric
/// (D = Bᵀ, A and C symmetric), and so is every articulated inertia the chain builds from them
/// (sums, moves to a parent, reductions across a joint with a symmetric joint-space inertia):
/// the moves and the spherical reduction take D as Bᵀ rather than computing it.
#[derive(Clone, Copy, Debug)]
pub(super) struct Inertia {
    pub(super) a: M3,
    pub(super) b: M3,
    pub(super) d: M3,
    pub(super) c: M3,
}

impl Inertia {
    #[inline]
    pub(super) fn zero() -> Self {
        Inertia {
            a: M3::zeros(),
            b: M3::zeros(),
            d: M3::zeros(),
            c: M3::zeros(),
        }
    }

    /// A rigid body of `mass` \[kg\] with its centre of mass at `com` \[m\] and its inertia about the
    /// centre of mass `inertia` [kg m²]: A = I_c − m [c]×², B = m [c]×, C = m 1.
    #[inline]
    pub(super) fn rigid(mass: f64, com: V3, inertia: M3) -> Self {
        let cx = com.cross_matrix();
        Inertia {
            a: inertia - mass * cx * cx,
            b: mass * cx,
            d: -mass * cx,
            c: M3::identity() * mass,
        }
    }

    #[inline]
    pub(super) fn add(&self, i: &Inertia) -> Inertia {
        Inertia {
            a: self.a + i.a,
            b: self.b + i.b,
            d: self.d + i.d,
            c: self.c + i.c,
        }
    }

    #[inline(always)]
    pub(super) fn mul(&self, m: &Motion) -> Force {
        Force {
            n: self.a * m.w + self.b * m.v,
            f: self.d * m.w + self.c * m.v,
        }
    }

    /// Iᵀ m: the row Sᵀ I of a joint axis m, as a force-shaped vector.
    #[inline]
    pub(super) fn tr_mul(&self, m: &Motion) -> Force {
        Force {
            n: self.a.tr_mul(&m.w) + self.d.tr_mul(&m.v),
            f: self.b.tr_mul(&m.w) + self.c.tr_mul(&m.v),
        }
    }
}

/// Where a body's frame sits in its parent's: `e` = parent_from_child rotation, the child's
/// origin at (0, 0, `rz`) in the parent's frame \[m\]. Every origin of the chain lies on its
/// parent's z axis (the motor at z = L, the slide at Z, each segment's top node ℓ below its
/// parent's), which makes the cross products with r a few multiplications.
#[derive(Clone, Copy, Debug)]
pub(super) struct Placement {
    pub(super) e: M3,
    pub(super) rz: f64,
}

/// [r]× M for r = (0, 0, z).
#[inline]
pub(super) fn rx_mul(z: f64, m: &M3) -> M3 {
    M3::new(
        -z * m[(1, 0)],
        -z * m[(1, 1)],
        -z * m[(1, 2)],
        z * m[(0, 0)],
        z * m[(0, 1)],
        z * m[(0, 2)],
        0.0,
        0.0,
        0.0,
    )
}

/// M [r]× for r = (0, 0, z).
#[inline]
pub(super) fn mul_rx(z: f64, m: &M3) -> M3 {
    M3::new(
        z * m[(0, 1)],
        -z * m[(0, 0)],
        0.0,
        z * m[(1, 1)],
        -z * m[(1, 0)],
        0.0,
        z * m[(2, 1)],
        -z * m[(2, 0)],
        0.0,
    )
}

impl Placement {
    /// w × r for r = (0, 0, rz).
    #[inline]
    pub(super) fn cross_r(&self, w: &V3) -> V3 {
        V3::new(w.y * self.rz, -w.x * self.rz, 0.0)
    }

    /// A parent's motion seen in the child's frame.
    #[inline]
    pub(super) fn motion_to_child(&self, m: &Motion) -> Motion {
        Motion {
            w: self.e.tr_mul(&m.w),
            v: self.e.tr_mul(&(m.v + self.cross_r(&m.w))),
        }
    }

    /// A child's force seen in the parent's frame.
    #[inline]
    pub(super) fn force_to_parent(&self, f: &Force) -> Force {
        let fp = self.e * f.f;
        Force {
            n: self.e * f.n - self.cross_r(&fp),
            f: fp,
        }
    }

    /// A child's inertia seen in the parent's frame, Xᵀ I X: rotated into the parent's axes, then
    /// moved from the child's origin to the parent's: A' = A − B R + R D − R C R, B' = B + R C,
    /// D' = D − C R, C' = C with R = [r]×.
    #[inline]
    pub(super) fn inertia_to_parent(&self, i: &Inertia) -> Inertia {
        let rot = |m: &M3| self.e * m * self.e.transpose();
        // Symmetric (D = Bᵀ, as every inertia the chain builds): D' = B'ᵀ.
        let (a, b, c) = (rot(&i.a), rot(&i.b), rot(&i.c));
        let z = self.rz;
        if z == 0.0 {
            return Inertia {
                a,
                b,
                d: b.transpose(),
                c,
            };
        }
        let rc = rx_mul(z, &c);
        let b_moved = b + rc;
        Inertia {
            a: a - mul_rx(z, &b) + rx_mul(z, &b.transpose()) - mul_rx(z, &rc),
            b: b_moved,
            d: b_moved.transpose(),
            c,
        }
    }
}

/// The transposed inverse right Jacobian of SO(3) at the rotation vector θ applied to `g`:
/// J_r⁻ᵀ(θ) g = g − ½ θ × g + c(|θ|) θ × (θ × g), with c = 1/|θ|² − (1 + cos|θ|)/(2|θ| sin|θ|). A
/// joint turning at the body-frame rate ω has θ̇ = J_r⁻¹(θ) ω, so a potential V(θ) acts on ω with
/// the torque −J_r⁻ᵀ(θ) ∇V(θ) (which does work −V̇: conservative).
pub(super) fn right_jacobian_inverse_t_mul(theta: &V3, g: &V3) -> V3 {
    let phi2 = theta.norm_squared();
    // The series below 1e-4 rad² (|θ| < 0.01): its next term is φ⁴/30240, below 1e-12.
    let c = if phi2 < 1e-4 {
        1.0 / 12.0 + phi2 / 720.0
    } else {
        let phi = phi2.sqrt();
        1.0 / phi2 - (1.0 + phi.cos()) / (2.0 * phi * phi.sin())
    };
    let tg = theta.cross(g);
    g - tg * 0.5 + theta.cross(&tg) * c
}

/// Below this |θ|² \[rad²\] the exponential and logarithm of SO(3) take their series: the first
/// term left out is below 1e-27 of the result there (a joint's turn in a step, h|ω|, is ~2e-3
/// rad on the bench at 1600 rpm; its rotation ~1e-3 rad).
const SMALL_ANGLE2: f64 = 1e-6;

/// exp(θ) as a unit quaternion, the rotation by |θ| about θ (`UnitQuaternion::from_scaled_axis`
/// without the sine and cosine for a small turn): [cos(φ/2), sin(φ/2)/φ θ], φ = |θ|.
pub(super) fn quaternion_from_rotation_vector(theta: &V3) -> UnitQuaternion<f64> {
    let x2 = theta.norm_squared();
    if x2 >= SMALL_ANGLE2 {
        return UnitQuaternion::from_scaled_axis(*theta);
    }
    // cos(φ/2) and sin(φ/2)/φ by their Taylor series in φ² to φ⁶.
    let w = 1.0 - x2 / 8.0 * (1.0 - x2 / 48.0 * (1.0 - x2 / 120.0));
    let s = 0.5 * (1.0 - x2 / 24.0 * (1.0 - x2 / 80.0 * (1.0 - x2 / 168.0)));
    UnitQuaternion::new_unchecked(Quaternion::from_parts(w, theta * s))
}

/// log(q), the rotation vector θ of a unit quaternion q = [w, v] (`scaled_axis` without the
/// arctangent for a small rotation): θ = 2 atan2(|v|, w) v/|v| with w ≥ 0 (the shorter way).
pub(super) fn rotation_vector_from_quaternion(q: &UnitQuaternion<f64>) -> V3 {
    let (mut w, mut v) = (q.scalar(), q.vector().into_owned());
    if w < 0.0 {
        (w, v) = (-w, -v);
    }
    let v2 = v.norm_squared();
    // |θ|² = 4 atan²(|v|/w) ≈ 4 v²/w²: the series while that is small.
    if v2 >= 0.25 * SMALL_ANGLE2 * w * w {
        return q.scaled_axis();
    }
    // atan(x)/x = 1 − x²/3 + x⁴/5 − x⁶/7 with x = |v|/w.
    let x2 = v2 / (w * w);
    let ratio = 1.0 - x2 * (1.0 / 3.0 - x2 * (1.0 / 5.0 - x2 / 7.0));
    v * (2.0 * ratio / w)
}
