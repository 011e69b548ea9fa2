//! The two built-in rigs: `paper` (Table 1 with physics-notes §2's inferences) and `bench` (the lab
//! rig of Section 4, derived from its geometry and steel).

use crate::params::*;
use std::f64::consts::PI;

/// Names of the presets a scenario may name.
pub const PRESET_NAMES: [&str; 2] = ["paper", "bench"];

/// The preset's full parameter set, or `None` for an unknown name.
pub fn preset(name: &str) -> Option<RigParams> {
    match name {
        "paper" => Some(paper()),
        "bench" => Some(bench()),
        _ => None,
    }
}

/// Standard gravity [m/s²] (physics-notes: g = 9.81).
pub const GRAVITY: f64 = 9.81;

/// Table 1's stated second natural frequency f02 \[Hz\]: the two-inertia torsion mode.
pub const PAPER_TORSION_FREQUENCY_HZ: f64 = 4.0756;

/// The paper's rig, Table 1.
///
/// Inferences (physics-notes §2): K_T is not given; the two-inertia formula
/// ω² = K_T (1/J_M + 1/J_D) with the stated f02 = 4.0756 Hz gives K_T = 119.88 N m/rad. The disc
/// thickness "25 m" is read as 25 mm. The axial spring is K_ZZ = K0 (eq 3 at P = 0). The disc sits at
/// midspan. The bit factor n is not given: n = 1. The axial-damping ratio is not given: ξ_l.
/// Table 1's damping coefficients C_0 = 100.44 kg/s and C_T = 90 N m s/rad contradict its ratios
/// ξ_l = 0.0287 and ξ_T = 0.03; the ratios are used (set `damping.lateral_coefficient` /
/// `damping.torsional_coefficient` to use the printed coefficients). Table 1's δ_ax = 60 µm
/// ("radial clearance") exceeds its δ = 20 µm: by eq 11 the ring would be prestressed all around,
/// where eq 9's point law is singular at Δ = 0; the preset uses δ_ax = 0 (`casing.preload = 6e-5`
/// selects the prestressed ring, with its far-side contact). The rub screw's clearance is not given: 1 mm.
pub fn paper() -> RigParams {
    let j_m = 10.36;
    let j_d = 0.1861;
    let omega_02 = 2.0 * PI * PAPER_TORSION_FREQUENCY_HZ;
    let k_t = omega_02 * omega_02 / (1.0 / j_m + 1.0 / j_d);
    let length = 0.570;
    let k0 = 7.35e5;
    RigParams {
        shaft: ShaftParams {
            length,
            diameter: 0.010,
            lateral_stiffness: k0,
            axial_stiffness: k0,
            torsional_stiffness: k_t,
            youngs_modulus: steel::YOUNG_MODULUS,
            shear_modulus: steel::SHEAR_MODULUS,
            density: steel::DENSITY,
            bearing_stiffness: crate::params::DEFAULT_BEARING_STIFFNESS,
            coupling_axial_stiffness: BENCH_COUPLING_AXIAL_STIFFNESS,
            bearing_damping: 0.0,
            bearing_stiffness_y: None,
            bearing_damping_y: None,
            top_bearing_stiffness: None,
            top_bearing_stiffness_y: None,
            top_bearing_damping: None,
            top_bearing_damping_y: None,
            material_damping: 1.0e-6,
            beam: BeamTheory::Timoshenko,
        },
        disc: DiscParams {
            mass: 16.845,
            polar_inertia: j_d,
            radius: 0.15,
            thickness: 0.025,
            height: 0.5 * length,
            density: steel::DENSITY,
            bore_diameter: 0.0,
        },
        imbalance: ImbalanceParams {
            mass: 0.25,
            radius: 0.0011,
            angle: 0.0,
        },
        motor: MotorParams { inertia: j_m },
        damping: DampingParams {
            lateral_ratio: 0.0287,
            axial_ratio: 0.0287,
            torsional_ratio: 0.03,
            lateral_coefficient: None,
            torsional_coefficient: None,
        },
        axial_load: AxialLoadParams {
            mean: 100.0,
            amplitude: 50.0e3,
            bit_factor: 1.0,
            stiffness_model: AxialStiffnessModel::Lateral,
            torque_term: TorqueTerm::None,
        },
        casing: CasingParams {
            clearance: 20.0e-6,
            preload: 0.0,
            length: 0.05,
            contact: paper_contact(),
        },
        rub_screw: RubScrewParams {
            height: 0.240,
            clearance: 1.0e-3,
            preload: 0.0,
            angle: 0.0,
            contact: paper_contact(),
        },
        tank: TankParams {
            shape: TankShape::Cylindrical,
            width: 0.3,
            breadth: 0.3,
            height: 0.30,
            floor: -0.06,
        },
        rock: RockParams {
            side: 0.08,
            height: 0.04,
            gap: 0.002,
        },
        bit: paper_bit(),
        fluid: FluidParams {
            medium: Medium::Air,
            model: FluidModel::Paper,
            density: 1004.0,
            level: -0.06 + PAPER_TANK_DEPTH,
            modes: 3,
            excitation_amplitude: 0.166 * 0.3,
            excitation_frequency: 4.8522,
            resonance_band: 0.02,
        },
        environment: EnvironmentParams { gravity: GRAVITY },
        hammer: None,
    }
}

/// The bit–rock data of Section 2.3 (after eq 15, from its ref. 17): W0 = 30 kN, k_f = 23e6 N/m,
/// R_Rb = 5 mm, η_sb = 0.8, η_cb = 0.45, λ = 0.9. The paper prints "f_b = 0.005 m": a length, so
/// the twin takes it as the depth of cut χ0 = 5 mm; f_b itself is not given and is set to 1 Hz.
/// ξ_b is not given: 0. The interaction is off (`none`) until a scenario selects `paper` or `rock`.
pub fn paper_bit() -> BitParams {
    BitParams {
        weight_model: WeightModel::None,
        radius: 0.005,
        static_friction: 0.8,
        kinetic_friction: 0.45,
        decay: 0.9,
        damping: 0.0,
        rock_stiffness: 23.0e6,
        rock_damping: 0.0,
        weight: 30.0e3,
        cut_depth: 0.005,
        cut_frequency: 1.0,
        stick_speed: STICK_SPEED,
    }
}

/// Depth of water that makes eq 27 give Table 1's ω11 = 6.01 rad/s in the W = 0.3 m tank \[m\]
/// (physics-notes §2; `fluid::hydro::cyl_depth_for_omega11`).
pub const PAPER_TANK_DEPTH: f64 = 0.112923866270583;

/// Default stick band of the bit [rad/s]: 1e-4 rad/s (0.001 rpm) of creep at most while stuck.
pub const STICK_SPEED: f64 = 1.0e-4;

/// Table 1's contact: K_s = 6.9e7 N/m, μ = 0.2, no contact damping (the paper's model has none).
fn paper_contact() -> ContactParams {
    ContactParams {
        stiffness: 6.9e7,
        friction: 0.2,
        damping: 0.0,
        slip_velocity: SLIP_VELOCITY,
        friction_model: FrictionModel::Coulomb,
    }
}

/// Friction smoothing scale [m/s]: 1 mm/s, three decades below the disc's surface speed at
/// 1600 rpm (6 m/s), so friction is at its Coulomb value in any rub of the rig.
pub const SLIP_VELOCITY: f64 = 1.0e-3;

/// Contact stiffness assumed for the bench's rub screw and guard [N/m]: the order of a Hertz
/// contact of a rounded M6 tip on the 10 mm shaft at ~100 N (not measured); softer than Table 1's
/// 6.9e7 N/m so that dt = 1e-4 resolves it (ω·dt = 0.38).
pub const BENCH_CONTACT_STIFFNESS: f64 = 2.0e7;

fn bench_contact() -> ContactParams {
    ContactParams {
        stiffness: BENCH_CONTACT_STIFFNESS,
        friction: 0.2,
        damping: 0.0,
        slip_velocity: SLIP_VELOCITY,
        friction_model: FrictionModel::Coulomb,
    }
}

/// Steel of the bench shaft and disc (physics-notes §1).
pub mod steel {
    /// E: Young's modulus \[Pa\].
    pub const YOUNG_MODULUS: f64 = 200.0e9;
    /// G: shear modulus \[Pa\].
    pub const SHEAR_MODULUS: f64 = 76.9e9;
    /// ρ: density [kg/m³].
    pub const DENSITY: f64 = 7850.0;
}

/// Axial stiffness assumed for the bench's flexible motor coupling [N/m]. Not measured: an
/// order-of-magnitude value for a small helical-beam coupling. It is in series with the shaft's
/// upper span and dominates the bench's axial spring; set `shaft.coupling_axial_stiffness` (or
/// `shaft.axial_stiffness`) if known.
pub const BENCH_COUPLING_AXIAL_STIFFNESS: f64 = crate::params::DEFAULT_COUPLING_AXIAL_STIFFNESS;

/// Moment of inertia assumed for the bench's motor rotor and coupling [kg m²]. Not given by the paper;
/// it matters only for a free or torque-driven motor.
pub const BENCH_MOTOR_INERTIA: f64 = 3.0e-4;

/// Radius of the bench's set-screw imbalance \[m\]: the threaded holes of a 75 mm rotor-kit disc
/// (assumed; the paper gives only the 3.2 g mass).
pub const BENCH_IMBALANCE_RADIUS: f64 = 0.030;

/// The lab bench of Section 4 (a rotor-kit rig): 560 mm × 10 mm steel shaft, 75 × 35 mm steel disc at
/// 280 mm, 3.2 g set-screw imbalance, rub screw at 240 mm, 84.5 × 25 × 25 cm tank, pinned ends.
///
/// Its lumped quantities are derived from this geometry ([`crate::derived`]): K0 = 3EIL/(a²b²),
/// M = disc mass + the shaft's participating mass, J_D = ½ m R², K_T = GJ/(L − a), K_ZZ = EA/(L − a)
/// in series with the coupling. Damping ratios are borrowed from Table 1.
pub fn bench() -> RigParams {
    use steel::*;
    let length = 0.560;
    let mut rig = RigParams {
        shaft: ShaftParams {
            length,
            diameter: 0.010,
            // derived below
            lateral_stiffness: 0.0,
            axial_stiffness: 0.0,
            torsional_stiffness: 0.0,
            youngs_modulus: YOUNG_MODULUS,
            shear_modulus: SHEAR_MODULUS,
            density: DENSITY,
            bearing_stiffness: crate::params::DEFAULT_BEARING_STIFFNESS,
            coupling_axial_stiffness: BENCH_COUPLING_AXIAL_STIFFNESS,
            bearing_damping: 0.0,
            bearing_stiffness_y: None,
            bearing_damping_y: None,
            top_bearing_stiffness: None,
            top_bearing_stiffness_y: None,
            top_bearing_damping: None,
            top_bearing_damping_y: None,
            material_damping: 1.0e-6,
            beam: BeamTheory::Timoshenko,
        },
        disc: DiscParams {
            // derived below
            mass: 0.0,
            polar_inertia: 0.0,
            radius: 0.0375,
            thickness: 0.035,
            height: 0.280,
            density: DENSITY,
            bore_diameter: 0.0,
        },
        imbalance: ImbalanceParams {
            mass: 3.2e-3,
            radius: BENCH_IMBALANCE_RADIUS,
            angle: 0.0,
        },
        motor: MotorParams {
            inertia: BENCH_MOTOR_INERTIA,
        },
        damping: DampingParams {
            lateral_ratio: 0.0287,
            axial_ratio: 0.0287,
            torsional_ratio: 0.03,
            lateral_coefficient: None,
            torsional_coefficient: None,
        },
        axial_load: AxialLoadParams {
            mean: 0.0,
            amplitude: 0.0,
            bit_factor: 1.0,
            stiffness_model: AxialStiffnessModel::Lateral,
            torque_term: TorqueTerm::None,
        },
        casing: CasingParams {
            clearance: 5.0e-3,
            preload: 0.0,
            length: 0.045,
            contact: bench_contact(),
        },
        rub_screw: RubScrewParams {
            height: 0.240,
            clearance: 1.5e-3,
            preload: 0.0,
            angle: 0.0,
            contact: bench_contact(),
        },
        tank: TankParams {
            shape: TankShape::Rectangular,
            width: 0.845,
            breadth: 0.25,
            height: 0.25,
            floor: -0.06,
        },
        rock: RockParams {
            side: 0.08,
            height: 0.04,
            gap: 0.002,
        },
        bit: BitParams {
            weight_model: WeightModel::Rock,
            radius: 0.005,
            rock_stiffness: BENCH_CONTACT_STIFFNESS,
            ..paper_bit()
        },
        fluid: FluidParams {
            medium: Medium::Air,
            model: FluidModel::Confined,
            density: 1004.0,
            level: 0.14,
            modes: 3,
            excitation_amplitude: 0.0,
            excitation_frequency: 0.0,
            resonance_band: 0.02,
        },
        environment: EnvironmentParams { gravity: GRAVITY },
        hammer: None,
    };
    let lumped = crate::derived::Lumped::from_geometry(&rig);
    lumped.apply(&mut rig, |_| false);
    rig
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::derived::{pinned_static_shape, shaft_participating_mass};

    /// The bench preset is its geometry's: every lumped value derives back bit for bit.
    #[test]
    fn the_bench_preset_is_its_geometry() {
        let bench = crate::presets::bench();
        assert_eq!(
            crate::derived::Lumped::from_geometry(&bench),
            crate::derived::Lumped::of(&bench)
        );
    }

    /// Closed forms: a 20 % thicker shaft is 1.2⁴ as stiff in torsion, and laterally (of
    /// Euler–Bernoulli sections) before the bottom bearing in series; the disc at midspan gives
    /// 48 E I / L³ (with the bearing; and the shear L/(4κGA) of Timoshenko sections) and 17/35 of
    /// the shaft's mass.
    #[test]
    fn closed_forms() {
        let mut rig = crate::presets::bench();
        rig.shaft.beam = BeamTheory::EulerBernoulli;
        let base = crate::derived::Lumped::from_geometry(&rig);
        rig.shaft.diameter *= 1.2;
        let thick = crate::derived::Lumped::from_geometry(&rig);
        let scale = 1.2f64.powi(4);
        let (a, l) = (rig.disc.height, rig.shaft.length);
        let bearing = ((l - a) / l).powi(2) / rig.shaft.bearing_stiffness;
        let bending = |k0: f64| 1.0 / (1.0 / k0 - bearing);
        assert!(
            (bending(thick.lateral_stiffness) / bending(base.lateral_stiffness) / scale - 1.0)
                .abs()
                < 1e-12
        );
        assert!((thick.torsional_stiffness / base.torsional_stiffness / scale - 1.0).abs() < 1e-14);
        let l = rig.shaft.length;
        rig.disc.height = 0.5 * l;
        let mid = crate::derived::Lumped::from_geometry(&rig);
        let i = PI * rig.shaft.diameter.powi(4) / 64.0;
        // 48EI/L³ in series with the bottom bearing, which takes half the load at midspan and
        // moves the disc by half its own yield: 1/K0 = L³/(48EI) + 1/(4 k_b)
        let k = 1.0
            / (l.powi(3) / (48.0 * rig.shaft.youngs_modulus * i)
                + 0.25 / rig.shaft.bearing_stiffness);
        assert!(
            (mid.lateral_stiffness / k - 1.0).abs() < 1e-14,
            "{}",
            mid.lateral_stiffness
        );
        // Timoshenko: each half span's shear force P/2 over L/2 adds L/(4κGA), κ = 6(1 + ν)/(7 +
        // 6ν) with ν = E/(2G) − 1 (Cowper's, solid circle; 0.886 for steel).
        rig.shaft.beam = BeamTheory::Timoshenko;
        let sheared = crate::derived::Lumped::from_geometry(&rig);
        let s = &rig.shaft;
        let nu = s.youngs_modulus / (2.0 * s.shear_modulus) - 1.0;
        let kga =
            6.0 * (1.0 + nu) / (7.0 + 6.0 * nu) * s.shear_modulus * PI * s.diameter.powi(2) / 4.0;
        let k = 1.0 / (1.0 / k + l / (4.0 * kga));
        assert!(
            (sheared.lateral_stiffness / k - 1.0).abs() < 1e-14,
            "{}",
            sheared.lateral_stiffness
        );
        let d = &rig.disc;
        let disc = d.density * PI * d.radius * d.radius * d.thickness;
        let shaft = rig.shaft.density * PI * rig.shaft.diameter.powi(2) / 4.0 * l;
        // measured 1.1e-15 (Simpson's rule on 2000 intervals of a degree-6 polynomial)
        assert!(((mid.mass - disc) / (17.0 / 35.0 * shaft) - 1.0).abs() < 1e-12);
        assert!((mid.polar_inertia - 0.5 * disc * d.radius * d.radius).abs() < 1e-18);
    }

    #[test]
    fn paper_torsional_stiffness_reproduces_f02() {
        // physics-notes §2: K_T = 119.88 N m/rad.
        let p = paper();
        assert!((p.shaft.torsional_stiffness - 119.88).abs() < 0.01);
    }

    #[test]
    fn midspan_participating_mass_is_17_over_35() {
        let m = shaft_participating_mass(1.0, 0.5, 1.0);
        assert!((m - 17.0 / 35.0).abs() < 1e-10, "{m}");
    }

    #[test]
    fn static_shape_is_one_at_the_load_and_zero_at_the_supports() {
        for a in [0.2, 0.28, 0.4] {
            assert!((pinned_static_shape(a, a, 0.56) - 1.0).abs() < 1e-14);
            assert_eq!(pinned_static_shape(0.0, a, 0.56), 0.0);
            assert!(pinned_static_shape(0.56, a, 0.56).abs() < 1e-14);
        }
    }

    #[test]
    fn bench_first_frequency_is_near_the_beam_value() {
        // physics-notes §2: 22.18 Hz (Euler–Bernoulli, rigid disc). The lumped Rayleigh estimate
        // with the static shape lies within 0.5 % of it.
        let p = bench();
        let m = p.disc.mass + p.imbalance.mass;
        let f = (p.shaft.lateral_stiffness / m).sqrt() / (2.0 * PI);
        assert!((f - 22.18).abs() / 22.18 < 5e-3, "{f}");
    }
}
