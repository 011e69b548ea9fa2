//! The articulated solver as the run loop's `SegmentedDynamics`: state in and out, energy,
//! dissipation, loads, the bit's exact stop and the step.

use super::passes::add_load;
use super::*;

impl SegmentedDynamics for ArticulatedShaft {
    fn shaft_mass(&self) -> f64 {
        self.layout.shaft_mass()
    }

    fn set_state(&mut self, q: &LumpedState) -> Result<()> {
        let start: JointStart = self.layout.joint_start(q);
        self.theta = start.theta;
        self.theta_rate = start.theta_rate;
        self.axial = start.axial;
        self.axial_rate = start.axial_rate;
        self.lateral = [0.0; 2];
        self.lateral_rate = [0.0; 2];
        for s in 0..self.layout.segments {
            let [x, y, z] = start.rotation[s];
            self.joint_rotation[s] = UnitQuaternion::from_scaled_axis(V3::new(x, y, z));
            let [x, y, z] = start.rate[s];
            self.joint_rate[s] = V3::new(x, y, z);
        }
        self.forward();
        Ok(())
    }

    fn kinematics(&self, out: &mut StationSet) {
        let lay = &self.layout;
        let ell = lay.inertia.length;
        let ([x, y], [vx, vy]) = (self.lateral, self.lateral_rate);
        out[Station::Motor as usize] = StationKinematics {
            position: V3::new(x, y, lay.length),
            velocity: V3::new(vx, vy, 0.0),
            angle: self.theta,
            spin_rate: self.theta_rate,
            tilt: [0.0; 2],
            tilt_rate: [0.0; 2],
        };
        let dp = lay.disc_point;
        out[Station::Disc as usize] = self.point_kinematics(
            self.link_of(dp.segment),
            V3::new(0.0, 0.0, dp.height - ell),
            self.spin_angle(dp.segment),
        );
        let rp = lay.rub_screw_point;
        out[Station::RubScrew as usize] = self.point_kinematics(
            self.link_of(rp.segment),
            V3::new(0.0, 0.0, rp.height - ell),
            self.spin_angle(rp.segment),
        );
        out[Station::Bit as usize] =
            self.point_kinematics(self.link_of(0), V3::new(0.0, 0.0, -ell), self.spin_angle(0));
    }

    fn nodes(&self, out: &mut Vec<[f64; 3]>) {
        out.clear();
        let bottom = V3::new(0.0, 0.0, -self.layout.inertia.length);
        for s in 0..self.layout.segments {
            let l = &self.links[self.link_of(s)];
            let p = l.origin_in_world + l.world_from_body * bottom;
            out.push([p.x, p.y, p.z]);
        }
        let p = self.links[TOP].origin_in_world;
        out.push([p.x, p.y, p.z]);
    }

    fn energy(&self) -> f64 {
        let lay = &self.layout;
        let ell = lay.inertia.length;
        let mut energy = 0.5 * (-lay.added_total()) * self.axial_rate * self.axial_rate
            + 0.5 * lay.axial * self.axial * self.axial;
        if let Some(b) = &lay.top_bearing {
            let [x, y] = self.lateral;
            energy += 0.5 * (b.stiffness[0] * x * x + b.stiffness[1] * y * y);
        }
        for l in &self.links {
            energy += 0.5 * l.vel.dot(&l.inertia.mul(&l.vel));
        }
        let g = lay.gravity;
        for s in 0..lay.segments {
            let l = &self.links[self.link_of(s)];
            let com = l.origin_in_world + l.world_from_body * V3::new(0.0, 0.0, -0.5 * ell);
            energy += lay.inertia.mass * g * com.z;
            let theta = self.joint_log[s];
            energy += 0.5 * lay.joint_torsion(s).0 * theta.z * theta.z;
        }
        let kinks: Vec<[f64; 2]> = self.joint_log[..self.bend_kink.len()]
            .iter()
            .map(|t| [t.x, t.y])
            .collect();
        energy += lay.bending_moments(&kinks, &mut vec![[0.0; 2]; kinks.len()]);
        let l = &self.links[self.link_of(lay.disc_point.segment)];
        let com = l.origin_in_world + l.world_from_body * self.disc_com_local();
        energy + lay.disc_mass() * g * com.z
    }

    fn dissipation(&self) -> f64 {
        let lay = &self.layout;
        let ell = lay.inertia.length;
        let lateral = |k: usize, local: V3, mass: f64| {
            let l = &self.links[k];
            let v = l.world_from_body * (l.vel.v + l.vel.w.cross(&local));
            lay.lateral_alpha * mass * (v.x * v.x + v.y * v.y)
        };
        let mut power = lay.axial_damping * self.axial_rate * self.axial_rate;
        if let Some(b) = &lay.top_bearing {
            let [vx, vy] = self.lateral_rate;
            power += b.damping[0] * vx * vx + b.damping[1] * vy * vy;
        }
        for s in 0..lay.segments {
            power += lateral(
                self.link_of(s),
                V3::new(0.0, 0.0, -0.5 * ell),
                lay.inertia.mass,
            );
            let w = self.joint_rate[s];
            if lay.bends(s) {
                power += lay.bending_damping * (w.x * w.x + w.y * w.y);
            }
            power += lay.joint_torsion(s).1 * w.z * w.z;
        }

        power
            + lateral(
                self.link_of(lay.disc_point.segment),
                self.disc_com_local(),
                lay.disc_mass(),
            )
    }

    fn step_drive_work(&self) -> Option<f64> {
        self.step_drive_work
    }

    fn apply(&mut self, stations: &StationSet, wrenches: &WrenchSet) {
        let ell = self.layout.inertia.length;
        for l in &mut self.links {
            l.ext = Force::default();
        }
        // Stationary lateral damping −α m v at each body's centre of mass; the added mass has no
        // weight: an upward m_a g holds it.
        for s in 0..self.layout.segments {
            let k = self.link_of(s);
            self.hold(
                k,
                V3::new(0.0, 0.0, -0.5 * ell),
                self.layout.inertia.mass,
                0.0,
            );
            let (m_a, h_a) = self.layout.added[s];
            if m_a > 0.0 {
                self.hold(k, V3::new(0.0, 0.0, h_a - ell), 0.0, m_a);
            }
        }
        let lay = &self.layout;
        let k_disc = self.link_of(lay.disc_point.segment);
        let (m_a, h_a) = lay.added[lay.segments];
        let disc_added_at = V3::new(0.0, 0.0, lay.disc_point.height - ell + h_a);
        let rub_link = self.link_of(lay.rub_screw_point.segment);
        self.hold(k_disc, self.disc_com_local(), self.layout.disc_mass(), 0.0);
        if m_a > 0.0 {
            self.hold(k_disc, disc_added_at, 0.0, m_a);
        }
        let carriers = [
            (Station::Motor, MOTOR),
            (Station::Disc, k_disc),
            (Station::RubScrew, rub_link),
            (Station::Bit, self.link_of(0)),
        ];
        for (station, k) in carriers {
            let (at, w) = (&stations[station as usize], &wrenches[station as usize]);
            self.push_world(k, &at.position, &w.force, &w.torque);
        }
    }

    fn begin_step(&mut self, theta_next: Option<f64>, dt: f64) -> Result<()> {
        self.free_motion(self.motor_acc(theta_next, dt), dt)?;
        self.contact_qdd.fill(V3::zeros());
        self.contact_acc.fill(Motion::default());
        self.contact_pending = false;
        self.unit_at = None;
        self.h = dt;
        self.prepared = true;
        Ok(())
    }

    fn exact_spin_friction(&self) -> bool {
        true
    }

    /// The free accelerations, and the response to a unit torque about the station body's axis
    /// (same articulated inertias, no velocity terms, base at rest, a prescribed motor held):
    /// their spin accelerations give `resolve` its free acceleration and gain; the step then
    /// moves with the free accelerations plus the friction torque times the response.
    fn hold_spin(
        &mut self,
        friction: &SpinFriction,
        theta_next: Option<f64>,
        dt: f64,
    ) -> Result<FrictionOutcome> {
        let motor_acc = self.motor_acc(theta_next, dt);
        if !self.prepared {
            self.free_motion(motor_acc, dt)?;
        }
        self.apply_contact_forces();
        let ks = self.station_link(friction.station);
        let mut unit = std::mem::take(&mut self.unit);
        unit.pa.fill(Force::default());
        unit.u.fill(V3::zeros());
        unit.pa[ks].n = -V3::z();
        self.solve(&mut unit, Motion::default(), motor_acc.map(|_| 0.0), false);
        let speed = self.links[ks].vel.w.z;
        let free_acc = self.free.acc[ks].w.z;
        let gain = unit.acc[ks].w.z;
        let outcome = spin_friction::resolve(friction, speed, free_acc, gain, Some(dt));
        add_load(
            &mut self.free,
            &mut self.load_qdd,
            &unit.qdd,
            outcome.torque,
        );
        self.unit = unit;
        self.prepared = true;
        Ok(outcome)
    }

    fn step(&mut self, theta_next: Option<f64>, dt: f64) -> Result<()> {
        if !self.prepared {
            self.free_motion(self.motor_acc(theta_next, dt), dt)?;
        }
        self.apply_contact_forces();
        self.prepared = false;
        let theta_rate0 = self.theta_rate;
        let top = self.layout.segments - 1;
        let twist0 = self.joint_log[top].z;
        let motor_acc = self.motor_acc(theta_next, dt);
        self.midpoint_pass(motor_acc, dt);
        self.integrate(theta_next, dt);
        // A prescribed motor's torque in this step: J_M θ̈ against the top joint's torsion as the
        // step took it (the spring and damper on the end rate).
        self.step_drive_work = motor_acc.map(|alpha| {
            let lay = &self.layout;
            let (k_t, c_t) = lay.joint_torsion(top);
            let rate1 = self.joint_rate[top].z;
            let torque =
                lay.motor_inertia * alpha - k_t * twist0 - step_damping(k_t, c_t, dt) * rate1;
            torque * 0.5 * (theta_rate0 + self.theta_rate) * dt
        });
        Ok(())
    }

    fn motor_torque_to_hold(&self, alpha: f64) -> f64 {
        let lay = &self.layout;
        let top = lay.segments - 1;
        let twist = self.joint_log[top].z;
        let rate = self.joint_rate[top].z;
        let (k_t, c_t) = lay.joint_torsion(top);
        lay.motor_inertia * alpha - k_t * twist - c_t * rate
    }
}
