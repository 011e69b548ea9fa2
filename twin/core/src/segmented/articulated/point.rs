//! The articulated solver's point motion for the velocity-level contact friction
//! (`forces::slip_friction`).

use super::passes::add_load;
use super::units::Lanes;
use super::{ArticulatedShaft, Motion, V3};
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

    /// Takes the step's resolved contact forces into its joint and body accelerations (their
    /// accumulated responses: no pass).
    pub(super) fn apply_contact_forces(&mut self) {
        if !self.contact_pending {
            return;
        }
        add_load(&mut self.free, &mut self.load_qdd, &self.contact_qdd, 1.0);
        for (a, r) in self.free.acc.iter_mut().zip(&self.contact_acc) {
            *a = a.add(r);
        }
        self.contact_pending = false;
    }

    /// The response of every link to unit forces along each of the world directions `dirs` at
    /// link k's point `r` (its frame), into `point_units` (no velocity terms, base and a
    /// prescribed motor at rest): the bias pass from k up (nothing below k is loaded), pass 3
    /// down the whole chain, both directions in one traversal (`units`).
    fn unit_responses(&mut self, k: usize, r: &V3, dirs: &[V3; 2]) {
        let mut pair = std::mem::take(&mut self.point_units);
        pair.pa_n[..k].fill(Lanes::zeros());
        pair.pa_f[..k].fill(Lanes::zeros());
        let e = &self.links[k].world_from_body;
        for (i, d) in dirs.iter().enumerate() {
            let f = e.tr_mul(d);
            pair.pa_n[k].set_row(i, &(-r.cross(&f)).transpose());
            pair.pa_f[k].set_row(i, &(-f).transpose());
        }
        self.solve_units(&mut pair, k);
        self.point_units = pair;
        self.unit_at = Some((k, *r, *dirs));
    }
}

/// The articulated solver's point motion: the step's free accelerations (`begin_step`, the first
/// pass: velocity-product terms at the step's start) and the responses to the contact forces
/// resolved so far give the predicted velocity; unit loads at the point give its response (the
/// articulated inertias of the step, no velocity terms, base and a prescribed motor at rest; the
/// bias pass from the point's link up, pass 3 down the whole chain); the force resolved there is
/// the unit responses' combination, added to the step's contact responses (linear in the loads:
/// no further pass), which `apply_contact_forces` takes into the step. Each contact thus sees the
/// ones before it exactly, and every friction impulse dissipates.
impl PointImpulse for ArticulatedShaft {
    fn predicted_velocity(&mut self, station: Station, point: &V3) -> V3 {
        let k = self.station_link(station);
        let r = self.local_point(k, point);
        let mut a = self.free.acc[k];
        if self.contact_pending {
            a = a.add(&self.contact_acc[k]);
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
        self.unit_responses(k, &r, dirs);
        let h = self.h;
        let units = &self.point_units;
        [0, 1].map(|i| {
            let (w, v) = (
                units.acc_w[k].row(i).transpose(),
                units.acc_v[k].row(i).transpose(),
            );
            self.point_motion(k, &Motion { w: w * h, v: v * h }, &r)
        })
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
        // The force lies in the span of the last unit responses' directions when it is at their
        // point (`PointImpulse`); elsewhere the point's own responses first.
        let dirs = match self.unit_at {
            Some((link, at, dirs)) if link == k && (at - r).norm() <= 1e-12 => dirs,
            _ => {
                let n = force.try_normalize(0.0).unwrap_or_else(V3::x);
                let other = n.cross(&V3::z()).try_normalize(1e-9).unwrap_or_else(V3::y);
                let dirs = [n, other];
                self.unit_responses(k, &r, &dirs);
                dirs
            }
        };
        let c = nalgebra::Vector2::new(force.dot(&dirs[0]), force.dot(&dirs[1]));
        let units = &self.point_units;
        for (((q, a), q_unit), (w_unit, v_unit)) in self
            .contact_qdd
            .iter_mut()
            .zip(self.contact_acc.iter_mut())
            .zip(&units.qdd)
            .zip(units.acc_w.iter().zip(&units.acc_v))
        {
            *q += q_unit.tr_mul(&c);
            a.w += w_unit.tr_mul(&c);
            a.v += v_unit.tr_mul(&c);
        }
        self.contact_pending = true;
    }
}
