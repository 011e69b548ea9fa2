//! Regression tests of the rig's contact queries (`geometry::contact`).
//!
//! - The exact casing-bore query against fine parry TriMeshes of the bore (inscribed and
//!   circumscribed polygons, so the exact value is bracketed and, with a facet centred on the
//!   contact direction, recovered to the GJK's precision).
//! - The rub screw's closed form against its parry path, and the parry path of a tilted shaft
//!   against the distance from the tip's centre to the shaft section's segment.
//! - The rock against its closed form.
//! - Properties: invariance under a turn of the whole configuration about the shaft axis, the
//!   material velocity at the contact point, continuity of the gap.
//! - Golden vectors (`tests/data/contact_golden.json`), written by the `#[ignore]`d
//!   `regenerate_golden` from closed forms (and, for tilted discs, an independent maximisation),
//!   never from the code under test: `cargo test -p geometry --test contact_queries -- --ignored`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // a test may fail loudly

use geometry::{BodyState, Contact, RigDimensions, RigGeometry, TankKind, RUB_SCREW_TIP_RADIUS};
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::query;
use parry3d_f64::shape::TriMesh;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::f64::consts::{PI, TAU};

const GOLDEN: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/contact_golden.json"
);

/// Half-length of the shaft section the rub-screw query uses (2 tip radii, `contact.rs`).
const SECTION_HALF: f64 = 2.0 * RUB_SCREW_TIP_RADIUS;

// ---------------------------------------------------------------------------------------------
// The presets' dimensions (`common/mod.rs`).

mod common;
// The measured figures' record (`docs/validation.md`), shared with the workspace's tests.
#[allow(dead_code)]
#[path = "../../tests/figures.rs"]
mod figures;
use common::{bench, paper};

fn preset_dims(name: &str) -> RigDimensions {
    match name {
        "bench" => bench(),
        "paper" => paper(),
        _ => panic!("unknown preset {name}"),
    }
}

fn v3(a: [f64; 3]) -> Vector {
    Vector::new(a[0], a[1], a[2])
}

fn arr(v: Vector) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// A disc or shaft turned by `spin` about z, then tilted by `tilt` about the horizontal axis at
/// `tilt_axis` from x.
fn tilted(spin: f64, tilt: f64, tilt_axis: f64) -> Rotation {
    Rotation::from_axis_angle(Vector::new(tilt_axis.cos(), tilt_axis.sin(), 0.0), tilt)
        * Rotation::from_rotation_z(spin)
}

fn body(position: Vector, rotation: Rotation, velocity: Vector, omega: Vector) -> BodyState {
    BodyState {
        position,
        rotation,
        velocity,
        angular_velocity: omega,
    }
}

// ---------------------------------------------------------------------------------------------
// 1a. The bore against fine TriMeshes.

/// Segments of the bore meshes around the axis.
const MESH_SEGMENTS: usize = 2048;

/// The bore's inner surface over the ring's length, `rings` rings of `MESH_SEGMENTS` vertices at
/// `vertex_radius`, facet k centred on the angle k·2π/N, triangles facing the axis.
fn bore_mesh(g: &RigGeometry, vertex_radius: f64, rings: usize) -> TriMesh {
    let d = &g.dims;
    let n = MESH_SEGMENTS;
    let step = TAU / n as f64;
    let z0 = d.disc_height - 0.5 * d.casing_length;
    let dz = d.casing_length / (rings - 1) as f64;
    let mut vertices = Vec::with_capacity(n * rings);
    for j in 0..rings {
        for k in 0..n {
            let angle = (k as f64 - 0.5) * step;
            vertices.push(Vector::new(
                vertex_radius * angle.cos(),
                vertex_radius * angle.sin(),
                z0 + j as f64 * dz,
            ));
        }
    }
    let mut indices = Vec::with_capacity(2 * n * (rings - 1));
    for j in 0..rings - 1 {
        for k in 0..n {
            let a = (j * n + k) as u32;
            let b = (j * n + (k + 1) % n) as u32;
            let c = ((j + 1) * n + k) as u32;
            let e = ((j + 1) * n + (k + 1) % n) as u32;
            // (c − a) × (b − a) = ẑ × φ̂ = −r̂: facing the axis.
            indices.push([a, c, b]);
            indices.push([b, c, e]);
        }
    }
    TriMesh::new(vertices, indices).unwrap()
}

/// Distance between the disc in `state` and a bore mesh turned by `mesh_angle` about z.
fn mesh_gap(g: &RigGeometry, mesh: &TriMesh, state: &BodyState, mesh_angle: f64) -> f64 {
    let base = g.world_from_disc(state.position, 0.0);
    let pose_disc = Pose::from_parts(base.translation, state.rotation * base.rotation);
    let pose_mesh = Pose::from_parts(Vector::ZERO, Rotation::from_rotation_z(mesh_angle));
    query::distance(&pose_disc, &g.disc, &pose_mesh, mesh)
        .unwrap()
        .distance
}

/// The disc states the mesh validation uses: centred, offset in 12 directions at two offsets,
/// tilted by up to 1e-3 rad about several axes with several offsets.
fn mesh_states(g: &RigGeometry) -> Vec<(&'static str, BodyState)> {
    let d = &g.dims;
    let h = d.disc_height;
    let cl = d.casing_clearance;
    let zero = Vector::ZERO;
    let mut out = vec![(
        "centred",
        body(Vector::new(0.0, 0.0, h), Rotation::IDENTITY, zero, zero),
    )];
    for i in 0..12 {
        let phi = 0.1 + i as f64 * TAU / 12.0;
        for frac in [0.5, 0.9] {
            let r = frac * cl;
            out.push((
                "offset",
                body(
                    Vector::new(r * phi.cos(), r * phi.sin(), h),
                    Rotation::from_rotation_z(0.3 * i as f64),
                    zero,
                    zero,
                ),
            ));
        }
    }
    // Tilts leave the disc inside the bore: the tilt adds up to H·τ + R τ²/2 to the reach.
    let tilt_reach = 0.5 * d.disc_thickness * 1e-3 + 0.5 * d.disc_radius * 1e-6;
    let r_max = (cl - tilt_reach) * 0.8;
    for (i, (tilt, axis, frac)) in [
        (1e-3, 0.0, 0.0),
        (1e-3, 0.7, 0.5),
        (5e-4, 2.0, 0.9),
        (1e-3, 4.0, 0.2),
        (2e-4, 5.5, 0.7),
        (1e-3, 1.0, 1e-3),
    ]
    .into_iter()
    .enumerate()
    {
        let phi = 0.4 + 1.3 * i as f64;
        let r = frac * r_max.max(0.0);
        out.push((
            "tilted",
            body(
                Vector::new(r * phi.cos(), r * phi.sin(), h + 1e-4 * i as f64),
                tilted(0.2 * i as f64, tilt, axis),
                zero,
                zero,
            ),
        ));
    }
    out
}

#[test]
fn bore_query_agrees_with_fine_trimeshes() {
    let mut report = String::new();
    let mut worst = 0.0f64;
    for name in ["bench", "paper"] {
        let g = RigGeometry::new(preset_dims(name)).unwrap();
        let rb = g.casing_bore_radius;
        let half_step = PI / MESH_SEGMENTS as f64;
        // Inscribed: vertices on the bore, facets inside it by up to the sagitta.
        let sagitta = rb * (1.0 - half_step.cos());
        let inscribed = bore_mesh(&g, rb, 4);
        // Circumscribed: facets tangent to the bore at their centres, vertices outside it.
        let circumscribed = bore_mesh(&g, rb / half_step.cos(), 4);
        let excess = rb * (1.0 / half_step.cos() - 1.0);
        let (mut worst_aligned, mut worst_bracket) = (0.0f64, 0.0f64);
        for (kind, state) in mesh_states(&g) {
            let exact = g.casing_contact(&state).unwrap();
            assert!(exact.gap > 0.0, "{name} {kind}: {exact:?}");
            let contact_angle = exact.normal.y.atan2(exact.normal.x);
            // A facet centred on the contact direction: the inscribed one lies the sagitta inside
            // the bore there, the circumscribed one touches it at the contact point.
            let insc_aligned = mesh_gap(&g, &inscribed, &state, contact_angle) + sagitta;
            let circ_aligned = mesh_gap(&g, &circumscribed, &state, contact_angle);
            for m in [insc_aligned, circ_aligned] {
                worst_aligned = worst_aligned.max((m - exact.gap).abs());
                assert!(
                    (m - exact.gap).abs() < MESH_TOLERANCE,
                    "{name} {kind}: mesh {m:e} exact {:e} ({state:?})",
                    exact.gap
                );
            }
            // Any mesh orientation brackets the exact gap: gap − sagitta ≤ inscribed ≤ gap ≤
            // circumscribed ≤ gap + excess.
            for angle in [0.0, 0.37 * half_step, 1.0 * half_step] {
                let insc = mesh_gap(&g, &inscribed, &state, angle);
                let circ = mesh_gap(&g, &circumscribed, &state, angle);
                let violation = [
                    exact.gap - sagitta - insc,
                    insc - exact.gap,
                    exact.gap - circ,
                    circ - exact.gap - excess,
                ]
                .into_iter()
                .fold(f64::NEG_INFINITY, f64::max);
                worst_bracket = worst_bracket.max(violation);
                assert!(
                    violation < MESH_TOLERANCE,
                    "{name} {kind} mesh angle {angle}: inscribed {insc:e} circumscribed \
                     {circ:e} exact {:e}",
                    exact.gap
                );
            }
        }
        report += &format!(
            "{name}: R_bore = {rb} m, N = {MESH_SEGMENTS}: sagitta {sagitta:.3e} m, worst \
             |mesh (aligned, corrected) − exact| = {worst_aligned:.3e} m, worst bracket \
             violation = {worst_bracket:.3e} m\n"
        );
        worst = worst.max(worst_aligned);
    }
    eprintln!("{report}");
    figures::figure(
        "geometry.bore_vs_trimesh",
        "exact casing-bore gap against parry's distance to fine TriMeshes of the bore (N = 2048, faceting corrected; bench and paper, largest difference)",
        format!("{worst:.1e} m"),
    );
}

/// Agreement asserted between the exact bore query and the corrected TriMesh distance \[m\]. parry's
/// GJK distance between a cylinder and a triangle stops at a tolerance of its own: measured
/// 2.1e-11 m on the bench's bore and 2.3e-14 m on the paper's (worst over the states of
/// `mesh_states`). 2e-10 m is 10× the worst measured and 250× below the faceting error the
/// correction removes (the sagitta, 5.0e-8 m on the bench's bore, 1.8e-7 m on the paper's, at
/// N = 2048).
const MESH_TOLERANCE: f64 = 2e-10;

// ---------------------------------------------------------------------------------------------
// 1b. Rub screw: closed form vs parry; tilted shaft vs the segment distance.

/// The rub-screw contact from the distance of the tip's centre to the shaft section's segment.
fn screw_expectation(g: &RigGeometry, s: &BodyState) -> Option<Contact> {
    let tip = g.rub_screw_tip_in_world();
    let axis = s.rotation * Vector::Z;
    let along = (tip - s.position).dot(axis);
    if along.abs() > SECTION_HALF {
        return None;
    }
    let foot = s.position + axis * along;
    let radial = tip - foot;
    let distance = radial.length();
    let normal = radial / distance;
    let point = foot + normal * g.dims.shaft_radius;
    Some(Contact {
        gap: distance - g.dims.shaft_radius - RUB_SCREW_TIP_RADIUS,
        point,
        normal,
        relative_velocity: s.velocity + s.angular_velocity.cross(point - s.position),
    })
}

fn max_diff(a: &Contact, b: &Contact) -> (f64, f64, f64, f64) {
    (
        (a.gap - b.gap).abs(),
        (a.normal - b.normal).length(),
        (a.point - b.point).length(),
        (a.relative_velocity - b.relative_velocity).length(),
    )
}

#[test]
fn rub_screw_closed_form_matches_parry_and_tilted_parry_matches_segment_distance() {
    let mut worst_closed = [0.0f64; 4];
    let mut worst_tilted = [0.0f64; 4];
    let mut rng = Lcg(7);
    for &angle in &[0.0, 1.0, 2.5, -2.0, PI] {
        for &clearance in &[0.5e-3, 1.0e-3, 1.5e-3] {
            let mut d = bench();
            d.rub_screw_angle = angle;
            d.rub_screw_clearance = clearance;
            let g = RigGeometry::new(d).unwrap();
            let dir = Vector::new(angle.cos(), angle.sin(), 0.0);
            let side = Vector::new(-angle.sin(), angle.cos(), 0.0);
            for k in 0..20 {
                // From apart (2 clearances) to 0.2 mm in penetration, slightly off the line.
                let toward = clearance * (-1.0 + 0.15 * k as f64) + 0.2e-3 * (k % 3) as f64;
                let position = dir * toward
                    + side * rng.range(-0.3e-3, 0.3e-3)
                    + Vector::new(0.0, 0.0, d.rub_screw_height + rng.range(-5e-3, 5e-3));
                let velocity = Vector::new(
                    rng.range(-0.1, 0.1),
                    rng.range(-0.1, 0.1),
                    rng.range(-0.01, 0.01),
                );
                let omega = Vector::new(0.0, 0.0, rng.range(-170.0, 170.0));
                let spin = rng.range(0.0, TAU);
                let s = body(position, Rotation::from_rotation_z(spin), velocity, omega);
                let closed = g.rub_screw_contact(&s).unwrap();
                let parry = g.rub_screw_contact_parry(&s).unwrap();
                let (dg, dn, dp, dv) = max_diff(&closed, &parry);
                for (w, x) in worst_closed.iter_mut().zip([dg, dn, dp, dv]) {
                    *w = w.max(x);
                }
                assert!(
                    dg <= 1e-10 && dn <= 1e-10 && dp <= 1e-10,
                    "untilted {s:?}: closed {closed:?} parry {parry:?}"
                );
                let expected = screw_expectation(&g, &s).unwrap();
                assert!(
                    (closed.gap - expected.gap).abs() < 1e-15
                        && (closed.point - expected.point).length() < 1e-15
                );
                // The same state tilted: parry against the segment distance.
                let tilt = rng.range(0.0, 1e-3);
                let ts = BodyState {
                    rotation: tilted(spin, tilt, rng.range(0.0, TAU)),
                    ..s
                };
                let got = g.rub_screw_contact(&ts).unwrap();
                let expected = screw_expectation(&g, &ts).unwrap();
                let (dg, dn, dp, dv) = max_diff(&got, &expected);
                for (w, x) in worst_tilted.iter_mut().zip([dg, dn, dp, dv]) {
                    *w = w.max(x);
                }
                assert!(
                    dg <= PARRY_TOLERANCE && dn <= 1e-7 && dp <= PARRY_TOLERANCE,
                    "tilted {ts:?}: parry {got:?} segment {expected:?}"
                );
            }
            // Beyond the section: both paths report no contact.
            for dz in [-1.01 * SECTION_HALF, 1.01 * SECTION_HALF] {
                let s = body(
                    Vector::new(0.0, 0.0, d.rub_screw_height + dz),
                    tilted(0.0, 1e-4, 0.5),
                    Vector::ZERO,
                    Vector::ZERO,
                );
                assert!(g.rub_screw_contact(&s).is_none(), "{s:?}");
                let s = BodyState {
                    rotation: Rotation::IDENTITY,
                    ..s
                };
                assert!(g.rub_screw_contact(&s).is_none());
                assert!(g.rub_screw_contact_parry(&s).is_none());
            }
        }
    }
    eprintln!(
        "rub screw, closed form vs parry (untilted): |Δgap| ≤ {:.2e} m, |Δn| ≤ {:.2e}, \
         |Δpoint| ≤ {:.2e} m, |Δv| ≤ {:.2e} m/s",
        worst_closed[0], worst_closed[1], worst_closed[2], worst_closed[3]
    );
    eprintln!(
        "rub screw, parry vs segment distance (tilted ≤ 1e-3 rad): |Δgap| ≤ {:.2e} m, |Δn| ≤ \
         {:.2e}, |Δpoint| ≤ {:.2e} m, |Δv| ≤ {:.2e} m/s",
        worst_tilted[0], worst_tilted[1], worst_tilted[2], worst_tilted[3]
    );
}

/// Agreement asserted for parry's convex queries (capsule–ball, ball–cuboid) against their closed
/// forms \[m\]. parry treats a ball against these by projecting its centre onto the other shape, in
/// closed form: measured ≤ 4e-18 m (rub screw, tilted) and ≤ 2e-17 m (rock) in gap and point.
/// The stack notes quote 4e-10 m for general convex pairs (GJK/EPA); 1e-12 m (1e-12 of the
/// rig's size, as the closed forms) leaves that route out but keeps 5 decades of margin.
const PARRY_TOLERANCE: f64 = 1e-12;

// ---------------------------------------------------------------------------------------------
// 1c. Rock.

/// The bit's ball against the rock cuboid in closed form (the clamp of the ball's centre onto the
/// box; inside it, the nearest face).
fn rock_expectation(d: &RigDimensions, s: &BodyState) -> Contact {
    let rs = d.shaft_radius;
    let b = s.position + Vector::new(0.0, 0.0, rs);
    let centre = Vector::new(0.0, 0.0, -d.rock_gap - 0.5 * d.rock_height);
    let half = Vector::new(0.5 * d.rock_side, 0.5 * d.rock_side, 0.5 * d.rock_height);
    let local = b - centre;
    let clamped = local.clamp(-half, half);
    let (gap, normal) = if clamped != local {
        let to = clamped - local;
        let dist = to.length();
        (dist - rs, to / dist)
    } else {
        // Inside: the nearest face.
        let depths = [
            half.x - local.x,
            half.x + local.x,
            half.y - local.y,
            half.y + local.y,
            half.z - local.z,
            half.z + local.z,
        ];
        let outward = [
            Vector::X,
            -Vector::X,
            Vector::Y,
            -Vector::Y,
            Vector::Z,
            -Vector::Z,
        ];
        let (i, depth) =
            depths
                .iter()
                .copied()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |a, (i, x)| if x < a.1 { (i, x) } else { a },
                );
        (-depth - rs, -outward[i])
    };
    let point = b + normal * rs;
    Contact {
        gap,
        point,
        normal,
        relative_velocity: s.velocity + s.angular_velocity.cross(point - s.position),
    }
}

#[test]
fn rock_gap_is_height_above_the_rock_and_penetration_below() {
    for name in ["bench", "paper"] {
        let d = preset_dims(name);
        let g = RigGeometry::new(d).unwrap();
        for (i, z) in [
            0.01, 2e-3, 1e-9, 0.0, -1e-9, -1e-6, -1e-3, -1.9e-3, -2.0e-3, -2.5e-3, -3e-3,
        ]
        .into_iter()
        .enumerate()
        {
            let x = 0.003 * (i as f64 - 5.0);
            let s = body(
                Vector::new(x, -0.5 * x, z),
                tilted(0.3 * i as f64, 1e-3 * (i % 2) as f64, 0.2),
                Vector::new(0.01, -0.02, -0.05),
                Vector::new(0.0, 0.0, 100.0),
            );
            let c = g.rock_contact(&s).unwrap();
            let gap = z + d.rock_gap;
            assert!(
                (c.gap - gap).abs() < PARRY_TOLERANCE,
                "{name} z = {z}: {c:?}"
            );
            if gap.abs() > 1e-15 {
                assert_eq!(c.gap < 0.0, gap < 0.0, "{c:?}");
            }
            assert!((c.normal + Vector::Z).length() < 1e-12, "{c:?}");
            let e = rock_expectation(&d, &s);
            let (dg, dn, dp, dv) = max_diff(&c, &e);
            assert!(
                dg < PARRY_TOLERANCE && dn < 1e-9 && dp < PARRY_TOLERANCE && dv < 1e-6,
                "{c:?} vs {e:?}"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// 1d. Properties.

fn config() -> Config {
    Config {
        cases: 256,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(0x5eed_c0de),
        ..Config::default()
    }
}

fn rotated(s: &BodyState, alpha: f64) -> BodyState {
    let q = Rotation::from_rotation_z(alpha);
    BodyState {
        position: q * s.position,
        rotation: q * s.rotation,
        velocity: q * s.velocity,
        angular_velocity: q * s.angular_velocity,
    }
}

/// Compares a contact of a turned configuration with the turned contact.
fn assert_turned(a: &Contact, b: &Contact, alpha: f64, tol: f64) -> Result<(), TestCaseError> {
    let q = Rotation::from_rotation_z(alpha);
    prop_assert!((a.gap - b.gap).abs() <= tol, "gap {} vs {}", a.gap, b.gap);
    prop_assert!((q * a.normal - b.normal).length() <= 1e-9, "{a:?} {b:?}");
    prop_assert!((q * a.point - b.point).length() <= tol, "{a:?} {b:?}");
    let dv = (q * a.relative_velocity - b.relative_velocity).length();
    prop_assert!(
        dv <= 1e-9 * (1.0 + a.relative_velocity.length()),
        "{a:?} {b:?}"
    );
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn disc_state(
    g: &RigGeometry,
    r_frac: f64,
    phi: f64,
    dz: f64,
    spin: f64,
    tilt: f64,
    tilt_axis: f64,
    vel: [f64; 3],
    omega: [f64; 3],
) -> BodyState {
    let r = r_frac * g.dims.casing_clearance;
    body(
        Vector::new(r * phi.cos(), r * phi.sin(), g.dims.disc_height + dz),
        tilted(spin, tilt, tilt_axis),
        v3(vel),
        v3(omega),
    )
}

fn vel() -> impl Strategy<Value = [f64; 3]> {
    [-1.0..1.0f64, -1.0..1.0f64, -0.1..0.1f64]
}

fn omega() -> impl Strategy<Value = [f64; 3]> {
    [-1.0..1.0f64, -1.0..1.0f64, -200.0..200.0f64]
}

proptest! {
    #![proptest_config(config())]

    /// Turning the disc's state about the shaft axis turns its bore contact, gap unchanged.
    #[test]
    fn casing_contact_turns_with_the_configuration(
        preset in prop::sample::select(vec!["bench", "paper"]),
        r_frac in 0.01..1.5f64, phi in 0.0..TAU, dz in -0.004..0.004f64, spin in 0.0..TAU,
        tilt in prop::sample::select(vec![0.0, 1e-5, 1e-4, 1e-3]), tilt_axis in 0.0..TAU,
        vel in vel(), omega in omega(), alpha in -PI..PI,
    ) {
        let g = RigGeometry::new(preset_dims(preset)).unwrap();
        let s = disc_state(&g, r_frac, phi, dz, spin, tilt, tilt_axis, vel, omega);
        let a = g.casing_contact(&s).unwrap();
        let b = g.casing_contact(&rotated(&s, alpha)).unwrap();
        assert_turned(&a, &b, alpha, 1e-12)?;
    }

    /// Turning the shaft's state and the screw's direction together turns the screw contact.
    #[test]
    fn rub_screw_contact_turns_with_the_configuration(
        screw in 0.0..TAU, toward in -2e-3..1.7e-3f64, side in -1e-3..1e-3f64,
        dz in -5.9e-3..5.9e-3f64, spin in 0.0..TAU,
        tilt in prop::sample::select(vec![0.0, 1e-4, 1e-3]), tilt_axis in 0.0..TAU,
        vel in vel(), omega in omega(), alpha in -PI..PI,
    ) {
        let mut d = bench();
        d.rub_screw_angle = screw;
        let g = RigGeometry::new(d).unwrap();
        let dir = Vector::new(screw.cos(), screw.sin(), 0.0);
        let lateral = Vector::new(-screw.sin(), screw.cos(), 0.0);
        let s = body(
            dir * toward + lateral * side + Vector::new(0.0, 0.0, d.rub_screw_height + dz),
            tilted(spin, tilt, tilt_axis), v3(vel), v3(omega),
        );
        d.rub_screw_angle = screw + alpha;
        let turned = RigGeometry::new(d).unwrap();
        let a = g.rub_screw_contact(&s).unwrap();
        let b = turned.rub_screw_contact(&rotated(&s, alpha)).unwrap();
        let tol = if tilt == 0.0 { 1e-12 } else { PARRY_TOLERANCE };
        assert_turned(&a, &b, alpha, tol)?;
    }

    /// The relative velocity is the disc's material velocity at the contact point, v + ω × (p − c);
    /// a pure spin slides the untilted rim at R·ω along the circumference.
    #[test]
    fn relative_velocity_is_the_material_velocity_at_the_point(
        preset in prop::sample::select(vec!["bench", "paper"]),
        r_frac in 0.0..1.5f64, phi in 0.0..TAU, spin in 0.0..TAU,
        tilt in prop::sample::select(vec![0.0, 1e-4, 1e-3]), tilt_axis in 0.0..TAU,
        vel in vel(), omega in omega(),
    ) {
        let g = RigGeometry::new(preset_dims(preset)).unwrap();
        let s = disc_state(&g, r_frac, phi, 0.0, spin, tilt, tilt_axis, vel, omega);
        let c = g.casing_contact(&s).unwrap();
        let expected = s.velocity + s.angular_velocity.cross(c.point - s.position);
        prop_assert!((c.relative_velocity - expected).length() <= 1e-12 * (1.0 + expected.length()));
        // Pure spin of an untilted disc: the rim's surface speed, tangent to the bore.
        let spin_only = BodyState {
            rotation: Rotation::from_rotation_z(spin),
            velocity: Vector::ZERO,
            angular_velocity: Vector::new(0.0, 0.0, omega[2]),
            ..s
        };
        let c = g.casing_contact(&spin_only).unwrap();
        let surface = g.dims.disc_radius * omega[2];
        let tangent = Vector::Z.cross(c.normal);
        prop_assert!((c.relative_velocity - tangent * surface).length() <= 1e-12 * (1.0 + surface.abs()));
        // The shaft at the rub screw: its surface speed r_s·ω at the tip.
        let d = bench();
        let shaft = body(
            Vector::new(vel[0] * 1e-3, vel[1] * 1e-3, d.rub_screw_height),
            Rotation::from_rotation_z(spin), Vector::ZERO, Vector::new(0.0, 0.0, omega[2]),
        );
        let c = RigGeometry::new(d).unwrap().rub_screw_contact(&shaft).unwrap();
        let tangent = Vector::Z.cross(c.normal);
        prop_assert!((c.relative_velocity - tangent * d.shaft_radius * omega[2]).length() <= 1e-12 * (1.0 + omega[2].abs()));
    }

    /// The gap is 1-Lipschitz in the body's displacement and continuous in its tilt.
    #[test]
    fn gap_is_continuous(
        preset in prop::sample::select(vec!["bench", "paper"]),
        r_frac in 0.0..1.5f64, phi in 0.0..TAU, spin in 0.0..TAU,
        tilt in 0.0..1e-3f64, tilt_axis in 0.0..TAU,
        step in [-1e-7..1e-7f64, -1e-7..1e-7f64, -1e-7..1e-7f64], dtilt in -1e-7..1e-7f64,
    ) {
        let g = RigGeometry::new(preset_dims(preset)).unwrap();
        let z = [0.0; 3];
        let s = disc_state(&g, r_frac, phi, 0.0, spin, tilt, tilt_axis, z, z);
        let moved = BodyState { position: s.position + v3(step), ..s };
        let a = g.casing_contact(&s).unwrap().gap;
        let b = g.casing_contact(&moved).unwrap().gap;
        prop_assert!((a - b).abs() <= v3(step).length() * (1.0 + 1e-6) + 1e-15, "{a} {b}");
        let turned = BodyState { rotation: tilted(spin, tilt + dtilt, tilt_axis), ..s };
        let c = g.casing_contact(&turned).unwrap().gap;
        let arm = g.dims.disc_radius + 0.5 * g.dims.disc_thickness;
        prop_assert!((a - c).abs() <= arm * dtilt.abs() + 1e-15, "{a} {c}");
        // Rub screw and rock.
        let d = bench();
        let g = RigGeometry::new(d).unwrap();
        let shaft = body(
            Vector::new(1e-3 * phi.cos(), 1e-3 * phi.sin(), d.rub_screw_height),
            tilted(spin, tilt, tilt_axis), Vector::ZERO, Vector::ZERO,
        );
        let a = g.rub_screw_contact(&shaft).unwrap().gap;
        let b = g.rub_screw_contact(&BodyState { position: shaft.position + v3(step), ..shaft }).unwrap().gap;
        let slack = if tilt == 0.0 { 1e-15 } else { 2.0 * PARRY_TOLERANCE };
        prop_assert!((a - b).abs() <= v3(step).length() + slack, "{a} {b}");
        let bit = body(Vector::new(0.0, 0.0, -1e-3 * r_frac), Rotation::IDENTITY, Vector::ZERO, Vector::ZERO);
        let a = g.rock_contact(&bit).unwrap().gap;
        let b = g.rock_contact(&BodyState { position: bit.position + v3(step), ..bit }).unwrap().gap;
        prop_assert!((a - b).abs() <= v3(step).length() + 1e-15, "{a} {b}");
    }
}

// ---------------------------------------------------------------------------------------------
// 2. Golden vectors.

/// Deterministic pseudo-random numbers (Knuth's MMIX LCG).
struct Lcg(u64);

impl Lcg {
    fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
struct DimsJson {
    shaft_length: f64,
    shaft_radius: f64,
    disc_radius: f64,
    disc_thickness: f64,
    disc_height: f64,
    casing_clearance: f64,
    casing_length: f64,
    rub_screw_height: f64,
    rub_screw_angle: f64,
    rub_screw_clearance: f64,
    tank_kind: String,
    tank_width: f64,
    tank_breadth: f64,
    tank_height: f64,
    tank_floor: f64,
    rock_side: f64,
    rock_height: f64,
    rock_gap: f64,
}

impl From<RigDimensions> for DimsJson {
    fn from(d: RigDimensions) -> Self {
        DimsJson {
            shaft_length: d.shaft_length,
            shaft_radius: d.shaft_radius,
            disc_radius: d.disc_radius,
            disc_thickness: d.disc_thickness,
            disc_height: d.disc_height,
            casing_clearance: d.casing_clearance,
            casing_length: d.casing_length,
            rub_screw_height: d.rub_screw_height,
            rub_screw_angle: d.rub_screw_angle,
            rub_screw_clearance: d.rub_screw_clearance,
            tank_kind: match d.tank_kind {
                TankKind::Cylindrical => "cylindrical",
                TankKind::Rectangular => "rectangular",
            }
            .into(),
            tank_width: d.tank_width,
            tank_breadth: d.tank_breadth,
            tank_height: d.tank_height,
            tank_floor: d.tank_floor,
            rock_side: d.rock_side,
            rock_height: d.rock_height,
            rock_gap: d.rock_gap,
        }
    }
}

impl DimsJson {
    fn dims(&self) -> RigDimensions {
        RigDimensions {
            shaft_length: self.shaft_length,
            shaft_radius: self.shaft_radius,
            disc_radius: self.disc_radius,
            disc_thickness: self.disc_thickness,
            disc_height: self.disc_height,
            casing_clearance: self.casing_clearance,
            casing_length: self.casing_length,
            rub_screw_height: self.rub_screw_height,
            rub_screw_angle: self.rub_screw_angle,
            rub_screw_clearance: self.rub_screw_clearance,
            tank_kind: match self.tank_kind.as_str() {
                "cylindrical" => TankKind::Cylindrical,
                _ => TankKind::Rectangular,
            },
            tank_width: self.tank_width,
            tank_breadth: self.tank_breadth,
            tank_height: self.tank_height,
            tank_floor: self.tank_floor,
            rock_side: self.rock_side,
            rock_height: self.rock_height,
            rock_gap: self.rock_gap,
        }
    }
}

/// Changes to a preset's dimensions for one case (the rub screw's direction and clearance).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct Overrides {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rub_screw_angle: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rub_screw_clearance: Option<f64>,
    /// The presets' tanks end below the disc: the tank-wall cases raise their walls \[m\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    tank_height: Option<f64>,
}

/// The contact law of a case, in the twin's `ContactParams` fields.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Law {
    stiffness: f64,
    friction: f64,
    damping: f64,
    slip_velocity: f64,
    friction_model: String,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
struct Input {
    /// The body's reference point (the shaft axis at the station) \[m\].
    position: [f64; 3],
    /// Orientation as a quaternion [x, y, z, w]: `tilt` about (cos tilt_axis, sin tilt_axis, 0)
    /// after `spin_angle` about z.
    rotation: [f64; 4],
    spin_angle: f64,
    tilt: f64,
    tilt_axis: f64,
    velocity: [f64; 3],
    angular_velocity: [f64; 3],
}

#[derive(Clone, Debug, Serialize, Deserialize)]
struct Expected {
    contact: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    gap: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    point: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    normal: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    relative_velocity: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    normal_force: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    friction: Option<[f64; 3]>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
struct Case {
    id: String,
    category: String,
    /// "casing", "rub_screw", "rock" or "tank_wall".
    pair: String,
    preset: String,
    #[serde(default)]
    overrides: Overrides,
    input: Input,
    law: Law,
    /// δ_ax \[m\].
    preload: f64,
    expected: Expected,
    /// Whether the expectation is a closed form.
    analytic: bool,
    /// Where the expectation comes from (a key of `Golden::sources`).
    source: String,
    /// Agreement the query must reach in gap and point \[m\], and in the normal \[-\].
    tol_length: f64,
    tol_normal: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
struct Golden {
    description: String,
    /// What each case's `source` key means.
    sources: BTreeMap<String, String>,
    presets: BTreeMap<String, DimsJson>,
    cases: Vec<Case>,
}

// -- Closed forms of the generator (independent of `geometry::contact`). --

/// The untilted disc against the bore: the rim reaches R beyond the centre along the offset; the
/// contact point is in the disc's mid-plane.
fn casing_closed_form(d: &RigDimensions, s: &BodyState) -> Option<Contact> {
    let c = s.position;
    if (c.z - d.disc_height).abs() > 0.5 * d.casing_length {
        return None;
    }
    let r = (c.x * c.x + c.y * c.y).sqrt();
    let (ux, uy) = if r > 0.0 {
        (c.x / r, c.y / r)
    } else {
        (1.0, 0.0)
    };
    let point = Vector::new(c.x + d.disc_radius * ux, c.y + d.disc_radius * uy, c.z);
    Some(Contact {
        gap: d.disc_radius + d.casing_clearance - r - d.disc_radius,
        point,
        normal: Vector::new(ux, uy, 0.0),
        relative_velocity: s.velocity + s.angular_velocity.cross(point - c),
    })
}

/// The tilted disc against the bore: the farthest point from the axis on the two rim circles
/// P(θ) = c + t·a + R(cos θ e1 + sin θ e2), t = ±H (a convex body's farthest point is on them),
/// found by a 720-point grid in θ and Newton on d|P_xy|²/dθ = 0.
fn casing_tilted(d: &RigDimensions, s: &BodyState) -> Option<Contact> {
    let (point, reach) = farthest_rim_point(d, s);
    if (point.z - d.disc_height).abs() > 0.5 * d.casing_length {
        return None;
    }
    Some(Contact {
        gap: d.disc_radius + d.casing_clearance - reach,
        point,
        normal: Vector::new(point.x / reach, point.y / reach, 0.0),
        relative_velocity: s.velocity + s.angular_velocity.cross(point - s.position),
    })
}

/// The tilted disc's farthest point from the axis and its reach: the maximum of |P_xy| over the
/// two rim circles P(θ) = c + t·a + R(cos θ e1 + sin θ e2), t = ±H (a convex body's farthest
/// point is on them), by a 720-point grid in θ and Newton on d|P_xy|²/dθ = 0.
fn farthest_rim_point(d: &RigDimensions, s: &BodyState) -> (Vector, f64) {
    let c = s.position;
    let a = s.rotation * Vector::Z;
    let e1 = s.rotation * Vector::X;
    let e2 = s.rotation * Vector::Y;
    let rd = d.disc_radius;
    let mut best = (f64::NEG_INFINITY, Vector::ZERO);
    for t in [0.5 * d.disc_thickness, -0.5 * d.disc_thickness] {
        let p = |th: f64| c + a * t + (e1 * th.cos() + e2 * th.sin()) * rd;
        let g = |th: f64| {
            let q = p(th);
            q.x * q.x + q.y * q.y
        };
        let n = 720;
        let mut th = (0..n)
            .map(|i| i as f64 * TAU / n as f64)
            .fold((f64::NEG_INFINITY, 0.0), |b, th| {
                let v = g(th);
                if v > b.0 {
                    (v, th)
                } else {
                    b
                }
            })
            .1;
        for _ in 0..30 {
            let q = p(th);
            let dq = (e2 * th.cos() - e1 * th.sin()) * rd;
            let ddq = -(e1 * th.cos() + e2 * th.sin()) * rd;
            let g1 = q.x * dq.x + q.y * dq.y;
            let g2 = dq.x * dq.x + dq.y * dq.y + q.x * ddq.x + q.y * ddq.y;
            if g2 >= 0.0 {
                break;
            }
            th -= g1 / g2;
        }
        let q = p(th);
        let reach = (q.x * q.x + q.y * q.y).sqrt();
        if reach > best.0 {
            best = (reach, q);
        }
    }
    let (reach, point) = best;
    (point, reach)
}

/// The disc against a cylindrical tank's wall of radius W (see `TANK_CYLINDER_SOURCE`,
/// `TANK_TILTED_SOURCE`).
fn tank_cylinder_expected(d: &RigDimensions, s: &BodyState) -> Option<Contact> {
    let a = s.rotation * Vector::Z;
    let c = s.position;
    let (point, reach) = if a.x == 0.0 && a.y == 0.0 {
        let r = (c.x * c.x + c.y * c.y).sqrt();
        let u = Vector::new(c.x / r, c.y / r, 0.0);
        (c + u * d.disc_radius, r + d.disc_radius)
    } else {
        farthest_rim_point(d, s)
    };
    tank_height_range(d, point)?;
    Some(Contact {
        gap: d.tank_width - reach,
        point,
        normal: Vector::new(point.x / reach, point.y / reach, 0.0),
        relative_velocity: s.velocity + s.angular_velocity.cross(point - c),
    })
}

/// The disc against a rectangular tank's walls (see `TANK_BOX_SOURCE`).
fn tank_box_expected(d: &RigDimensions, s: &BodyState) -> Option<Contact> {
    let a = s.rotation * Vector::Z;
    let c = s.position;
    let walls = [
        (Vector::X, 0.5 * d.tank_width),
        (-Vector::X, 0.5 * d.tank_width),
        (Vector::Y, 0.5 * d.tank_breadth),
        (-Vector::Y, 0.5 * d.tank_breadth),
    ];
    let (gap, point, n) = walls
        .into_iter()
        .map(|(n, h)| {
            let radial = n - a * a.dot(n);
            let mut p = c + radial / radial.length() * d.disc_radius;
            if a.dot(n) != 0.0 {
                p += a * (a.dot(n).signum() * 0.5 * d.disc_thickness);
            }
            (h - p.dot(n), p, n)
        })
        .min_by(|x, y| x.0.total_cmp(&y.0))?;
    tank_height_range(d, point)?;
    Some(Contact {
        gap,
        point,
        normal: n,
        relative_velocity: s.velocity + s.angular_velocity.cross(point - c),
    })
}

fn tank_height_range(d: &RigDimensions, point: Vector) -> Option<()> {
    (point.z >= d.tank_floor && point.z <= d.tank_floor + d.tank_height).then_some(())
}

/// The shaft section's segment against the tip's centre (as `screw_expectation`, from the
/// dimensions alone).
fn screw_closed_form(d: &RigDimensions, s: &BodyState) -> Option<Contact> {
    let rho = d.shaft_radius + d.rub_screw_clearance + RUB_SCREW_TIP_RADIUS;
    let tip = Vector::new(
        rho * d.rub_screw_angle.cos(),
        rho * d.rub_screw_angle.sin(),
        d.rub_screw_height,
    );
    let axis = s.rotation * Vector::Z;
    let along = (tip - s.position).dot(axis);
    if along.abs() > SECTION_HALF {
        return None;
    }
    let foot = s.position + axis * along;
    let radial = tip - foot;
    let distance = radial.length();
    let normal = radial / distance;
    let point = foot + normal * d.shaft_radius;
    Some(Contact {
        gap: distance - d.shaft_radius - RUB_SCREW_TIP_RADIUS,
        point,
        normal,
        relative_velocity: s.velocity + s.angular_velocity.cross(point - s.position),
    })
}

/// F_N and friction of the law on a contact, written out from the law's definition.
fn law_force(law: &Law, preload: f64, c: &Contact) -> (f64, Vector) {
    let n = c.normal;
    let v = c.relative_velocity;
    let v_n = v.dot(n);
    // Elastic force plus the damper, capped by the elastic force (continuous at onset, F_N ≥ 0).
    let fnorm = if preload - c.gap > 0.0 {
        let elastic = law.stiffness * (preload - c.gap);
        elastic + (law.damping * v_n).max(-elastic).min(elastic)
    } else {
        0.0
    };
    if fnorm == 0.0 || law.friction == 0.0 {
        return (fnorm, Vector::ZERO);
    }
    let s = v - n * v_n;
    let mu_fn = law.friction * fnorm;
    let vs2 = law.slip_velocity * law.slip_velocity;
    let friction = match law.friction_model.as_str() {
        "coulomb" => -s * (mu_fn / (s.length_squared() + vs2).sqrt()),
        "paper" => {
            // The shaft axis projected on the tangent plane carries the axial part.
            let t = Vector::Z - n * n.z;
            let axial = if t.length() > 1e-12 {
                let t = t / t.length();
                t * s.dot(t)
            } else {
                Vector::ZERO
            };
            let circ = s - axial;
            -circ * (mu_fn / (circ.length_squared() + vs2).sqrt())
                - axial * (mu_fn / (axial.length_squared() + vs2).sqrt())
        }
        m => panic!("friction model {m}"),
    };
    (fnorm, friction)
}

struct Generator {
    rng: Lcg,
    cases: Vec<Case>,
}

impl Generator {
    /// A contact law for the `k`-th case: the preset's stiffness, μ = 0.2, v_s = 1 mm/s, and in
    /// turn contact damping, a preload, and the paper's friction split.
    fn law(&self, preset: &str, k: usize) -> (Law, f64) {
        let stiffness = if preset == "paper" { 6.9e7 } else { 2.0e7 };
        let law = Law {
            stiffness,
            friction: 0.2,
            damping: if k % 3 == 1 { 50.0 } else { 0.0 },
            slip_velocity: 1e-3,
            friction_model: if k % 4 == 3 { "paper" } else { "coulomb" }.into(),
        };
        let preload = if k % 5 == 2 { 2e-6 } else { 0.0 };
        (law, preload)
    }

    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        category: &str,
        pair: &str,
        preset: &str,
        overrides: Overrides,
        input: Input,
        expected: Option<Contact>,
        analytic: bool,
        source: &str,
        tol_length: f64,
        tol_normal: f64,
    ) {
        self.push_preloaded(
            None, category, pair, preset, overrides, input, expected, analytic, source, tol_length,
            tol_normal,
        );
    }

    /// As `push`, with the preload δ_ax set instead of the law's turn.
    #[allow(clippy::too_many_arguments)]
    fn push_preloaded(
        &mut self,
        preload_override: Option<f64>,
        category: &str,
        pair: &str,
        preset: &str,
        overrides: Overrides,
        input: Input,
        expected: Option<Contact>,
        analytic: bool,
        source: &str,
        tol_length: f64,
        tol_normal: f64,
    ) {
        let k = self.cases.len();
        let (law, preload) = self.law(preset, k);
        let preload = preload_override.unwrap_or(preload);
        let expected = match expected {
            None => Expected {
                contact: false,
                gap: None,
                point: None,
                normal: None,
                relative_velocity: None,
                normal_force: None,
                friction: None,
            },
            Some(c) => {
                let (fnorm, friction) = law_force(&law, preload, &c);
                Expected {
                    contact: true,
                    gap: Some(c.gap),
                    point: Some(arr(c.point)),
                    normal: Some(arr(c.normal)),
                    relative_velocity: Some(arr(c.relative_velocity)),
                    normal_force: Some(fnorm),
                    friction: Some(arr(friction)),
                }
            }
        };
        let n = self.cases.iter().filter(|c| c.category == category).count();
        self.cases.push(Case {
            id: format!("{category}/{n:03}"),
            category: category.into(),
            pair: pair.into(),
            preset: preset.into(),
            overrides,
            input,
            law,
            preload,
            expected,
            analytic,
            source: source.into(),
            tol_length,
            tol_normal,
        });
    }

    fn input(
        &mut self,
        position: Vector,
        spin: f64,
        tilt: f64,
        tilt_axis: f64,
        spin_rate: f64,
    ) -> Input {
        let q = tilted(spin, tilt, tilt_axis);
        let r = &mut self.rng;
        let velocity = [r.range(-0.2, 0.2), r.range(-0.2, 0.2), r.range(-0.02, 0.02)];
        let angular_velocity = [r.range(-0.5, 0.5), r.range(-0.5, 0.5), spin_rate];
        Input {
            position: arr(position),
            rotation: [q.x, q.y, q.z, q.w],
            spin_angle: spin,
            tilt,
            tilt_axis,
            velocity,
            angular_velocity,
        }
    }
}

fn state_of(input: &Input) -> BodyState {
    let r = input.rotation;
    BodyState {
        position: v3(input.position),
        rotation: Rotation::from_xyzw(r[0], r[1], r[2], r[3]),
        velocity: v3(input.velocity),
        angular_velocity: v3(input.angular_velocity),
    }
}

/// Length tolerance of closed-form cases: 1e-12 of the largest coordinate (≈ 0.3 m: 3e-13 m),
/// three decades above the rounding of the few operations either side does.
const EXACT: f64 = 1e-12;

/// The expectations' sources, by the key the cases name.
const SOURCES: [(&str, &str); 11] = [
    ("tank_wall_cylindrical_closed_form", TANK_CYLINDER_SOURCE),
    ("tank_wall_cylindrical_tilted_numerical", TANK_TILTED_SOURCE),
    ("tank_wall_box_closed_form", TANK_BOX_SOURCE),
    (
        "tank_wall_above",
        "closed form: the disc's contact point lies above the tank's walls",
    ),
    ("casing_closed_form", CASING_SOURCE),
    ("casing_tilted_numerical", TILTED_SOURCE),
    (
        "casing_outside_ring",
        "closed form: the contact point is axially outside the ring",
    ),
    ("rub_screw_closed_form", SCREW_SOURCE),
    (
        "rub_screw_beyond_section",
        "closed form: the tip lies axially beyond the shaft section",
    ),
    ("rock_closed_form", ROCK_SOURCE),
    (
        "rock_edge",
        "closed form: distance from the ball centre to the rock's edge minus r_s",
    ),
];

const TANK_CYLINDER_SOURCE: &str = "closed form: gap = W − |c_xy| − R_d, point = c + \
     R_d·c_xy/|c_xy| in the mid-plane, normal = c_xy/|c_xy|";
const TANK_TILTED_SOURCE: &str = "numerical: max |P_xy| over the two rim circles as for the \
     tilted casing, against W";
const TANK_BOX_SOURCE: &str = "closed form: for each wall of outward normal n at h (x = ±width/2, \
     y = ±breadth/2) the disc's support point c + R_d·(n − a(a·n))/|n − a(a·n)| + \
     sign(a·n)·H·a (mid-plane when a ∥ z), gap = h − point·n; the least gap wins";
const CASING_SOURCE: &str =
    "closed form: gap = R_d + δ − |c_xy| − R_d, point = c + R_d·c_xy/|c_xy| \
     in the mid-plane, normal = c_xy/|c_xy|; v_rel = v + ω × (p − c)";
const TILTED_SOURCE: &str = "numerical: max |P_xy| over the two rim circles (720-point grid and \
     Newton in the rim angle), independent of the code's ψ-bisection; cross-checked against the \
     bore TriMeshes";
const SCREW_SOURCE: &str = "closed form: distance from the tip's centre to the shaft section's \
     axis segment minus r_s + r_tip; point = foot + r_s·n";
const ROCK_SOURCE: &str = "closed form: ball centre clamped onto the rock cuboid: gap = Z + \
     rock.gap on the top face, normal −z, point = ball centre − r_s·z";

fn generate() -> Golden {
    let mut gen = Generator {
        rng: Lcg(2024),
        cases: Vec::new(),
    };
    let none = Overrides::default;
    // -- Casing, untilted, all around the bore. --
    for preset in ["bench", "paper"] {
        let d = preset_dims(preset);
        let size = d.disc_height.max(d.disc_radius + d.casing_clearance);
        let tol = EXACT * size;
        let angles = 36;
        for i in 0..angles {
            let phi = i as f64 * TAU / angles as f64 + 0.01;
            let dir = Vector::new(phi.cos(), phi.sin(), 0.0);
            // The bench all around at both sides of grazing, the paper's bore cycling through them.
            let mut gaps = vec![];
            let states = [
                (0.5 * d.casing_clearance, "casing_no_contact"),
                (0.7e-9, "casing_grazing_apart"),
                (-0.7e-9, "casing_grazing_touch"),
            ];
            if preset == "bench" {
                gaps.extend_from_slice(&states[1..]);
                if i % 2 == 0 {
                    gaps.push(states[0]);
                }
            } else {
                gaps.push(states[i % 3]);
            }
            if i % 3 == 0 && (preset == "bench" || i % 6 == 0) {
                let deep = [1e-6, 1e-4, 1e-3][(i / 3) % 3];
                gaps.push((-deep, "casing_penetration"));
            }
            for (gap, category) in gaps {
                let r = d.casing_clearance - gap;
                let pos = dir * r + Vector::new(0.0, 0.0, d.disc_height);
                let spin = gen.rng.range(0.0, TAU);
                let spin_rate = gen.rng.range(-170.0, 170.0);
                let input = gen.input(pos, spin, 0.0, 0.0, spin_rate);
                let e = casing_closed_form(&d, &state_of(&input));
                gen.push(
                    category,
                    "casing",
                    preset,
                    none(),
                    input,
                    e,
                    true,
                    "casing_closed_form",
                    tol,
                    1e-14,
                );
            }
        }
        // Centred.
        let input = gen.input(Vector::new(0.0, 0.0, d.disc_height), 0.4, 0.0, 0.0, 100.0);
        let e = casing_closed_form(&d, &state_of(&input));
        gen.push(
            "casing_centred",
            "casing",
            preset,
            none(),
            input,
            e,
            true,
            "casing_closed_form",
            tol,
            1e-14,
        );
        // Axial offsets: inside the ring, and beyond it (no contact).
        let half = 0.5 * d.casing_length;
        for (k, dz) in [0.3 * half, -0.9 * half, 0.999 * half, -half * 0.5]
            .into_iter()
            .enumerate()
        {
            let phi = 1.0 + k as f64;
            let pos = Vector::new(phi.cos(), phi.sin(), 0.0) * (d.casing_clearance * 1.0001)
                + Vector::new(0.0, 0.0, d.disc_height + dz);
            let input = gen.input(pos, phi, 0.0, 0.0, 50.0);
            let e = casing_closed_form(&d, &state_of(&input));
            gen.push(
                "casing_axial_inside",
                "casing",
                preset,
                none(),
                input,
                e,
                true,
                "casing_closed_form",
                tol,
                1e-14,
            );
        }
        for (k, dz) in [1.001 * half, -1.001 * half, 1.5 * half]
            .into_iter()
            .enumerate()
        {
            let phi = 2.0 + k as f64;
            let pos = Vector::new(phi.cos(), phi.sin(), 0.0) * (d.casing_clearance * 0.9)
                + Vector::new(0.0, 0.0, d.disc_height + dz);
            let input = gen.input(pos, phi, 0.0, 0.0, 50.0);
            let e = casing_closed_form(&d, &state_of(&input));
            assert!(e.is_none());
            gen.push(
                "casing_axial_outside",
                "casing",
                preset,
                none(),
                input,
                e,
                true,
                "casing_outside_ring",
                tol,
                1e-14,
            );
        }
        // Tilted discs.
        for k in 0..10 {
            let tilt = [1e-3, 5e-4, 1e-4, 1e-5, 1e-3][k % 5];
            let tilt_axis = gen.rng.range(0.0, TAU);
            let phi = gen.rng.range(0.0, TAU);
            let gap = [0.3 * d.casing_clearance, 1e-6, -1e-6, 0.5e-9, -5e-5][k % 5];
            // Untilted offset for that gap, less the tilt's reach (approximately).
            let r = (d.casing_clearance - gap - 0.5 * d.disc_thickness * tilt).max(0.0);
            let pos = Vector::new(phi.cos(), phi.sin(), 0.0) * r
                + Vector::new(0.0, 0.0, d.disc_height + 1e-3 * (k as f64 - 5.0));
            let spin = gen.rng.range(0.0, TAU);
            let input = gen.input(pos, spin, tilt, tilt_axis, gen_rate(k));
            let e = casing_tilted(&d, &state_of(&input));
            // Two independent maximisations agree to rounding of R·√ε-free derivative roots.
            gen.push(
                "casing_tilted",
                "casing",
                preset,
                none(),
                input,
                e,
                false,
                "casing_tilted_numerical",
                2.0 * EXACT * size,
                1e-9,
            );
        }
    }
    // -- Rub screw: several directions and clearances. --
    let d0 = bench();
    for (ia, angle) in [0.0, 0.9, 2.1, PI, -1.3, -2.6].into_iter().enumerate() {
        for (ic, clearance) in [0.5e-3, 1.0e-3, 1.5e-3].into_iter().enumerate() {
            let mut d = d0;
            d.rub_screw_angle = angle;
            d.rub_screw_clearance = clearance;
            let ov = || Overrides {
                rub_screw_angle: Some(angle),
                rub_screw_clearance: Some(clearance),
                tank_height: None,
            };
            let dir = Vector::new(angle.cos(), angle.sin(), 0.0);
            let lateral = Vector::new(-angle.sin(), angle.cos(), 0.0);
            let states = [
                (clearance, "rub_screw_apart"),
                (0.8e-9, "rub_screw_grazing_apart"),
                (-0.8e-9, "rub_screw_grazing_touch"),
                (-50e-6, "rub_screw_penetration"),
            ];
            let j = 3 * ia + ic;
            for (gap, category) in [states[j % 4], states[(j + 2) % 4]] {
                let pos = dir * (clearance - gap)
                    + lateral * gen.rng.range(-1e-4, 1e-4)
                    + Vector::new(0.0, 0.0, d.rub_screw_height + gen.rng.range(-5e-3, 5e-3));
                let spin = gen.rng.range(0.0, TAU);
                let rate = gen.rng.range(-170.0, 170.0);
                let input = gen.input(pos, spin, 0.0, 0.0, rate);
                let e = screw_closed_form(&d, &state_of(&input));
                gen.push(
                    category,
                    "rub_screw",
                    "bench",
                    ov(),
                    input,
                    e,
                    true,
                    "rub_screw_closed_form",
                    EXACT * 0.3,
                    1e-12,
                );
            }
            // Tilted shaft (parry path).
            let tilt = [1e-3, 3e-4][ia % 2];
            let pos = dir * (clearance - 2e-6) + Vector::new(0.0, 0.0, d.rub_screw_height + 1e-3);
            let axis = gen.rng.range(0.0, TAU);
            let input = gen.input(pos, 0.3, tilt, axis, 120.0);
            let e = screw_closed_form(&d, &state_of(&input));
            gen.push(
                "rub_screw_tilted",
                "rub_screw",
                "bench",
                ov(),
                input,
                e,
                true,
                "rub_screw_closed_form",
                PARRY_TOLERANCE,
                1e-7,
            );
        }
        // Beyond the section.
        let mut d = d0;
        d.rub_screw_angle = angle;
        let dz = if ia % 2 == 0 { 1.01 } else { -1.2 } * SECTION_HALF;
        let input = gen.input(
            Vector::new(0.0, 0.0, d.rub_screw_height + dz),
            0.0,
            0.0,
            0.0,
            10.0,
        );
        let e = screw_closed_form(&d, &state_of(&input));
        assert!(e.is_none());
        gen.push(
            "rub_screw_beyond_section",
            "rub_screw",
            "bench",
            Overrides {
                rub_screw_angle: Some(angle),
                rub_screw_clearance: None,
                tank_height: None,
            },
            input,
            e,
            true,
            "rub_screw_beyond_section",
            EXACT,
            1e-12,
        );
    }
    // -- Rock. --
    for preset in ["bench", "paper"] {
        let d = preset_dims(preset);
        for (k, gap) in [
            0.012, 0.004, 0.002, 0.9e-9, -0.9e-9, -1e-6, -1e-4, -5e-4, -1e-3,
        ]
        .into_iter()
        .enumerate()
        {
            let z = gap - d.rock_gap;
            let pos = Vector::new(0.004 * (k as f64 - 4.0), 0.003 * (k % 3) as f64, z);
            let tilt = if k % 2 == 0 { 0.0 } else { 1e-3 };
            let input = gen.input(pos, 0.5 * k as f64, tilt, 1.0, 80.0);
            let e = Some(rock_expectation(&d, &state_of(&input)));
            let category = if gap > 0.0 {
                "rock_above"
            } else {
                "rock_penetration"
            };
            gen.push(
                category,
                "rock",
                preset,
                none(),
                input,
                e,
                true,
                "rock_closed_form",
                PARRY_TOLERANCE,
                1e-9,
            );
        }
        // Over the rock's edge: the ball against the edge.
        let pos = Vector::new(0.5 * d.rock_side + 0.002, 0.0, -d.rock_gap + 0.001);
        let input = gen.input(pos, 0.0, 0.0, 0.0, 30.0);
        let e = Some(rock_expectation(&d, &state_of(&input)));
        gen.push(
            "rock_edge",
            "rock",
            preset,
            none(),
            input,
            e,
            true,
            "rock_edge",
            PARRY_TOLERANCE,
            1e-9,
        );
    }
    // -- Rub screw turned in past the shaft surface (negative clearance), held by its preload. --
    for (k, (clearance, preload)) in [(-0.5e-3, 0.5e-3), (-1.0e-3, 1.5e-3), (-2.0e-3, 2.0e-3)]
        .into_iter()
        .enumerate()
    {
        let mut d = d0;
        let angle = 0.7 * k as f64;
        d.rub_screw_angle = angle;
        d.rub_screw_clearance = clearance;
        let dir = Vector::new(angle.cos(), angle.sin(), 0.0);
        // At rest (the shaft on its axis), pressed further, pushed back to the preload's edge and
        // beyond it (apart).
        for shift in [0.0, 1e-4, clearance + preload - 1e-9, clearance - 1e-4] {
            let pos = dir * shift + Vector::new(0.0, 0.0, d.rub_screw_height + 1e-4 * k as f64);
            let input = gen.input(pos, 0.1 * k as f64, 0.0, 0.0, 90.0);
            let e = screw_closed_form(&d, &state_of(&input));
            gen.push_preloaded(
                Some(preload),
                "rub_screw_turned_in",
                "rub_screw",
                "bench",
                Overrides {
                    rub_screw_angle: Some(angle),
                    rub_screw_clearance: Some(clearance),
                    tank_height: None,
                },
                input,
                e,
                true,
                "rub_screw_closed_form",
                EXACT * 0.3,
                1e-12,
            );
        }
    }
    // -- Tank walls: the paper's cylinder and the bench's box, walls raised over the disc. --
    for preset in ["paper", "bench"] {
        let mut d = preset_dims(preset);
        let tank_height = 0.45;
        d.tank_height = tank_height;
        let ov = || Overrides {
            tank_height: Some(tank_height),
            ..Overrides::default()
        };
        let cylindrical = d.tank_kind == TankKind::Cylindrical;
        let expected = |d: &RigDimensions, s: &BodyState| {
            if cylindrical {
                tank_cylinder_expected(d, s)
            } else {
                tank_box_expected(d, s)
            }
        };
        let (source, tilted_source) = if cylindrical {
            (
                "tank_wall_cylindrical_closed_form",
                "tank_wall_cylindrical_tilted_numerical",
            )
        } else {
            ("tank_wall_box_closed_form", "tank_wall_box_closed_form")
        };
        for i in 0..24 {
            let phi = i as f64 * TAU / 24.0 + 0.03;
            let dir = Vector::new(phi.cos(), phi.sin(), 0.0);
            // The wall the ray along `dir` meets first, and the cosine to its normal.
            let (wall, cosine) = if cylindrical {
                (d.tank_width, 1.0)
            } else {
                let (tx, ty) = (
                    0.5 * d.tank_width / dir.x.abs(),
                    0.5 * d.tank_breadth / dir.y.abs(),
                );
                if tx < ty {
                    (tx, dir.x.abs())
                } else {
                    (ty, dir.y.abs())
                }
            };
            let gap = [0.02, 0.7e-9, -0.7e-9, -1e-4][i % 4];
            let tilt = if i % 3 == 2 { 1e-3 } else { 0.0 };
            // The centre's offset along `dir` that leaves `gap` to that wall (untilted).
            let r = wall - (d.disc_radius + gap) / cosine;
            let pos = dir * r + Vector::new(0.0, 0.0, d.disc_height);
            let spin = gen.rng.range(0.0, TAU);
            let input = gen.input(pos, spin, tilt, 0.3 * i as f64, 120.0);
            let e = expected(&d, &state_of(&input));
            let category = match (tilt > 0.0, e.is_some_and(|c| c.gap > 0.0)) {
                (true, _) => "tank_wall_tilted",
                (false, true) => "tank_wall_apart",
                (false, false) => "tank_wall_touch",
            };
            let (src, tol_length, tol_normal) = if tilt > 0.0 {
                (tilted_source, 2.0 * EXACT, 1e-9)
            } else {
                (source, EXACT, 1e-14)
            };
            gen.push(
                category,
                "tank_wall",
                preset,
                ov(),
                input,
                e,
                true,
                src,
                tol_length,
                tol_normal,
            );
        }
        // Above the walls: the tank as the preset has it.
        let input = gen.input(
            Vector::new(
                0.01,
                0.0,
                preset_dims(preset).tank_floor + preset_dims(preset).tank_height + 0.05,
            ),
            0.0,
            0.0,
            0.0,
            50.0,
        );
        let e = expected(&preset_dims(preset), &state_of(&input));
        assert!(e.is_none());
        gen.push(
            "tank_wall_above",
            "tank_wall",
            preset,
            Overrides::default(),
            input,
            e,
            true,
            "tank_wall_above",
            EXACT,
            1e-14,
        );
    }
    let mut presets = BTreeMap::new();
    presets.insert("bench".to_string(), DimsJson::from(bench()));
    presets.insert("paper".to_string(), DimsJson::from(paper()));
    Golden {
        description: "Contact-geometry golden vectors of the rig (geometry::contact) and the \
             contact law's forces (twin::forces::contact_force). Regenerate with `cargo test \
             --release -p geometry --test contact_queries -- --ignored regenerate_golden`. \
             Units SI; quaternions [x, y, z, w]; the normal points from the moving body to the \
             fixed one; friction is on the moving body; F_N = K_s·p + clamp(c·v_n, −K_s·p, K_s·p) \
             with p = preload − gap > 0."
            .into(),
        sources: SOURCES
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect(),
        presets,
        cases: gen.cases,
    }
}

fn gen_rate(k: usize) -> f64 {
    -150.0 + 30.0 * k as f64
}

/// Writes the golden file, one case a line.
#[test]
#[ignore]
fn regenerate_golden() {
    let golden = generate();
    let mut out = String::from("{\n");
    out += &format!(
        "\"description\": {},\n",
        serde_json::to_string(&golden.description).unwrap()
    );
    out += &format!(
        "\"sources\": {},\n",
        serde_json::to_string_pretty(&golden.sources).unwrap()
    );
    out += &format!(
        "\"presets\": {},\n",
        serde_json::to_string(&golden.presets).unwrap()
    );
    out += "\"cases\": [\n";
    let lines: Vec<String> = golden
        .cases
        .iter()
        .map(|c| serde_json::to_string(c).unwrap())
        .collect();
    out += &lines.join(",\n");
    out += "\n]\n}\n";
    std::fs::write(GOLDEN, &out).unwrap();
    let mut counts = BTreeMap::new();
    for c in &golden.cases {
        *counts.entry(c.category.clone()).or_insert(0) += 1;
    }
    eprintln!(
        "{} cases, {} bytes: {counts:?}",
        golden.cases.len(),
        out.len()
    );
}

fn load() -> Golden {
    let text = std::fs::read_to_string(GOLDEN).expect("golden file (run regenerate_golden)");
    serde_json::from_str(&text).unwrap()
}

#[test]
fn golden_file_is_what_the_generator_writes() {
    // The checked-in expectations are the generator's: a change of either shows here.
    let golden = load();
    let fresh = generate();
    assert_eq!(golden.cases.len(), fresh.cases.len());
    for (a, b) in golden.cases.iter().zip(&fresh.cases) {
        let (va, vb) = (
            serde_json::to_value(a).unwrap(),
            serde_json::to_value(b).unwrap(),
        );
        assert!(same_json(&va, &vb), "{}:\n{va}\n{vb}", a.id);
    }
}

/// JSON equality up to 4 ulp in numbers: serde_json's default float parser is not correctly
/// rounded (it can miss by an ulp), so a written-and-read value may differ in its last bit.
fn same_json(a: &serde_json::Value, b: &serde_json::Value) -> bool {
    use serde_json::Value::*;
    match (a, b) {
        (Number(x), Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            (x - y).abs() <= 4.0 * f64::EPSILON * x.abs().max(y.abs())
        }
        (Array(x), Array(y)) => x.len() == y.len() && x.iter().zip(y).all(|(x, y)| same_json(x, y)),
        (Object(x), Object(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, v)| y.get(k).is_some_and(|w| same_json(v, w)))
        }
        _ => a == b,
    }
}

#[test]
fn golden_vectors() {
    let golden = load();
    assert!(golden.cases.len() >= 200);
    let mut worst: BTreeMap<String, [f64; 3]> = BTreeMap::new();
    for case in &golden.cases {
        let mut d = golden.presets[&case.preset].dims();
        assert_eq!(
            DimsJson::from(d).dims(),
            preset_dims(&case.preset),
            "preset {}",
            case.preset
        );
        if let Some(a) = case.overrides.rub_screw_angle {
            d.rub_screw_angle = a;
        }
        if let Some(c) = case.overrides.rub_screw_clearance {
            d.rub_screw_clearance = c;
        }
        if let Some(h) = case.overrides.tank_height {
            d.tank_height = h;
        }
        let g = RigGeometry::new(d).unwrap();
        let s = state_of(&case.input);
        let got = match case.pair.as_str() {
            "casing" => g.casing_contact(&s),
            "rub_screw" => g.rub_screw_contact(&s),
            "rock" => g.rock_contact(&s),
            "tank_wall" => g.tank_wall_contact(&s),
            p => panic!("pair {p}"),
        };
        let e = &case.expected;
        let Some(c) = got else {
            assert!(!e.contact, "{}: no contact, expected {e:?}", case.id);
            continue;
        };
        assert!(e.contact, "{}: contact {c:?}, expected none", case.id);
        let dg = (c.gap - e.gap.unwrap()).abs();
        let dp = (c.point - v3(e.point.unwrap())).length();
        let dn = (c.normal - v3(e.normal.unwrap())).length();
        let w = v3(case.input.angular_velocity).length();
        let vrel = v3(e.relative_velocity.unwrap());
        let dv = (c.relative_velocity - vrel).length();
        let tol_v = case.tol_length * (1.0 + w) + 1e-14 * (1.0 + vrel.length());
        assert!(
            dg <= case.tol_length && dp <= case.tol_length,
            "{}: gap {:e} vs {:e}, point {:?} vs {:?}",
            case.id,
            c.gap,
            e.gap.unwrap(),
            c.point,
            e.point.unwrap()
        );
        assert!(
            dn <= case.tol_normal,
            "{}: normal {:?} vs {:?}",
            case.id,
            c.normal,
            e.normal
        );
        assert!(
            dv <= tol_v,
            "{}: v_rel {:?} vs {vrel:?}",
            case.id,
            c.relative_velocity
        );
        let entry = worst.entry(case.category.clone()).or_insert([0.0; 3]);
        entry[0] = entry[0].max(dg);
        entry[1] = entry[1].max(dp);
        entry[2] = entry[2].max(dn);
    }
    for (k, [dg, dp, dn]) in worst {
        eprintln!("{k:28} |Δgap| ≤ {dg:.1e} m  |Δpoint| ≤ {dp:.1e} m  |Δn| ≤ {dn:.1e}");
    }
}
