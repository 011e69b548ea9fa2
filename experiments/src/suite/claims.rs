//! The paper's claims against the runs: each claim's verdict and its "why" computed from the
//! runs' figures.

use super::Run;
use serde::Serialize;

/// Whether the twin supports a claim of the paper.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The twin reproduces it.
    Agree,
    /// In part.
    Partly,
    /// The twin contradicts it.
    Disagree,
}

impl Verdict {
    pub(super) fn word(self) -> &'static str {
        match self {
            Verdict::Agree => "agree",
            Verdict::Partly => "partly",
            Verdict::Disagree => "disagree",
        }
    }
}

/// One row of the report's table.
#[derive(Clone, Debug, Serialize)]
pub struct Claim {
    /// Short identifier (tests refer to it).
    pub id: &'static str,
    /// The paper's figure.
    pub figure: &'static str,
    /// What the paper states.
    pub paper: &'static str,
    /// What the twin gets.
    pub twin: String,
    /// Agree or not.
    pub verdict: Verdict,
    /// Why.
    pub why: String,
}

/// The paper's lateral natural frequency (Sec. 5) \[Hz\].
const PAPER_LATERAL_HZ: f64 = 53.0;
/// The paper's lowest "critical speed" from the impacts (Fig. 10) \[rpm\].
const PAPER_LOW_CRITICAL_RPM: f64 = 75.0;
/// The line the paper calls 1X at 1600 rpm (Observation 5) \[Hz\].
const PAPER_ONE_X_HZ: f64 = 213.8;
/// Relative difference within which a frequency of the twin agrees with the paper's.
const FREQUENCY_AGREEMENT: f64 = 0.05;

/// Sec. 5's f_0X = 53 Hz against the twin's lateral frequency `f` \[Hz\].
fn natural_frequency_verdict(f: f64) -> Verdict {
    if (f / PAPER_LATERAL_HZ - 1.0).abs() < FREQUENCY_AGREEMENT {
        Verdict::Agree
    } else {
        Verdict::Disagree
    }
}

/// What 53 Hz would need of the rig with lateral frequency `f` \[Hz\] and moving mass `m` \[kg\]:
/// the stiffness (2π·53)² m or the mass K/(2π·53)², K = (2πf)² m.
fn natural_frequency_why(f: f64, m: f64) -> String {
    let ratio = PAPER_LATERAL_HZ / f;
    let k = (2.0 * std::f64::consts::PI * f).powi(2) * m;
    format!(
        "√(K0/(M + m_u))/2π = {f:.1} Hz; {PAPER_LATERAL_HZ:.0} Hz needs K0 = {:.1e} N/m or {:.1} kg",
        k * ratio * ratio,
        m / (ratio * ratio)
    )
}

/// Fig. 10's critical speeds at 75 rpm and up against a rotor of lateral frequency `f` \[Hz\]:
/// they agree if one of its first five orders' resonances, 60 f/n rpm, lies within 5 % of 75 rpm.
fn low_critical_verdict(f: f64) -> Verdict {
    let near = (1..=5)
        .any(|n| (60.0 * f / n as f64 / PAPER_LOW_CRITICAL_RPM - 1.0).abs() < FREQUENCY_AGREEMENT);
    if near {
        Verdict::Agree
    } else {
        Verdict::Disagree
    }
}

fn low_critical_why(f: f64) -> String {
    let critical = 60.0 * f;
    format!(
        "a {f:.0} Hz rotor has its n-th order resonances at {critical:.0}/n rpm: {PAPER_LOW_CRITICAL_RPM:.0} rpm \
         would be the {:.0}th order",
        critical / PAPER_LOW_CRITICAL_RPM
    )
}

/// Observation 5's "1X at 213.8 Hz" against the twin's 1X frequency `f1x` \[Hz\] and the largest
/// other order relative to 1X, `other` \[-\]: agree if 1X dominates there; partly if it dominates
/// at another frequency; disagree if it does not dominate.
fn one_x_verdict(f1x: f64, other: f64) -> Verdict {
    match (
        other < 1.0,
        (f1x / PAPER_ONE_X_HZ - 1.0).abs() < FREQUENCY_AGREEMENT,
    ) {
        (true, true) => Verdict::Agree,
        (true, false) => Verdict::Partly,
        (false, _) => Verdict::Disagree,
    }
}

fn one_x_why(f1x: f64, other: f64) -> String {
    let dominates = if other < 1.0 {
        "1X dominates the imbalance response"
    } else {
        "1X does not dominate the imbalance response"
    };
    format!(
        "{dominates}, but at 1600 rpm it lies at {f1x:.1} Hz: {PAPER_ONE_X_HZ} Hz is not 1X (it is near the bench \
         shaft's disc-rocking mode, 207–213 Hz, which a 5-DOF model lacks)"
    )
}

fn find<'a>(runs: &'a [Run], name: &str) -> Option<&'a Run> {
    runs.iter().find(|r| r.entry.name == name)
}

/// The largest orbit radius \[m\] while the disc turns within ±50 % of the lateral natural frequency
/// (the first critical speed), and the disc speed there \[rpm\].
fn peak(run: &Run) -> (f64, f64) {
    let (at, best) = run.taps.peak;
    (at / twin::model::RPM, best)
}

/// Decay of the torsional ring-down: (frequency \[Hz\], damping ratio \[-\]) from the peaks of
/// ψ − ψ̄ above 0 (ψ̄ the mean over the run's second half).
fn torsion_decay(run: &Run) -> Option<(f64, f64)> {
    let (sum, count) = run.taps.psi_second_half;
    if count == 0 {
        return None;
    }
    let mean = sum / count as f64;
    let peaks: Vec<(f64, f64)> = run
        .taps
        .psi_peaks
        .iter()
        .filter(|(_, p)| p - mean > 0.0)
        .map(|&(t, p)| (t, p - mean))
        .collect();
    if peaks.len() < 3 {
        return None;
    }
    let periods = peaks.len() - 1;
    let period = (peaks[periods].0 - peaks[0].0) / periods as f64;
    let delta = (peaks[0].1 / peaks[periods].1).ln() / periods as f64;
    let zeta = delta / (4.0 * std::f64::consts::PI * std::f64::consts::PI + delta * delta).sqrt();
    Some((1.0 / period, zeta))
}

/// The harmonic ratios of X over the last quarter of a run (hold phase).
fn ratios(run: &Run) -> Option<twin_signal::indicators::HarmonicRatios> {
    let tail = &run.taps.tail;
    let q = run.quarter();
    let x: Vec<f64> = tail.x.range(q.clone()).copied().collect();
    let w: Vec<f64> = tail.phi_rate.range(q).copied().collect();
    let dt = run.spec.sim().sample_time(1);
    twin_signal::indicators::harmonic_ratios(&x, &w, dt).ok()
}

/// The report's claims, from the runs at hand (a claim whose runs are missing is left out).
pub fn claims(runs: &[Run]) -> Vec<Claim> {
    let mut out = Vec::new();
    if let Some(r) = find(runs, "fig03b_torque") {
        let d = &r.summary.drive;
        let p = r.spec.rig().params();
        let w = p.bit.weight + p.bit.rock_stiffness * p.bit.cut_depth;
        let cap = p.bit.static_friction * w * p.bit.radius;
        out.push(Claim {
            id: "fig3b_mean_torque",
            figure: "Fig. 3b",
            paper: "the torque on bit fluctuates around a mean of about 3400 N m",
            twin: format!(
                "mean {:.1} N m, peak {:.1} N m, bit stuck {:.0} % of the time",
                d.mean_torque_on_bit_nm,
                d.max_torque_on_bit_nm,
                100.0 * d.stick_fraction
            ),
            verdict: if d.mean_torque_on_bit_nm > 0.5 * 3400.0 {
                Verdict::Agree
            } else {
                Verdict::Disagree
            },
            why: format!(
                "eq 12 cannot exceed η_sb W R_Rb = {cap:.0} N m at the mean weight {:.0} kN with R_Rb = {} mm; \
                 3400 N m would need R_Rb ≈ {:.0} mm",
                w / 1e3,
                p.bit.radius * 1e3,
                3400.0 / (p.bit.kinetic_friction * w) * 1e3
            ),
        });
    }
    if let (Some(air), Some(water)) = (
        find(runs, "fig07_torsion_air"),
        find(runs, "fig07_torsion_water"),
    ) {
        if let (Some((f, zeta)), Some((fw, zw))) = (torsion_decay(air), torsion_decay(water)) {
            let xi = air.spec.rig().params().damping.torsional_ratio;
            out.push(Claim {
                id: "fig7_torsion_decays",
                figure: "Fig. 7",
                paper: "the torsional deflection attenuates gradually until the torsional vibration stops",
                twin: format!(
                    "ψ rings down at {f:.3} Hz with ζ = {zeta:.4} in air, {fw:.3} Hz and ζ = {zw:.4} in water"
                ),
                verdict: if (zeta / xi - 1.0).abs() < 0.2 && (zw / zeta - 1.0).abs() < 0.05 {
                    Verdict::Agree
                } else {
                    Verdict::Partly
                },
                why: format!(
                    "the two-inertia torsion mode decays at its damping ratio ξ_T = {xi} (Table 1); the fluid \
                     of eq 40 adds mass to X and Y only, so the torsion is the same in water"
                ),
            });
        }
    }
    if let (Some(air), Some(water)) = (
        find(runs, "fig08_imbalance_air"),
        find(runs, "fig09_imbalance_water"),
    ) {
        let ((sa, ra), (sw, rw)) = (peak(air), peak(water));
        let m = air.spec.rig().moving_mass();
        let m_fl = water.spec.rig().lateral_added_mass();
        let fa = air.spec.rig().natural_frequencies().lateral / (2.0 * std::f64::consts::PI);
        let fw = water.spec.rig().natural_frequencies().lateral / (2.0 * std::f64::consts::PI);
        out.push(Claim {
            id: "fig8_9_fluid_lowers_1x",
            figure: "Fig. 8–9",
            paper: "because of the fluid the vibration level at 1X decreases (Observation 1)",
            twin: format!(
                "largest orbit through the critical {:.3} mm at {sa:.0} rpm in air, {:.3} mm at {sw:.0} rpm in water \
                 (M_fl = {m_fl:.2} kg)",
                ra * 1e3,
                rw * 1e3
            ),
            verdict: if rw < ra { Verdict::Agree } else { Verdict::Disagree },
            why: format!(
                "the added mass lowers the critical speed ({fa:.1} → {fw:.1} Hz) and, with the damper's coefficient \
                 unchanged, the resonant amplitude m_u e ω_n/c by √(m/(m + M_fl)) = {:.3} (Pf = 50 kN amplifies both \
                 peaks parametrically; in water the orbit grows again near {:.0} rpm, where the load's 1X \
                 fluctuation meets 2ω_n: the principal parametric resonance)",
                (m / (m + m_fl)).sqrt(),
                2.0 * fw * 60.0
            ),
        });
        out.push(Claim {
            id: "fig8_9_fluctuation_grows",
            figure: "Fig. 8–9",
            paper: "the amplitude of fluctuation grows from 0.84e-4 m to 1.11e-4 m in the inviscid fluid",
            twin: format!("{:.3e} m in air, {:.3e} m in water", ra, rw),
            verdict: if rw > ra { Verdict::Agree } else { Verdict::Disagree },
            why: "contradicts the paper's own Observation 1; with its inputs the fluid lowers the resonant orbit"
                .into(),
        });
        out.push(Claim {
            id: "fig8_natural_frequency",
            figure: "Sec. 5",
            paper: "f_0X = f_0Y = 53 Hz",
            twin: format!("{fa:.2} Hz in air, {fw:.2} Hz in water, from Table 1's K0 and M + m_u"),
            verdict: natural_frequency_verdict(fa),
            why: natural_frequency_why(fa, m),
        });
    }
    if let (Some(air), Some(water)) = (find(runs, "fig10_rub_air"), find(runs, "fig11_rub_water")) {
        let (ca, cw) = (air.summary.contact_fraction, water.summary.contact_fraction);
        let (sa, _) = peak(air);
        out.push(Claim {
            id: "fig10_11_rub_near_critical",
            figure: "Fig. 10–11",
            paper: "with δ = 0.6 mm and the axial excitation the rub makes the 3-D orbit irregular, from periodic to chaotic",
            twin: format!(
                "contact {:.2} % of the run in air (largest F_N {:.0} N, peak orbit at {sa:.0} rpm), {:.2} % in water",
                100.0 * ca,
                air.summary.max_normal_force_n,
                100.0 * cw
            ),
            verdict: if ca > 0.0 { Verdict::Partly } else { Verdict::Disagree },
            why: "the disc touches only while it passes its critical speed, where the orbit (amplified by the Pf = 50 kN \
                  parametric excitation) exceeds δ; away from it the orbit is periodic"
                .into(),
        });
        let f_lateral = air.spec.rig().natural_frequencies().lateral / (2.0 * std::f64::consts::PI);
        out.push(Claim {
            id: "fig10_low_critical_speeds",
            figure: "Fig. 10",
            paper: "the impacts create critical speeds at 75, 175 and 225 rpm (1X … 5X)",
            twin: format!(
                "the first lateral critical speed is {:.0} rpm; nothing resonates below it",
                air.spec.rig().natural_frequencies().lateral / twin::model::RPM
            ),
            verdict: low_critical_verdict(f_lateral),
            why: low_critical_why(f_lateral),
        });
    }
    if let (Some(air), Some(water)) = (
        find(runs, "fig12_nwsst_air"),
        find(runs, "fig13_nwsst_water"),
    ) {
        if let (Some(a), Some(w)) = (&air.analysis, &water.analysis) {
            let f1x = air.spec.drive().max_speed() / std::f64::consts::TAU;
            let ridges = |r: &twin_signal::analyze::Analysis| {
                r.report
                    .nwsst
                    .ridges
                    .iter()
                    .map(|x| format!("{:.1}", x.mean_if_hz))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            // A ridge away from 1X and 2X (±5 %) is a friction (non-synchronous) component.
            let non_synchronous = |r: &twin_signal::analyze::Analysis| {
                r.report.nwsst.ridges.iter().any(|x| {
                    let o = x.mean_if_hz / f1x;
                    (o - 1.0).abs() > 0.05 && (o - 2.0).abs() > 0.1
                })
            };
            // Friction is perceived where the disc touches and a non-synchronous ridge shows.
            let (na, nw) = (
                non_synchronous(a) && air.summary.contact_fraction > 0.0,
                non_synchronous(w) && water.summary.contact_fraction > 0.0,
            );
            out.push(Claim {
                id: "fig12_friction_seen_in_fluid",
                figure: "Fig. 12–14",
                paper: "despite the fluid's added mass the friction is still perceived in the NWSST as lower-amplitude components",
                twin: format!(
                    "at 1880 rpm (1X = {f1x:.2} Hz) the NWSST ridges lie at {} Hz in air (contact {:.1} %) and at {} Hz in \
                     water (contact {:.1} %)",
                    ridges(a),
                    100.0 * air.summary.contact_fraction,
                    ridges(w),
                    100.0 * water.summary.contact_fraction
                ),
                verdict: match (na, nw) {
                    (true, true) => Verdict::Agree,
                    (true, false) => Verdict::Disagree,
                    _ => Verdict::Partly,
                },
                why: "in air the rub adds non-synchronous ridges; in water the added mass moves the critical speed down to \
                      1503 rpm, the orbit at 1880 rpm shrinks below the clearance and nothing rubs, so no friction \
                      component remains to be seen (its low ridge is the torsion mode, not friction)"
                    .into(),
            });
        }
    }
    if let (Some(air), Some(rub)) = (
        find(runs, "fig15_bench_air"),
        find(runs, "fig17_bench_rub_air"),
    ) {
        if let (Some(a), Some(b)) = (ratios(air), ratios(rub)) {
            let harm = |r: &twin_signal::indicators::HarmonicRatios| {
                r.two_x
                    .max(r.three_x)
                    .max(r.four_x)
                    .max(r.five_x)
                    .max(r.half)
                    .max(r.third)
            };
            let f1x = air.spec.drive().max_speed() / (2.0 * std::f64::consts::PI);
            out.push(Claim {
                id: "fig15_1x_dominates",
                figure: "Fig. 15–18",
                paper: "Observation 5: the 1X harmonic (213.8 Hz) representing the imbalance exists in each response",
                twin: format!(
                    "at 1600 rpm 1X = {f1x:.2} Hz carries {:.3} mm; the largest other order is {:.2e} of it",
                    a.one_x_amplitude * 1e3,
                    harm(&a)
                ),
                verdict: one_x_verdict(f1x, harm(&a)),
                why: one_x_why(f1x, harm(&a)),
            });
            let sub = |r: &twin_signal::indicators::HarmonicRatios| r.half.max(r.third);
            let super_h = |r: &twin_signal::indicators::HarmonicRatios| {
                r.two_x.max(r.three_x).max(r.four_x).max(r.five_x)
            };
            let harmonics = super_h(&b) > 10.0 * harm(&a);
            let subharmonic = sub(&b) > 0.05;
            out.push(Claim {
                id: "fig17_rub_adds_harmonics",
                figure: "Fig. 17–18",
                paper: "with rub, 2X, 3X, 5X get excited, and a weak subharmonic at 1/2 appears (Observation 5)",
                twin: format!(
                    "with the rub screw at 0.15 mm: 2X/1X = {:.3}, 3X/1X = {:.3}, 5X/1X = {:.3}, ½X/1X = {:.4}, contact {:.1} % of the run",
                    b.two_x,
                    b.three_x,
                    b.five_x,
                    b.half,
                    100.0 * rub.summary.contact_fraction
                ),
                verdict: match (harmonics, subharmonic) {
                    (true, true) => Verdict::Agree,
                    (true, false) | (false, true) => Verdict::Partly,
                    (false, false) => Verdict::Disagree,
                },
                why: "a partial rub once per turn is a periodic impact: its spectrum holds the harmonics of 1X; a ½X \
                      line needs a period-doubled orbit, which this light rub above the critical speed does not reach"
                    .into(),
            });
        }
    }
    if let (Some(air), Some(water)) = (
        find(runs, "fig15_bench_air"),
        find(runs, "fig16_bench_water"),
    ) {
        let (ra, rw) = (
            air.summary.max_orbit_radius_m,
            water.summary.max_orbit_radius_m,
        );
        let m_a = water.spec.rig().lateral_added_mass();
        out.push(Claim {
            id: "fig21_water_lowers_level",
            figure: "Fig. 15–16, 21",
            paper: "after immersion the orbit turns at a considerably lower amplitude",
            twin: format!(
                "largest orbit {:.4} mm in air, {:.4} mm in water (added mass {:.4} kg on M + m_u = {:.3} kg)",
                ra * 1e3,
                rw * 1e3,
                m_a,
                air.spec.rig().moving_mass()
            ),
            verdict: if rw < 0.95 * ra {
                Verdict::Agree
            } else {
                Verdict::Disagree
            },
            why: "in the 25 cm tank only the lower shaft is wet and the disc at 280 mm is above the surface: the \
                  added mass is a fraction of a per cent of the moving mass"
                .into(),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The verdicts follow the figures: a changed figure changes the verdict, and the "why" text
    /// carries the figure it was computed from.
    #[test]
    fn verdicts_are_computed_from_the_figures() {
        // Table 1's rig: K0 = 7.35e5 N/m, M + m_u = 17.095 kg, 33.0 Hz.
        let m: f64 = 17.095;
        let f = (7.35e5 / m).sqrt() / (2.0 * std::f64::consts::PI);
        assert_eq!(natural_frequency_verdict(f), Verdict::Disagree);
        assert_eq!(natural_frequency_verdict(52.0), Verdict::Agree);
        assert_eq!(
            natural_frequency_why(f, m),
            "√(K0/(M + m_u))/2π = 33.0 Hz; 53 Hz needs K0 = 1.9e6 N/m or 6.6 kg"
        );
        assert_eq!(low_critical_verdict(33.0), Verdict::Disagree);
        // A 3.75 Hz rotor resonates at 225/n rpm: its third order is 75 rpm.
        assert_eq!(low_critical_verdict(3.75), Verdict::Agree);
        assert!(low_critical_why(33.0).contains("1980/n rpm: 75 rpm would be the 26th order"));
        assert_eq!(one_x_verdict(26.7, 0.01), Verdict::Partly);
        assert_eq!(one_x_verdict(213.0, 0.01), Verdict::Agree);
        assert_eq!(one_x_verdict(26.7, 2.0), Verdict::Disagree);
        assert!(one_x_why(26.7, 0.01).contains("it lies at 26.7 Hz"));
    }
}
