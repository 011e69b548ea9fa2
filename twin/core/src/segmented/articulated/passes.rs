//! The articulated-body algorithm's passes over the chain (RBDA, Featherstone 2008, Table 7.1):
//! pass 2's articulated inertias (`articulate`), the bias forces and pass 3 for a set of loads
//! (`solve`), and the step's two velocity passes (`free_motion` at the start's rates,
//! `midpoint_pass` at the midpoint's; module docs of `super`).

use super::*;

impl ArticulatedShaft {
    /// Pass 2, inertias (bottom to top): each joint's D (with its implicit dampers)
    /// and U, and each body's articulated inertia reduced across its joint, folded into its
    /// parent's. They depend on the positions only.
    pub(super) fn articulate(&mut self, h: f64) -> Result<()> {
        for l in self.links.iter_mut() {
            l.ia = l.inertia;
        }
        let lay = &self.layout;
        let n = lay.segments;
        for k in (0..self.links.len()).rev() {
            let (head, tail) = self.links.split_at_mut(k);
            let l = &mut tail[0];
            let reduced = match k {
                LATERAL => {
                    // The root: its two translations' D with the top bearing's implicit damper
                    // (pinned: locked, no solve).
                    if let Some(b) = &lay.top_bearing {
                        let big_u = LATERAL_AXES.map(|a| l.ia.mul(&a));
                        let mut d = nalgebra::Matrix2::zeros();
                        for (i, axis) in LATERAL_AXES.iter().enumerate() {
                            for (j, u) in big_u.iter().enumerate() {
                                d[(i, j)] = axis.dot(u);
                            }
                            d[(i, i)] += h * b.damping[i];
                        }
                        self.lateral_solve = LateralSolve {
                            d_inv: d
                                .try_inverse()
                                .ok_or(AssemblyError::SingularSegment { segment: n - 1 })?,
                            rows: LATERAL_AXES.map(|a| l.ia.tr_mul(&a)),
                        };
                    }
                    continue;
                }
                MOTOR => {
                    let big_u = l.ia.mul(&SPIN_AXIS);
                    self.motor_solve = AxisSolve {
                        big_u,
                        row: l.ia.tr_mul(&SPIN_AXIS),
                        d: SPIN_AXIS.dot(&big_u),
                    };
                    // Pinned at the top, the motor is the root: nothing to carry up.
                    if lay.top_bearing.is_none() {
                        continue;
                    }
                    // A prescribed motor carries its whole inertia up (its acceleration is
                    // given); a free one its inertia reduced across the spin.
                    if lay.prescribed {
                        l.ia
                    } else {
                        reduce_axis(&l.ia, &self.motor_solve)
                    }
                }
                SLIDE => {
                    let big_u = l.ia.mul(&SLIDE_AXIS);
                    let d = SLIDE_AXIS.dot(&big_u)
                        + h * step_damping(lay.axial, lay.axial_damping, h)
                        - lay.added_total();
                    let row = l.ia.tr_mul(&SLIDE_AXIS);
                    self.slide_solve = AxisSolve { big_u, row, d };
                    reduce_axis(&l.ia, &self.slide_solve)
                }
                _ => {
                    let s = n + TOP - 1 - k;
                    let c_b = if lay.bends(s) {
                        lay.bending_damping
                    } else {
                        0.0
                    };
                    let (k_t, c_t) = lay.joint_torsion(s);
                    let (ua, ud) = (l.ia.a, l.ia.d);
                    let implicit = V3::new(h * c_b, h * c_b, h * step_damping(k_t, c_t, h));
                    let d = ua + M3::from_diagonal(&implicit);
                    let d_inv = d
                        .try_inverse()
                        .ok_or(AssemblyError::SingularSegment { segment: s })?;
                    self.spherical[k] = SphericalSolve { d_inv, ua, ud };
                    reduce_spherical(&l.ia, &d_inv, &implicit)
                }
            };
            l.reduced = reduced;
            let folded = l.placement.inertia_to_parent(&reduced);
            let parent = &mut head[k - 1];
            parent.ia = parent.ia.add(&folded);
        }
        Ok(())
    }

    /// The joints' own forces of the step into `joint_force`: the springs at the start's
    /// positions and the dampers on the start's rates (the implicit ones as −c q̇), which both
    /// velocity passes take.
    fn joint_forces(&mut self, h: f64) {
        let lay = &self.layout;
        for (kink, log) in self.bend_kink.iter_mut().zip(&self.joint_log) {
            *kink = [log.x, log.y];
        }
        lay.bending_moments(&self.bend_kink, &mut self.bend_moment);
        for k in 0..self.links.len() {
            self.joint_force[k] = match k {
                LATERAL => match &lay.top_bearing {
                    Some(b) => {
                        let ([kx, ky], [cx, cy]) = (b.stiffness, b.damping);
                        let ([x, y], [vx, vy]) = (self.lateral, self.step_lateral_rate);
                        V3::new(-kx * x - cx * vx, -ky * y - cy * vy, 0.0)
                    }
                    None => V3::zeros(),
                },
                MOTOR => V3::zeros(),
                SLIDE => V3::new(
                    0.0,
                    0.0,
                    -lay.axial * self.axial
                        - step_damping(lay.axial, lay.axial_damping, h) * self.step_axial_rate,
                ),
                _ => {
                    let s = self.segment_of(k);
                    let theta = self.joint_log[s];
                    let rate = self.step_joint_rate[s];
                    let ([mx, my], c_b) = if lay.bends(s) {
                        (self.bend_moment[s], lay.bending_damping)
                    } else {
                        ([0.0; 2], 0.0)
                    };
                    let (k_t, c_t) = lay.joint_torsion(s);
                    // The springs' torque is the gradient of their energy (the bending and
                    // shear energy ½ φᵀC⁻¹φ of the kinks φ = (θx, θy), whose gradient is the
                    // moments M; ½k_t θz²) through the joint's rotation vector θ
                    // (conservative).
                    let spring =
                        -right_jacobian_inverse_t_mul(&theta, &V3::new(mx, my, k_t * theta.z));
                    spring
                        - V3::new(
                            c_b * rate.x,
                            c_b * rate.y,
                            step_damping(k_t, c_t, h) * rate.z,
                        )
                }
            };
        }
    }

    /// Pass 2, bias forces (bottom to top), then pass 3 (top to bottom): the joint accelerations
    /// for the loads in `pass` (u holding the joints' own forces on entry), the base accelerating
    /// at `base`, the motor at `motor_acc` when prescribed. `velocity`: whether the
    /// velocity-product terms count (not for the response to a unit load; a pair of unit loads
    /// at a point: `solve_units`).
    pub(super) fn solve(
        &self,
        pass: &mut Pass,
        base: Motion,
        motor_acc: Option<f64>,
        velocity: bool,
    ) {
        let last = self.links.len() - 1;
        for k in (0..=last).rev() {
            let l = &self.links[k];
            let pa = pass.pa[k];
            let (carried, u) = match k {
                LATERAL => {
                    let [rx, ry] = LATERAL_AXES.map(|a| a.dot(&pa));
                    pass.u[k] -= V3::new(rx, ry, 0.0);
                    continue;
                }
                MOTOR => {
                    let m = &self.motor_solve;
                    let u = pass.u[k].z - SPIN_AXIS.dot(&pa);
                    if self.layout.top_bearing.is_none() {
                        pass.u[k].z = u;
                        continue;
                    }
                    // Prescribed: the known acceleration's force, carried with the whole inertia.
                    let x = motor_acc.unwrap_or(u / m.d);
                    let carried = Force {
                        n: m.big_u.n * x,
                        f: m.big_u.f * x,
                    };
                    (carried, V3::new(0.0, 0.0, u))
                }
                SLIDE => {
                    let m = &self.slide_solve;
                    let u = pass.u[k].z - SLIDE_AXIS.dot(&pa);
                    let x = u / m.d;
                    let carried = Force {
                        n: m.big_u.n * x,
                        f: m.big_u.f * x,
                    };
                    (carried, V3::new(0.0, 0.0, u))
                }
                _ => {
                    let sv = &self.spherical[k];
                    let u = pass.u[k] - pa.n;
                    let x = sv.d_inv * u;
                    let carried = Force {
                        n: sv.ua * x,
                        f: sv.ud * x,
                    };
                    (carried, u)
                }
            };
            pass.u[k] = u;
            let pa_reduced = if velocity {
                pa.add(&l.reduced.mul(&l.bias_acc)).add(&carried)
            } else {
                pa.add(&carried)
            };
            let up = l.placement.force_to_parent(&pa_reduced);
            pass.pa[k - 1] = pass.pa[k - 1].add(&up);
        }
        let mut parent_acc = base;
        for k in 0..=last {
            let l = &self.links[k];
            let acc = if velocity {
                l.placement.motion_to_child(&parent_acc).add(&l.bias_acc)
            } else {
                l.placement.motion_to_child(&parent_acc)
            };
            // The joint acceleration (a one-DoF joint's in z) and the motion it adds, S' q̈.
            let axis = |axis: &Motion, q: f64| Motion {
                w: axis.w * q,
                v: axis.v * q,
            };
            let (qdd, joint) = match k {
                LATERAL => match self.layout.top_bearing {
                    Some(_) => {
                        let m = &self.lateral_solve;
                        let [rx, ry] = m.rows.map(|r| acc.dot(&r));
                        let u = pass.u[k];
                        let q = m.d_inv * nalgebra::Vector2::new(u.x - rx, u.y - ry);
                        let q = V3::new(q.x, q.y, 0.0);
                        (
                            q,
                            Motion {
                                w: V3::zeros(),
                                v: q,
                            },
                        )
                    }
                    None => (V3::zeros(), Motion::default()),
                },
                MOTOR => {
                    let m = &self.motor_solve;
                    let q = motor_acc.unwrap_or_else(|| (pass.u[k].z - acc.dot(&m.row)) / m.d);
                    (V3::new(0.0, 0.0, q), axis(&SPIN_AXIS, q))
                }
                SLIDE => {
                    let m = &self.slide_solve;
                    let q = (pass.u[k].z - acc.dot(&m.row)) / m.d;
                    (V3::new(0.0, 0.0, q), axis(&SLIDE_AXIS, q))
                }
                _ => {
                    let sv = &self.spherical[k];
                    let q = sv.d_inv * (pass.u[k] - (l.ia.a * acc.w + l.ia.b * acc.v));
                    let added = Motion {
                        w: q,
                        v: V3::zeros(),
                    };
                    (q, added)
                }
            };
            pass.qdd[k] = qdd;
            parent_acc = acc.add(&joint);
            pass.acc[k] = parent_acc;
        }
    }

    /// The first pass: the joint accelerations of the free motion (no resolved loads) for the
    /// step with the velocity-product terms at the step's start, into `self.free`; the
    /// velocity-level friction predicts from them. (The step's own pass: `midpoint_pass`.)
    pub(super) fn free_motion(&mut self, motor_acc: Option<f64>, h: f64) -> Result<()> {
        self.articulate(h)?;
        self.step_joint_rate.copy_from_slice(&self.joint_rate);
        self.step_axial_rate = self.axial_rate;
        self.step_lateral_rate = self.lateral_rate;
        self.step_theta_rate = self.theta_rate;
        self.joint_forces(h);
        self.velocity_pass(motor_acc);
        self.load_qdd.fill(V3::zeros());
        let mut parent = Motion::default();
        for (l, c) in self.links.iter().zip(self.velocity_product.iter_mut()) {
            *c = l.placement.motion_to_child(&parent).add(&l.bias_acc);
            parent = *c;
        }
        Ok(())
    }

    /// The second pass: the step's joint accelerations with the velocity-product terms at the
    /// midpoint rates q̇ + h q̈/2, q̈ the first pass's with the resolved loads (module docs), into
    /// `self.free`, the loads' accelerations added back. The joints' rates are the start's again
    /// after it, the bodies' velocities the midpoint's: only `integrate` may follow.
    pub(super) fn midpoint_pass(&mut self, motor_acc: Option<f64>, h: f64) {
        let half = 0.5 * h;
        for s in 0..self.layout.segments {
            let k = self.link_of(s);
            self.joint_rate[s] = self.step_joint_rate[s] + half * self.free.qdd[k];
        }
        self.axial_rate = self.step_axial_rate + half * self.free.qdd[SLIDE].z;
        let lateral = self.free.qdd[LATERAL];
        self.lateral_rate = [
            self.step_lateral_rate[0] + half * lateral.x,
            self.step_lateral_rate[1] + half * lateral.y,
        ];
        self.theta_rate = self.step_theta_rate + half * self.free.qdd[MOTOR].z;
        self.refresh_velocities();
        self.velocity_pass(motor_acc);
        for (q, r) in self.free.qdd.iter_mut().zip(&self.load_qdd) {
            *q += r;
        }
        // The start's rates back for the integration, whose `forward` refreshes the bodies'
        // velocities: until then `links[..].vel` hold the midpoint's.
        self.joint_rate.copy_from_slice(&self.step_joint_rate);
        self.axial_rate = self.step_axial_rate;
        self.lateral_rate = self.step_lateral_rate;
        self.theta_rate = self.step_theta_rate;
    }

    /// The free motion's loads and joint accelerations for the bodies' current velocities, into
    /// `self.free` (the articulated inertias of `articulate`).
    pub(super) fn velocity_pass(&mut self, motor_acc: Option<f64>) {
        let mut pass = std::mem::take(&mut self.free);
        // The bodies' bias forces v ×* I v − f_ext; the joints' own forces of the step.
        for (k, l) in self.links.iter().enumerate() {
            pass.pa[k] = l.vel.cross_force(&l.inertia.mul(&l.vel)).add(&Force {
                n: -l.ext.n,
                f: -l.ext.f,
            });
        }
        pass.u.copy_from_slice(&self.joint_force);
        let base = Motion {
            w: V3::zeros(),
            v: V3::new(0.0, 0.0, self.layout.gravity),
        };
        self.solve(&mut pass, base, motor_acc, true);
        self.free = pass;
    }
}

/// One pass's loads and results, by link: bias forces, joint forces (a one-DoF joint's in z),
/// joint accelerations (likewise) and body accelerations.
#[derive(Clone, Debug, Default)]
pub(super) struct Pass {
    pub(super) pa: Vec<Force>,
    pub(super) u: Vec<V3>,
    pub(super) qdd: Vec<V3>,
    pub(super) acc: Vec<Motion>,
}

impl Pass {
    pub(super) fn new(links: usize) -> Self {
        Pass {
            pa: vec![Force::default(); links],
            u: vec![V3::zeros(); links],
            qdd: vec![V3::zeros(); links],
            acc: vec![Motion::default(); links],
        }
    }
}

/// A one-DoF joint's reduced inertia (pass 2): I^a = I^A − U (Sᵀ I^A)/D.
pub(super) fn reduce_axis(ia: &Inertia, m: &AxisSolve) -> Inertia {
    let (un, uf) = (m.big_u.n, m.big_u.f);
    let (rn, rf) = (m.row.n, m.row.f);
    let inv = 1.0 / m.d;
    Inertia {
        a: ia.a - un * rn.transpose() * inv,
        b: ia.b - un * rf.transpose() * inv,
        d: ia.d - uf * rn.transpose() * inv,
        c: ia.c - uf * rf.transpose() * inv,
    }
}

/// A spherical joint's reduced inertia (pass 2), with U = I^A S' = [A; D] and Sᵀ I^A = [A B]
/// (S = [1; 0]): I^a = I^A − U D_j⁻¹ Sᵀ I^A, D_j = A + Δ with Δ = `implicit` the diagonal of the
/// joint's implicit dampers (hc) \[kg m²\]. By D_j − A = Δ the blocks are A − A D_j⁻¹ A =
/// A D_j⁻¹ Δ and B − A D_j⁻¹ B = Δ D_j⁻¹ B, which takes fewer products than the differences and
/// leaves no cancellation (both vanish as Δ does: a spherical joint transmits no moment).
pub(super) fn reduce_spherical(ia: &Inertia, d_inv: &M3, implicit: &V3) -> Inertia {
    let mut a = ia.a * d_inv;
    let mut b = d_inv * ia.b;
    // Symmetric (D = Bᵀ): C − D D_j⁻¹ B = C − Bᵀ (D_j⁻¹ B), and the reduced D is the reduced Bᵀ.
    let c = ia.c - ia.b.tr_mul(&b);
    for j in 0..3 {
        a.column_mut(j).scale_mut(implicit[j]);
        b.row_mut(j).scale_mut(implicit[j]);
    }
    Inertia {
        a,
        b,
        d: b.transpose(),
        c,
    }
}

/// Adds a resolved load's joint accelerations, `response` times `scale`, to the step's (`free`)
/// and to the loads' own (`load`, which the second pass adds back).
pub(super) fn add_load(free: &mut Pass, load: &mut [V3], response: &[V3], scale: f64) {
    for ((q, l), r) in free.qdd.iter_mut().zip(load.iter_mut()).zip(response) {
        *q += r * scale;
        *l += r * scale;
    }
}
