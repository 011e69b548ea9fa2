//! The articulated solver's point motion for the velocity-level contact friction
//! (`forces::slip_friction`).

use super::{ArticulatedShaft, Force, Motion, V3};
use crate::forces::PointImpulse;
use crate::stations::Station;

impl ArticulatedShaft {
    /// The world velocity of link k's point `r` (its frame) for a spatial motion `m` of the link.
    pub(super) fn point_motion(&self, k: usize, m: &Motion, r: &V3) -> V3 {
        self.links[k].world_from_body * (m.v + m.w.cross(r))
    }

    /// The body's frame turns with it over the step: the world velocity of link k's point `r`
    /// (its frame) changes by ω × v h besides the change of its body-frame components (the
    /// spatial acceleration) [m/s].
    pub(super) fn frame_turn(&self, k: usize, r: &V3) -> V3 {
        let l = &self.links[k];
        let now = l.vel.v + l.vel.w.cross(r);
        l.world_from_body * (l.vel.w.cross(&now) * self.h)
    }

    /// Link k's point at the world point `point`, in the link's frame \[m\].
    pub(super) fn local_point(&self, k: usize, point: &V3) -> V3 {
        let l = &self.links[k];
        l.world_from_body.tr_mul(&(point - l.origin_in_world))
    }

    /// Takes the step's resolved contact forces into its joint and body accelerations: one pass
    /// for all of them (no velocity terms, base and a prescribed motor at rest).
    pub(super) fn apply_contact_forces(&mut self) {
        if !self.contact_pending {
            return;
        }
        let mut pass = std::mem::take(&mut self.unit);
        pass.u.fill(V3::zeros());
        for (pa, load) in pass.pa.iter_mut().zip(&self.contact_load) {
            *pa = Force {
                n: -load.n,
                f: -load.f,
            };
        }
        let held = self.layout.prescribed.then_some(0.0);
        let last = self.links.len() - 1;
        self.solve(&mut pass, Motion::default(), held, false, last);
        for ((q, l), r) in self
            .free
            .qdd
            .iter_mut()
            .zip(&mut self.load_qdd)
            .zip(&pass.qdd)
        {
            *q += r;
            *l += r;
        }
        for (a, r) in self.free.acc.iter_mut().zip(&pass.acc) {
            *a = a.add(r);
        }
        self.unit = pass;
        self.contact_pending = false;
    }

    /// The body acceleration of link k from the contact forces resolved so far in the step: one
    /// pass down to the deepest link that carries one of them or k (exact: no load below it).
    fn contact_motion(&mut self, k: usize) -> Motion {
        let last = self.contact_deepest.max(k);
        let mut pass = std::mem::take(&mut self.unit);
        pass.u[..=last].fill(V3::zeros());
        for (pa, load) in pass.pa[..=last].iter_mut().zip(&self.contact_load) {
            *pa = Force {
                n: -load.n,
                f: -load.f,
            };
        }
        let held = self.layout.prescribed.then_some(0.0);
        self.solve(&mut pass, Motion::default(), held, false, last);
        let a = pass.acc[k];
        self.unit = pass;
        a
    }
}

/// The articulated solver's point motion: the step's free accelerations (`begin_step`, the first
/// pass: velocity-product terms at the step's start) and the
/// contact forces resolved so far (one pass down to the deepest link they or the point load: exact)
/// give the predicted velocity, a unit load at the point its response (the articulated inertias of
/// the step, no velocity terms, base and a prescribed motor at rest; solved down to the point's
/// link only, exact for a load there), and the resolved forces go into the step together
/// (`apply_contact_forces`). Each contact thus sees the ones before it exactly, and every
/// friction impulse dissipates.
impl PointImpulse for ArticulatedShaft {
    fn predicted_velocity(&mut self, station: Station, point: &V3) -> V3 {
        let k = self.station_link(station);
        let r = self.local_point(k, point);
        let mut a = self.free.acc[k];
        if self.contact_pending {
            a = a.add(&self.contact_motion(k));
        }
        let l = &self.links[k];
        let m = Motion {
            w: l.vel.w + a.w * self.h,
            v: l.vel.v + a.v * self.h,
        };
        // The passes accelerate the base upward at g in place of gravity: every body's spatial
        // acceleration carries that uniform g, which the world velocity does not.
        self.point_motion(k, &m, &r) + self.frame_turn(k, &r)
            - V3::new(0.0, 0.0, self.layout.gravity * self.h)
    }

    fn velocity_per_force(&mut self, station: Station, point: &V3, dirs: &[V3; 2]) -> [V3; 2] {
        let k = self.station_link(station);
        let r = self.local_point(k, point);
        let held = self.layout.prescribed.then_some(0.0);
        let mut out = [V3::zeros(); 2];
        for (i, d) in dirs.iter().enumerate() {
            let mut pass = std::mem::take(&mut self.point_units[i]);
            pass.pa[..=k].fill(Force::default());
            pass.u[..=k].fill(V3::zeros());
            let f = self.links[k].world_from_body.tr_mul(d);
            pass.pa[k] = Force {
                n: -r.cross(&f),
                f: -f,
            };
            self.solve(&mut pass, Motion::default(), held, false, k);
            let a = pass.acc[k];
            out[i] = self.point_motion(
                k,
                &Motion {
                    w: a.w * self.h,
                    v: a.v * self.h,
                },
                &r,
            );
            self.point_units[i] = pass;
        }
        out
    }

    fn kinematic_part(&mut self, station: Station, point: &V3) -> V3 {
        let k = self.station_link(station);
        let r = self.local_point(k, point);
        let c = self.velocity_product[k];
        let h = self.h;
        let product = self.point_motion(
            k,
            &Motion {
                w: c.w * h,
                v: c.v * h,
            },
            &r,
        );
        self.frame_turn(k, &r) + product
    }

    fn add_force(&mut self, station: Station, point: &V3, force: &V3) {
        let k = self.station_link(station);
        let r = self.local_point(k, point);
        let f = self.links[k].world_from_body.tr_mul(force);
        let load = &mut self.contact_load[k];
        *load = load.add(&Force { n: r.cross(&f), f });
        self.contact_deepest = self.contact_deepest.max(k);
        self.contact_pending = true;
    }
}
