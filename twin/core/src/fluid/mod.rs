//! The liquid in the tank: what it does to the lumped rig, derived once from the parameters.
//!
//! `hydro` holds the potential-flow results (Bessel roots, sloshing frequencies, pressures, the
//! paper's eq 36–39, Fritz's confined added mass, strip theory, the equivalent mechanical model of
//! sloshing). This module picks the scenario's model and reduces it to the lumped rig:
//! - an added mass m_a on the lateral DOFs X, Y (eq 40: m_XX = m_YY = M + m_u + M_fl), entering
//!   the inertia of both dynamics (not an acceleration-dependent force, which is unstable);
//! - for the `sloshing` model, the modes that `forces::FluidSlosh` advances as extra states.
//!
//! Strip theory weights each wetted strip by the square of the lumped lateral shape (1 at the
//! disc, the pinned–pinned static deflection elsewhere), so that m_a is the added mass of the
//! mode the lumped DOFs represent.

pub mod hydro;

use crate::derived::pinned_static_shape;
use crate::error::{Result, TwinError};
use crate::params::{FluidModel, Medium, RigParams, TankShape};
use hydro::{CylTank, HydroError, SloshModes};

/// The fluid's effect on the lumped rig.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FluidLoad {
    /// m_a: added mass on the lateral DOFs \[kg\] (M_fl of eq 40 for the `paper` model; the rigid
    /// part m_0 of the tank's liquid for `sloshing`).
    pub lateral_added_mass: f64,
    /// The sloshing modes (`sloshing` model).
    pub slosh: Option<SloshModes>,
}

/// Strips per metre of wetted length in the shape-weighted integral (Simpson's rule).
const STRIPS_PER_METRE: f64 = 4000.0;

fn hydro_error(field: &str, unit: &'static str, e: HydroError) -> TwinError {
    match e {
        HydroError::OutOfRange { value, allowed, .. } => TwinError::OutOfRange {
            field: field.to_owned(),
            value,
            unit,
            allowed,
        },
        HydroError::NearResonance {
            omega,
            omega_n,
            band,
        } => TwinError::OutOfRange {
            field: field.to_owned(),
            value: omega,
            unit,
            allowed: format!(
                "eq 39 is singular at the sloshing frequency ω11 = {omega_n:.6} rad/s: \
                 |Ω − ω11| ≥ {band}·ω11 (use fluid.model = \"sloshing\" near it)"
            ),
        },
        HydroError::Confinement {
            confinement,
            body_radius,
        } => TwinError::OutOfRange {
            field: field.to_owned(),
            value: confinement,
            unit,
            allowed: format!(
                "the tank must be wider than the body it holds: its radius must exceed {body_radius} m"
            ),
        },
    }
}

/// Radius of the rigid cylinder that confines the fluid around the shaft \[m\]: a cylindrical
/// tank's W; for a rectangular tank the inscribed circle (half the shorter side, an
/// approximation: Fritz's formula is for concentric cylinders).
pub fn confinement_radius(p: &RigParams) -> f64 {
    match p.tank.shape {
        TankShape::Cylindrical => p.tank.width,
        TankShape::Rectangular => 0.5 * p.tank.width.min(p.tank.breadth),
    }
}

/// Water depth h = level − floor \[m\].
pub fn depth(p: &RigParams) -> f64 {
    p.fluid.level - p.tank.floor
}

/// Validates the fluid parameters and reduces the model to the lumped rig.
pub fn fluid_load(p: &RigParams) -> Result<FluidLoad> {
    let f = &p.fluid;
    if f.medium == Medium::Air || f.model == FluidModel::None {
        return Ok(FluidLoad::default());
    }
    let out_of_range = |field: &str, value: f64, unit: &'static str, allowed: String| {
        Err(TwinError::OutOfRange {
            field: field.to_owned(),
            value,
            unit,
            allowed,
        })
    };
    if !(f.density.is_finite() && f.density > 0.0 && f.density < 2.0e4) {
        return out_of_range(
            "fluid.density",
            f.density,
            "kg/m³",
            "must lie in (0, 20000)".into(),
        );
    }
    let (floor, top) = (p.tank.floor, p.tank.floor + p.tank.height);
    if !(f.level.is_finite() && f.level > floor && f.level <= top) {
        return out_of_range(
            "fluid.level",
            f.level,
            "m",
            format!("the free surface must lie above the tank floor and not above its rim: ({floor}, {top}]"),
        );
    }
    let h = depth(p);
    let w = confinement_radius(p);
    let casing = p.disc.radius + p.casing.clearance;
    if w <= casing {
        return out_of_range(
            "tank.width",
            p.tank.width,
            "m",
            format!("the tank must be wider than the casing bore (radius {casing} m)"),
        );
    }
    let needs_cylinder = |name: &str| -> Result<CylTank> {
        if p.tank.shape != TankShape::Cylindrical {
            return Err(TwinError::Inconsistent {
                message: format!(
                    "`fluid.model = \"{name}\"` is the paper's cylindrical-tank model (eq 16–39): \
                     set `tank.shape = \"cylindrical\"` or use \"confined\""
                ),
            });
        }
        CylTank::new(w, h, f.density, p.environment.gravity)
            .map_err(|e| hydro_error("fluid.level", "m", e))
    };
    match f.model {
        FluidModel::None => Ok(FluidLoad::default()),
        FluidModel::Paper => {
            let tank = needs_cylinder("paper")?;
            if !(f.excitation_amplitude.is_finite() && f.excitation_amplitude >= 0.0) {
                return out_of_range(
                    "fluid.excitation_amplitude",
                    f.excitation_amplitude,
                    "m",
                    "must be finite and ≥ 0".into(),
                );
            }
            if !(f.resonance_band.is_finite() && f.resonance_band > 0.0 && f.resonance_band < 1.0) {
                return out_of_range(
                    "fluid.resonance_band",
                    f.resonance_band,
                    "",
                    "must lie in (0, 1)".into(),
                );
            }
            let m = hydro::paper_added_mass_eq39(
                &tank,
                f.excitation_frequency,
                f.excitation_amplitude,
                f.resonance_band,
            )
            .map_err(|e| hydro_error("fluid.excitation_frequency", "rad/s", e))?;
            if m < 0.0 {
                // Above ω11 eq 39 turns negative: a negative mass would make the rig unstable.
                return out_of_range(
                    "fluid.excitation_frequency",
                    f.excitation_frequency,
                    "rad/s",
                    format!(
                        "eq 39 gives a negative added mass ({m:.4e} kg) there; it is positive below \
                         ω11 = {:.6} rad/s",
                        tank.omega(1).unwrap_or(f64::NAN)
                    ),
                );
            }
            Ok(FluidLoad {
                lateral_added_mass: m,
                slosh: None,
            })
        }
        FluidModel::Sloshing => {
            let tank = needs_cylinder("sloshing")?;
            if !(1..=50).contains(&f.modes) {
                return out_of_range(
                    "fluid.modes",
                    f.modes as f64,
                    "",
                    "allowed range [1, 50]".into(),
                );
            }
            let modes = SloshModes::cylindrical(&tank, f.modes)
                .map_err(|e| hydro_error("fluid.modes", "", e))?;
            Ok(FluidLoad {
                lateral_added_mass: modes.rigid_mass,
                slosh: Some(modes),
            })
        }
        FluidModel::Confined | FluidModel::Unbounded => {
            let confinement = (f.model == FluidModel::Confined).then_some(w);
            Ok(FluidLoad {
                lateral_added_mass: strip_added_mass(p, confinement)?,
                slosh: None,
            })
        }
    }
}

/// The free surface of a cylindrical tank's sloshing modes.
///
/// Elevation at (r, θ) \[m\] from the modes' displacements relative to the disc q_n = (q_x, q_y) \[m\]
/// (`forces::FluidSlosh`), tank radius W and depth h \[m\]: η = Σ c_n J1(ξ_n r/W)/J1(ξ_n)
/// (q_x cos θ + q_y sin θ) with c_n = 2ξ_n tanh(ξ_n h/W)/(ξ_n² − 1), the wave amplitude whose surface
/// energy ½ρg∫η² dA equals the mode's spring energy ½ m_n ω_n² |q_n|² (m_n, ω_n of
/// `SloshModes::cylindrical`).
pub struct SurfaceShape {
    radius: f64,
    /// (ξ_n, c_n/J1(ξ_n)) per mode.
    modes: Vec<(f64, f64)>,
}

impl SurfaceShape {
    /// The shape of `count` modes in a tank of radius W and depth h \[m\].
    pub fn new(radius: f64, depth: f64, count: usize) -> Self {
        let modes = hydro::j1_prime_roots(count)
            .into_iter()
            .map(|xi| {
                let c = 2.0 * xi * (xi * depth / radius).tanh() / (xi * xi - 1.0);
                (xi, c / hydro::bessel_j1(xi))
            })
            .collect();
        SurfaceShape { radius, modes }
    }

    /// η at (r \[m\], θ \[rad\]) for the modal displacements `q` \[m\].
    pub fn elevation(&self, q: &[[f64; 2]], r: f64, theta: f64) -> f64 {
        let (c, s) = (theta.cos(), theta.sin());
        self.modes
            .iter()
            .zip(q)
            .map(|(&(xi, a), qn)| {
                a * hydro::bessel_j1(xi * r / self.radius) * (qn[0] * c + qn[1] * s)
            })
            .sum()
    }
}

/// The liquid's added mass on the lateral motion of a body between heights `z0` and `z1` \[m\]
/// by strip theory, unweighted (the segmented shaft carries it where it is), with the centre of
/// that mass \[m\]: the disc's strips (radius R_d) over its thickness when `disc`, the shaft's
/// (radius d/2) outside the disc otherwise. (0, midpoint) in air, and for the `paper` and
/// `sloshing` models, which are not strip theory.
pub fn strip_added_mass_between(p: &RigParams, z0: f64, z1: f64, disc: bool) -> Result<(f64, f64)> {
    let mid = 0.5 * (z0 + z1);
    let confinement = match (p.fluid.medium, p.fluid.model) {
        (Medium::Water, FluidModel::Confined) => Some(confinement_radius(p)),
        (Medium::Water, FluidModel::Unbounded) => None,
        _ => return Ok((0.0, mid)),
    };
    let per_metre = |r: f64| {
        hydro::added_mass_per_length(p.fluid.density, r, confinement)
            .map_err(|e| hydro_error("tank.width", "m", e))
    };
    let (m_shaft, m_disc) = (
        per_metre(0.5 * p.shaft.diameter)?,
        per_metre(p.disc.radius)?,
    );
    let a = p.disc.height;
    let (d0, d1) = (a - 0.5 * p.disc.thickness, a + 0.5 * p.disc.thickness);
    let (lo, hi) = (
        z0.max(p.tank.floor.max(0.0)),
        z1.min(p.fluid.level.min(p.shaft.length)),
    );
    let (mut mass, mut moment) = (0.0, 0.0);
    let parts = if disc {
        [(lo.max(d0), hi.min(d1), m_disc), (0.0, 0.0, 0.0)]
    } else {
        [(lo, hi.min(d0), m_shaft), (lo.max(d1), hi, m_shaft)]
    };
    for (u0, u1, m) in parts {
        if u1 > u0 {
            mass += m * (u1 - u0);
            moment += m * 0.5 * (u1 * u1 - u0 * u0);
        }
    }
    Ok(if mass > 0.0 {
        (mass, moment / mass)
    } else {
        (0.0, mid)
    })
}

/// Strip theory over the wetted shaft and disc, weighted by the lumped lateral shape squared \[kg\].
fn strip_added_mass(p: &RigParams, confinement: Option<f64>) -> Result<f64> {
    let (l, a) = (p.shaft.length, p.disc.height);
    let (r_shaft, r_disc) = (0.5 * p.shaft.diameter, p.disc.radius);
    let (d0, d1) = (a - 0.5 * p.disc.thickness, a + 0.5 * p.disc.thickness);
    let per_metre = |r: f64| {
        hydro::added_mass_per_length(p.fluid.density, r, confinement)
            .map_err(|e| hydro_error("tank.width", "m", e))
    };
    let (m_shaft, m_disc) = (per_metre(r_shaft)?, per_metre(r_disc)?);
    // Wetted body between the floor (or the bottom support) and the free surface.
    let (lo, hi) = (p.tank.floor.max(0.0), p.fluid.level.min(l));
    let mut total = 0.0;
    for (z0, z1, m) in [
        (lo, hi.min(d0), m_shaft),
        (lo.max(d0), hi.min(d1), m_disc),
        (lo.max(d1), hi, m_shaft),
    ] {
        if z1 > z0 {
            total += m * simpson(|z| pinned_static_shape(z, a, l).powi(2), z0, z1);
        }
    }
    Ok(total)
}

/// ∫ f over [a, b] by Simpson's rule on `STRIPS_PER_METRE` strips per metre (at least 64).
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let n = (((b - a) * STRIPS_PER_METRE).ceil() as usize).max(64) & !1;
    let h = (b - a) / n as f64;
    let inner: f64 = (1..n)
        .map(|i| f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    (f(a) + f(b) + inner) * h / 3.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::FluidModel;
    use crate::presets;

    /// M_fl of the `paper` preset in water: eq 39 with Table 1 (ρ = 1004, W = 0.3 m, h from
    /// ω11 = 6.01 rad/s, X0 = 0.166 W, Ω = 4.8522 rad/s) = 12.5379 kg, evaluated here by hand.
    #[test]
    fn paper_added_mass_of_the_preset() {
        let mut p = presets::paper();
        p.fluid.medium = Medium::Water;
        let m = fluid_load(&p).unwrap().lateral_added_mass;
        let (w, h, rho, om) = (0.3, presets::PAPER_TANK_DEPTH, 1004.0, 4.8522);
        let xi: f64 = 1.841_183_781_340_659_3;
        let w11 = (9.81 * xi * (xi * h / w).tanh() / w).sqrt();
        let mf = rho * std::f64::consts::PI * h * w * w;
        let hand = mf
            * 0.166
            * w
            * (1.0 / w
                + 2.0 / (xi * xi - 1.0) * om * om / (w11 * w11 - om * om) * (xi * h / w).tanh()
                    / (xi * h));
        assert!((m - hand).abs() < 1e-9 * hand, "{m} vs {hand}");
        assert!((m - 12.5379).abs() < 1e-3, "{m}");
    }

    #[test]
    fn strip_theory_matches_the_closed_form_for_a_uniform_wetted_shaft() {
        // Water to 0.1 m on the bench: only the shaft below the disc is wet, where the shape is
        // the cubic b z (l² − b² − z²)/(b a (l² − b² − a²)); its square integrates in closed form.
        let mut p = presets::bench();
        p.fluid.medium = Medium::Water;
        p.fluid.model = FluidModel::Unbounded;
        p.fluid.level = 0.1;
        let m = fluid_load(&p).unwrap().lateral_added_mass;
        let (l, a) = (p.shaft.length, p.disc.height);
        let b = l - a;
        let c = l * l - b * b;
        let scale = 1.0 / (b * a * (c - a * a));
        // ∫0^z1 (b z (c − z²))² dz = b² (c² z³/3 − 2c z⁵/5 + z⁷/7).
        let z1: f64 = 0.1;
        let integral = scale
            * scale
            * b
            * b
            * (c * c * z1.powi(3) / 3.0 - 2.0 * c * z1.powi(5) / 5.0 + z1.powi(7) / 7.0);
        let r = 0.5 * p.shaft.diameter;
        let exact = 1004.0 * std::f64::consts::PI * r * r * integral;
        assert!((m - exact).abs() < 1e-9 * exact, "{m} vs {exact}");
    }

    /// The surface elevation's energy ½ρg∫η² dA (numerical, over the tank's free surface) equals
    /// each mode's spring energy ½ m_n ω_n² |q|², to 1e-6.
    #[test]
    fn surface_elevation_carries_the_modal_energy() {
        let (w, h, rho, g) = (0.3, presets::PAPER_TANK_DEPTH, 1004.0, 9.81);
        let tank = CylTank::new(w, h, rho, g).unwrap();
        let modes = SloshModes::cylindrical(&tank, 3).unwrap();
        let shape = SurfaceShape::new(w, h, 3);
        for n in 0..3 {
            let mut q = vec![[0.0, 0.0]; 3];
            q[n] = [2e-3, -1e-3];
            let (nr, nt) = (1000, 64);
            let mut integral = 0.0;
            for i in 0..nr {
                let r = (i as f64 + 0.5) * w / nr as f64;
                for j in 0..nt {
                    let t = j as f64 * std::f64::consts::TAU / nt as f64;
                    let eta = shape.elevation(&q, r, t);
                    integral +=
                        eta * eta * r * (w / nr as f64) * (std::f64::consts::TAU / nt as f64);
                }
            }
            let surface = 0.5 * rho * g * integral;
            let m = &modes.modes[n];
            let spring = 0.5 * m.mass * m.omega * m.omega * (q[n][0].powi(2) + q[n][1].powi(2));
            assert!(
                (surface / spring - 1.0).abs() < 1e-6,
                "mode {n}: {surface} vs {spring}"
            );
        }
    }

    #[test]
    fn bad_fluid_input_names_the_field() {
        let water = |f: &dyn Fn(&mut RigParams)| {
            let mut p = presets::paper();
            p.fluid.medium = Medium::Water;
            f(&mut p);
            fluid_load(&p).unwrap_err().to_string()
        };
        let e = water(&|p| p.fluid.level = 1.0);
        assert!(e.contains("fluid.level") && e.contains("rim"), "{e}");
        let e = water(&|p| p.fluid.level = -0.5);
        assert!(e.contains("fluid.level"), "{e}");
        let e = water(&|p| p.fluid.density = -1.0);
        assert!(e.contains("fluid.density"), "{e}");
        // Ω within 2 % of ω11 = 6.01 rad/s.
        let e = water(&|p| p.fluid.excitation_frequency = 6.0);
        assert!(
            e.contains("fluid.excitation_frequency") && e.contains("singular"),
            "{e}"
        );
        let e = water(&|p| p.tank.width = 0.1);
        assert!(e.contains("tank.width") && e.contains("casing"), "{e}");
        let mut p = presets::bench();
        p.fluid.medium = Medium::Water;
        p.fluid.model = FluidModel::Sloshing;
        let e = fluid_load(&p).unwrap_err().to_string();
        assert!(e.contains("cylindrical"), "{e}");
    }
}
