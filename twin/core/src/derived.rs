//! The lumped (5-DOF) quantities from the shaft's and the disc's geometry and materials: one
//! parameter set, derived once. A scenario that changes the shaft or the disc changes its K0, K_ZZ,
//! K_T, M and J_D with them, unless it sets them itself; a value set (by the scenario, or by a
//! preset that states it, as Table 1 does) is an override, shown beside the derived one by
//! `rig check`.
//!
//! The shaft is pinned at its bottom support and at the motor coupling (the FE model's and the
//! segmented chain's ends), the disc a point load at `a` = `disc.height` from the bottom, `b = L − a`:
//!
//! - K0: the static stiffness at the load, the shaft's 3 E I L / (a² b²) (48 E I / L³ at
//!   midspan) in series with the bottom bearing's `shaft.bearing_stiffness` k_b (the segmented
//!   chain's) and a top bearing's `shaft.top_bearing_stiffness` k_t (none: the motor coupling
//!   pins the top): 1/K0 = a² b²/(3 E I L) + a b/(κ G A L) + (b/L)²/k_b + (a/L)²/k_t, each
//!   bearing yielding by its reaction (b/L, a/L) and the disc following by as much of that; a
//!   bearing that differs along x and y enters with its mean compliance (the lumped shaft is
//!   isotropic); the shear term a b/(κGAL) (the spans' shear forces b/L and a/L over their
//!   lengths a and b, Cowper's κ) only under `shaft.beam = "timoshenko"`, the default
//!   (7.0e-4 of the bench's compliance);
//! - K_ZZ = E A / b in series with the motor coupling's `shaft.coupling_axial_stiffness` (the
//!   bottom journal bearing does not hold the shaft axially);
//! - K_T = G J / b, the span between the motor and the disc;
//! - M = ρ_d π R² t (the disc) + ∫ ρ A φ(z)² dz (the shaft's participating mass, Rayleigh, with
//!   the static shape φ of the point load, [`pinned_static_shape`]);
//! - J_D = ½ ρ_d π R² t R², the disc's polar moment of inertia.
//!
//! with I = π D⁴/64, J = π D⁴/32, A = π D²/4.

use crate::error::{Result, Sig6, TwinError};
use crate::params::RigParams;
use std::f64::consts::PI;

/// The lumped quantities (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lumped {
    /// K0 [N/m].
    pub lateral_stiffness: f64,
    /// K_ZZ [N/m].
    pub axial_stiffness: f64,
    /// K_T [N m/rad].
    pub torsional_stiffness: f64,
    /// M \[kg\].
    pub mass: f64,
    /// J_D [kg m²].
    pub polar_inertia: f64,
}

/// The scenario paths of the lumped quantities, in [`Lumped::values`]' order.
pub const LUMPED_FIELDS: [&str; 5] = [
    "shaft.lateral_stiffness",
    "shaft.axial_stiffness",
    "shaft.torsional_stiffness",
    "disc.mass",
    "disc.polar_inertia",
];

/// Where a lumped value comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// Derived from the geometry (neither the preset nor the scenario sets it).
    Derived,
    /// Stated by the preset (the paper's Table 1).
    Preset,
    /// Set by the scenario.
    Scenario,
}

impl Source {
    /// As printed.
    pub fn name(self) -> &'static str {
        match self {
            Source::Derived => "derived",
            Source::Preset => "set by the preset",
            Source::Scenario => "set by the scenario",
        }
    }
}

/// One lumped quantity: its value, the geometry's and where the value comes from.
#[derive(Clone, Debug, PartialEq)]
pub struct LumpedLine {
    /// Scenario path, `shaft.lateral_stiffness`.
    pub field: &'static str,
    /// The value the dynamics use.
    pub value: f64,
    /// The value the geometry gives.
    pub derived: f64,
    /// Where `value` comes from.
    pub source: Source,
}

impl LumpedLine {
    /// `(value − derived) / derived`.
    pub fn relative_difference(&self) -> f64 {
        (self.value - self.derived) / self.derived
    }
}

/// A set value further than this from the derived one is warned about.
pub const WARN_ABOVE: f64 = 0.01;

impl Lumped {
    /// The lumped quantities of `rig`'s shaft and disc geometry and materials (module docs).
    pub fn from_geometry(rig: &RigParams) -> Self {
        let s = &rig.shaft;
        let d = &rig.disc;
        let (length, diameter) = (s.length, s.diameter);
        let a = d.height;
        let b = length - a;
        let area = PI * diameter * diameter / 4.0;
        let second_moment = PI * diameter.powi(4) / 64.0;
        let polar_moment = PI * diameter.powi(4) / 32.0;
        let disc =
            twin_modal::DiscSpec::bored(a, d.radius, 0.5 * d.bore_diameter, d.thickness, d.density);
        let disc_mass = disc.mass;
        let k_span = s.youngs_modulus * area / b;
        let bending = 3.0 * s.youngs_modulus * second_moment * length / (a * a * b * b);
        let shear = match s.beam {
            crate::params::BeamTheory::Timoshenko => {
                let kappa = twin_modal::cowper_shear_coefficient(s.youngs_modulus, s.shear_modulus);
                a * b / (kappa * s.shear_modulus * area * length)
            }
            crate::params::BeamTheory::EulerBernoulli => 0.0,
        };
        // Each bearing yields by its share of the load at the disc (b/L at the bottom, a/L at the
        // top) over its stiffness; x and y compliances averaged for the isotropic lumped shaft.
        let top = s.top_bearing().map_or(0.0, |t| 1.0 / t.mean_stiffness());
        let bearing =
            (b / length).powi(2) / s.bottom_bearing().mean_stiffness() + (a / length).powi(2) * top;
        Lumped {
            lateral_stiffness: 1.0 / (1.0 / bending + shear + bearing),
            axial_stiffness: 1.0 / (1.0 / k_span + 1.0 / s.coupling_axial_stiffness),
            torsional_stiffness: s.shear_modulus * polar_moment / b,
            mass: disc_mass + shaft_participating_mass(s.density * area, a, length),
            polar_inertia: disc.polar_inertia,
        }
    }

    /// The values in [`LUMPED_FIELDS`]' order.
    pub fn values(&self) -> [f64; 5] {
        [
            self.lateral_stiffness,
            self.axial_stiffness,
            self.torsional_stiffness,
            self.mass,
            self.polar_inertia,
        ]
    }

    /// The lumped values `rig` holds.
    pub fn of(rig: &RigParams) -> Self {
        Lumped {
            lateral_stiffness: rig.shaft.lateral_stiffness,
            axial_stiffness: rig.shaft.axial_stiffness,
            torsional_stiffness: rig.shaft.torsional_stiffness,
            mass: rig.disc.mass,
            polar_inertia: rig.disc.polar_inertia,
        }
    }

    /// Writes the quantities whose field `keep` refuses into `rig`.
    pub fn apply(&self, rig: &mut RigParams, keep: impl Fn(&str) -> bool) {
        let slots: [&mut f64; 5] = [
            &mut rig.shaft.lateral_stiffness,
            &mut rig.shaft.axial_stiffness,
            &mut rig.shaft.torsional_stiffness,
            &mut rig.disc.mass,
            &mut rig.disc.polar_inertia,
        ];
        for ((slot, value), field) in slots.into_iter().zip(self.values()).zip(LUMPED_FIELDS) {
            if !keep(field) {
                *slot = value;
            }
        }
    }
}

/// The geometry fields each lumped quantity (in [`LUMPED_FIELDS`]' order) is derived from, with
/// their units.
const INPUTS: [&[(&str, &str)]; 5] = [
    &[
        ("shaft.youngs_modulus", "Pa"),
        ("shaft.diameter", "m"),
        ("shaft.length", "m"),
        ("disc.height", "m"),
        ("shaft.bearing_stiffness", "N/m"),
        ("shaft.bearing_stiffness_y", "N/m"),
        ("shaft.top_bearing_stiffness", "N/m"),
        ("shaft.top_bearing_stiffness_y", "N/m"),
    ],
    &[
        ("shaft.youngs_modulus", "Pa"),
        ("shaft.diameter", "m"),
        ("shaft.length", "m"),
        ("disc.height", "m"),
        ("shaft.coupling_axial_stiffness", "N/m"),
    ],
    &[
        ("shaft.shear_modulus", "Pa"),
        ("shaft.diameter", "m"),
        ("shaft.length", "m"),
        ("disc.height", "m"),
    ],
    &[
        ("disc.radius", "m"),
        ("disc.thickness", "m"),
        ("disc.density", "kg/m³"),
        ("disc.bore_diameter", "m"),
        ("shaft.diameter", "m"),
        ("shaft.density", "kg/m³"),
        ("shaft.length", "m"),
        ("disc.height", "m"),
    ],
    &[
        ("disc.radius", "m"),
        ("disc.thickness", "m"),
        ("disc.density", "kg/m³"),
        ("disc.bore_diameter", "m"),
    ],
];

/// The value of a geometry field of [`INPUTS`]; `None` for an optional field the scenario leaves
/// out (a top bearing: pinned).
fn input(rig: &RigParams, field: &str) -> Option<f64> {
    let (s, d) = (&rig.shaft, &rig.disc);
    Some(match field {
        "shaft.youngs_modulus" => s.youngs_modulus,
        "shaft.shear_modulus" => s.shear_modulus,
        "shaft.diameter" => s.diameter,
        "shaft.length" => s.length,
        "shaft.density" => s.density,
        "shaft.coupling_axial_stiffness" => s.coupling_axial_stiffness,
        "shaft.bearing_stiffness" => s.bearing_stiffness,
        "shaft.bearing_stiffness_y" => s.bottom_bearing().stiffness[1],
        "shaft.top_bearing_stiffness" => s.top_bearing_stiffness?,
        "shaft.top_bearing_stiffness_y" => s.top_bearing()?.stiffness[1],
        "disc.height" => d.height,
        "disc.radius" => d.radius,
        "disc.thickness" => d.thickness,
        "disc.density" => d.density,
        "disc.bore_diameter" => d.bore_diameter,
        _ => f64::NAN,
    })
}

/// A bearing's allowed stiffness along an axis [N/m]: above a soft mount's, up to a rigid
/// journal's (the bench's 5e7 N/m is within 1e-4 of a pin).
pub const BEARING_STIFFNESS: (f64, f64) = (1.0, 1.0e12);

/// The bearings' fields: stiffnesses within [`BEARING_STIFFNESS`] (a bearing of no stiffness along an axis
/// leaves that end free, and a shaft held only at its other end swings as a rigid body),
/// dampings finite and ≥ 0; the top bearing's other fields only with its `top_bearing_stiffness`.
pub fn check_bearings(s: &crate::params::ShaftParams) -> Result<()> {
    let out_of_range = |field: &str, value: f64, unit: &'static str, allowed: &str| {
        Err(TwinError::OutOfRange {
            field: field.to_owned(),
            value,
            unit,
            allowed: allowed.to_owned(),
        })
    };
    let stiff = |field: &str, k: f64| {
        if (BEARING_STIFFNESS.0..=BEARING_STIFFNESS.1).contains(&k) {
            return Ok(());
        }
        let why = if k.is_finite() && k > BEARING_STIFFNESS.1 {
            "rigid already, and a stiffer spring only ill-conditions the shaft's equations; \
             leave a top bearing out to pin the top"
        } else {
            "softer leaves that end free along that axis: a shaft held only at its other end swings \
             as a rigid body"
        };
        out_of_range(
            field,
            k,
            "N/m",
            &format!(
                "allowed {} to {} N/m ({why})",
                Sig6(BEARING_STIFFNESS.0),
                Sig6(BEARING_STIFFNESS.1)
            ),
        )
    };
    let damper = |field: &str, c: f64| {
        if c.is_finite() && c >= 0.0 {
            return Ok(());
        }
        out_of_range(field, c, "N s/m", "must be finite and ≥ 0")
    };
    stiff("shaft.bearing_stiffness", s.bearing_stiffness)?;
    if let Some(k) = s.bearing_stiffness_y {
        stiff("shaft.bearing_stiffness_y", k)?;
    }
    damper("shaft.bearing_damping", s.bearing_damping)?;
    if let Some(c) = s.bearing_damping_y {
        damper("shaft.bearing_damping_y", c)?;
    }
    if let Some(k) = s.top_bearing_stiffness {
        stiff("shaft.top_bearing_stiffness", k)?;
    }
    let needs_top = "needs shaft.top_bearing_stiffness (k_t,xx); without it the top is pinned";
    let top = s.top_bearing_stiffness.is_some();
    if let Some(k) = s.top_bearing_stiffness_y {
        if !top {
            return out_of_range("shaft.top_bearing_stiffness_y", k, "N/m", needs_top);
        }
        stiff("shaft.top_bearing_stiffness_y", k)?;
    }
    for (field, c) in [
        ("shaft.top_bearing_damping", s.top_bearing_damping),
        ("shaft.top_bearing_damping_y", s.top_bearing_damping_y),
    ] {
        if let Some(c) = c {
            if !top {
                return out_of_range(field, c, "N s/m", needs_top);
            }
            damper(field, c)?;
        }
    }
    Ok(())
}

/// Refuses a disc bore outside [0, 2R): `disc.bore_diameter` by name.
pub fn check_bore(disc: &crate::params::DiscParams) -> Result<()> {
    let (b, r) = (disc.bore_diameter, disc.radius);
    if b.is_finite() && b >= 0.0 && b < 2.0 * r {
        return Ok(());
    }
    Err(TwinError::OutOfRange {
        field: "disc.bore_diameter".to_owned(),
        value: b,
        unit: "m",
        allowed: format!(
            "0 (solid) up to below the disc's outer diameter 2 disc.radius = {} m",
            Sig6(2.0 * r)
        ),
    })
}

/// The lumped quantities the scenario does not set (`is_set` refuses), derived from its geometry;
/// a geometry field that cannot give them is refused by its own name (never by the lumped field
/// it feeds): each must be finite and positive, the disc between the supports, and what they give
/// finite and positive.
pub fn derive_checked(rig: &RigParams, is_set: impl Fn(&str) -> bool) -> Result<Lumped> {
    let needed: Vec<usize> = (0..5).filter(|&i| !is_set(LUMPED_FIELDS[i])).collect();
    check_bore(&rig.disc)?;
    check_bearings(&rig.shaft)?;
    for &i in &needed {
        for &(field, unit) in INPUTS[i] {
            let Some(v) = input(rig, field) else {
                continue;
            };
            let (ok, allowed) = if field == "disc.height" {
                (
                    v > 0.0 && v < rig.shaft.length,
                    format!("between the supports (0, {} m)", Sig6(rig.shaft.length)),
                )
            } else if field == "disc.bore_diameter" {
                // [0, 2R): checked once, above
                continue;
            } else {
                (v > 0.0, "finite and > 0".to_owned())
            };
            if !(ok && v.is_finite()) {
                return Err(TwinError::OutOfRange {
                    field: field.to_owned(),
                    value: v,
                    unit,
                    allowed,
                });
            }
        }
    }
    let lumped = Lumped::from_geometry(rig);
    let values = lumped.values();
    for &i in &needed {
        let v = values[i];
        if !(v.is_finite() && v > 0.0) {
            let inputs = INPUTS[i];
            let (field, unit) = inputs
                .iter()
                .copied()
                .find(|(f, _)| is_set(f))
                .unwrap_or(inputs[0]);
            return Err(TwinError::OutOfRange {
                field: field.to_owned(),
                value: input(rig, field).unwrap_or(f64::NAN),
                unit,
                allowed: format!(
                    "a value that gives a finite, positive {} (it gives {}; or set {} itself)",
                    LUMPED_FIELDS[i],
                    Sig6(v),
                    LUMPED_FIELDS[i]
                ),
            });
        }
    }
    Ok(lumped)
}

/// Whether the preset states its lumped quantities (Table 1) rather than deriving them.
pub fn preset_states_lumped(preset: &str) -> bool {
    preset == "paper"
}

/// Lateral shape of a pinned–pinned Euler–Bernoulli shaft under a point load at `a` from the bottom,
/// normalised to 1 at the load: the static deflection y(z)/y(a) (z from the bottom, length `l`).
///
/// This is the lumped model's shape function: it places the rub screw and the bit on the shaft and
/// gives the shaft's participating mass.
pub fn pinned_static_shape(z: f64, a: f64, l: f64) -> f64 {
    // y(z) ∝ b z (l² − b² − z²) for z ≤ a, with b = l − a; mirrored beyond the load.
    let deflection = |z: f64, a: f64| {
        let b = l - a;
        b * z * (l * l - b * b - z * z)
    };
    let z = z.clamp(0.0, l);
    let at_load = deflection(a, a);
    if at_load == 0.0 {
        return 0.0;
    }
    if z <= a {
        deflection(z, a) / at_load
    } else {
        deflection(l - z, l - a) / at_load
    }
}

/// The shaft's participating mass at the disc: ∫ ρA φ(z)² dz with φ the static shape (Rayleigh).
/// For a midspan disc this is 17/35 of the shaft's mass.
pub fn shaft_participating_mass(mass_per_length: f64, a: f64, l: f64) -> f64 {
    // Composite Simpson on 2000 intervals: the integrand is a polynomial of degree 6 per span,
    // integrated to ≈1e-12 relative.
    let n = 2000;
    let h = l / n as f64;
    let f = |z: f64| {
        let phi = pinned_static_shape(z, a, l);
        phi * phi
    };
    let mut sum = f(0.0) + f(l);
    for i in 1..n {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        sum += w * f(i as f64 * h);
    }
    mass_per_length * sum * h / 3.0
}

#[cfg(test)]
mod bore_tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
    use super::*;

    /// A disc bored for the bench's 10 mm shaft: the annulus ρπ(R² − r_b²)t (22 g lighter, the
    /// shaft's own mass there no longer counted twice) and J_p = m(R² + r_b²)/2, to rounding.
    #[test]
    fn a_bored_disc_is_an_annulus() {
        let mut rig = crate::presets::bench();
        let solid = Lumped::from_geometry(&rig);
        rig.disc.bore_diameter = rig.shaft.diameter;
        let bored = Lumped::from_geometry(&rig);
        let d = &rig.disc;
        let (r2, b2) = (
            d.radius * d.radius,
            0.25 * d.bore_diameter * d.bore_diameter,
        );
        let annulus = d.density * PI * (r2 - b2) * d.thickness;
        let hole = d.density * PI * b2 * d.thickness;
        println!(
            "bore {} m: M {} -> {} kg",
            d.bore_diameter, solid.mass, bored.mass
        );
        assert!(((solid.mass - bored.mass) / hole - 1.0).abs() < 1e-12);
        assert!((bored.polar_inertia / (0.5 * annulus * (r2 + b2)) - 1.0).abs() < 1e-14);
        rig.disc.bore_diameter = 2.0 * d.radius;
        let e = derive_checked(&rig, |_| false).unwrap_err().to_string();
        assert!(e.contains("disc.bore_diameter"), "{e}");
    }
}
