//! The chain's response to a pair of unit loads at one point, side by side: the velocity-level
//! friction's `PointImpulse::velocity_per_force` asks for two tangent directions at every
//! contact. Both loads meet the same articulated inertias, so one traversal carries both: each
//! 3-vector of `solve` is a 2×3 matrix here, one row per lane, so that a product with a link's
//! 3×3 block, M x for both lanes, is X Mᵀ, whose columns pair the lanes' components (two-wide
//! vector arithmetic on them). No velocity terms, the base at rest, a prescribed motor held: the
//! response to the loads alone.

use super::*;
use nalgebra::{Matrix2, Matrix2x3, Vector2};

/// Two lanes of a 3-vector, one per row.
pub(super) type Lanes = Matrix2x3<f64>;

/// The two unit loads' bias forces and responses by link: the moment and force of the bias
/// forces, the joint forces (a one-DoF joint's in column z), the joint accelerations (likewise) and
/// the bodies' spatial accelerations, angular and linear, in the links' frames.
#[derive(Clone, Debug, Default)]
pub(super) struct UnitPair {
    pub(super) pa_n: Vec<Lanes>,
    pub(super) pa_f: Vec<Lanes>,
    pub(super) u: Vec<Lanes>,
    pub(super) qdd: Vec<Lanes>,
    pub(super) acc_w: Vec<Lanes>,
    pub(super) acc_v: Vec<Lanes>,
}

impl UnitPair {
    pub(super) fn new(links: usize) -> Self {
        let zero = vec![Lanes::zeros(); links];
        UnitPair {
            pa_n: zero.clone(),
            pa_f: zero.clone(),
            u: zero.clone(),
            qdd: zero.clone(),
            acc_w: zero.clone(),
            acc_v: zero,
        }
    }
}

/// w × r for r = (0, 0, z), lane by lane.
#[inline(always)]
fn cross_z(w: &Lanes, z: f64) -> Lanes {
    let mut out = Lanes::zeros();
    out.set_column(0, &(w.column(1) * z));
    out.set_column(1, &(-w.column(0) * z));
    out
}

/// M x for both lanes of x.
#[inline(always)]
fn mul(m: &M3, x: &Lanes) -> Lanes {
    x * m.transpose()
}

/// Mᵀ x for both lanes of x.
#[inline(always)]
fn tr_mul(m: &M3, x: &Lanes) -> Lanes {
    x * m
}

/// The 3-vector v times each lane's scalar in x.
#[inline(always)]
fn outer(v: &V3, x: &Vector2<f64>) -> Lanes {
    x * v.transpose()
}

/// The lanes of a one-DoF joint: each lane's scalar x in the z column.
#[inline(always)]
fn in_z(x: &Vector2<f64>) -> Lanes {
    let mut out = Lanes::zeros();
    out.set_column(2, x);
    out
}

impl ArticulatedShaft {
    /// `solve` for the two unit loads in `pair.pa_*` (on link `loaded` only), lane by lane: the
    /// bias pass from `loaded` up, pass 3 down the whole chain.
    pub(super) fn solve_units(&self, pair: &mut UnitPair, loaded: usize) {
        let held = self.layout.prescribed;
        pair.u[loaded + 1..].fill(Lanes::zeros());
        for k in (0..=loaded).rev() {
            let l = &self.links[k];
            let (pn, pf) = (pair.pa_n[k], pair.pa_f[k]);
            let (cn, cf) = match k {
                LATERAL => {
                    let mut u = -pf;
                    u.set_column(2, &Vector2::zeros());
                    pair.u[k] = u;
                    continue;
                }
                MOTOR => {
                    let m = &self.motor_solve;
                    let u = -pn.column(2);
                    pair.u[k] = in_z(&u);
                    if self.layout.top_bearing.is_none() {
                        continue;
                    }
                    // Prescribed: held, its whole inertia carried up.
                    let x = if held { Vector2::zeros() } else { u / m.d };
                    (outer(&m.big_u.n, &x), outer(&m.big_u.f, &x))
                }
                SLIDE => {
                    let m = &self.slide_solve;
                    let u = -pf.column(2);
                    pair.u[k] = in_z(&u);
                    let x = u / m.d;
                    (outer(&m.big_u.n, &x), outer(&m.big_u.f, &x))
                }
                _ => {
                    let sv = &self.spherical[k];
                    let u = -pn;
                    pair.u[k] = u;
                    let x = mul(&sv.d_inv, &u);
                    (mul(&sv.ua, &x), mul(&sv.ud, &x))
                }
            };
            // The reduced bias force seen in the parent's frame (`Placement::force_to_parent`).
            let (n, f) = (pn + cn, pf + cf);
            let e = &l.placement.e;
            let fp = mul(e, &f);
            let np = mul(e, &n) - cross_z(&fp, l.placement.rz);
            pair.pa_n[k - 1] += np;
            pair.pa_f[k - 1] += fp;
        }
        let (mut parent_w, mut parent_v) = (Lanes::zeros(), Lanes::zeros());
        for k in 0..self.links.len() {
            let l = &self.links[k];
            // The parent's motion seen in the child's frame (`Placement::motion_to_child`).
            let e = &l.placement.e;
            let mut w = tr_mul(e, &parent_w);
            let mut v = tr_mul(e, &(parent_v + cross_z(&parent_w, l.placement.rz)));
            let u = pair.u[k];
            // Each lane's Sᵀ I^A a for a one-DoF joint's row `row`.
            let along = |row: &Force, w: &Lanes, v: &Lanes| w * row.n + v * row.f;
            let qdd = match k {
                LATERAL => match self.layout.top_bearing {
                    Some(_) => {
                        let m = &self.lateral_solve;
                        let rhs = Matrix2::from_columns(&[
                            u.column(0) - along(&m.rows[0], &w, &v),
                            u.column(1) - along(&m.rows[1], &w, &v),
                        ]);
                        // Each lane's (q_x, q_y) = D⁻¹ (u − r), as rows.
                        let q = rhs * m.d_inv.transpose();
                        let mut qdd = Lanes::zeros();
                        qdd.set_column(0, &q.column(0));
                        qdd.set_column(1, &q.column(1));
                        v += qdd;
                        qdd
                    }
                    None => Lanes::zeros(),
                },
                MOTOR => {
                    let m = &self.motor_solve;
                    let q = if held {
                        Vector2::zeros()
                    } else {
                        (u.column(2) - along(&m.row, &w, &v)) / m.d
                    };
                    let qdd = in_z(&q);
                    w += qdd;
                    qdd
                }
                SLIDE => {
                    let m = &self.slide_solve;
                    let qdd = in_z(&((u.column(2) - along(&m.row, &w, &v)) / m.d));
                    v += qdd;
                    qdd
                }
                _ => {
                    let sv = &self.spherical[k];
                    let qdd = mul(&sv.d_inv, &(u - (mul(&l.ia.a, &w) + mul(&l.ia.b, &v))));
                    w += qdd;
                    qdd
                }
            };
            pair.qdd[k] = qdd;
            pair.acc_w[k] = w;
            pair.acc_v[k] = v;
            parent_w = w;
            parent_v = v;
        }
    }
}
