//! The same scenario gives the same signals, bit for bit, in both dynamics; and the built-in
//! default run-up agrees between the multibody and the reference model.

use rig_tests::*;
use twin::ModelKind;

const RUN_UP: &str = "preset = \"bench\"\n[drive]\nprofile = \"ramp\"\nfrom_rpm = 0.0\nto_rpm = 1600.0\n\
                      start = 0.0\nend = 6.0\n[simulation]\nduration = 8.0\ndt = 1e-4\nrtol = 1e-10\n";

#[test]
fn reruns_are_bit_identical() {
    let text = "preset = \"paper\"\n[drive]\nprofile = \"constant\"\nspeed_rpm = 1200.0\n\
                [simulation]\nduration = 0.5\n";
    for model in [ModelKind::Multibody, ModelKind::Reference] {
        let (_, a) = run_toml(text, model);
        let (_, b) = run_toml(text, model);
        assert_eq!(a.signals, b.signals, "{model:?}");
        assert_eq!(a.steps, b.steps);
    }
}

/// The run-up through the first critical speed: the peak orbit radius and its time agree within
/// 0.5 % and 5 ms, and X within 1 % relative RMS, between the two dynamics.
#[test]
fn run_up_agrees_between_models() {
    let (_, mb) = run_toml(RUN_UP, ModelKind::Multibody);
    let (_, rf) = run_toml(RUN_UP, ModelKind::Reference);
    let peak = |o: &twin::sim::RunOutput| {
        let r = o.signals.orbit_radius();
        let (i, v) = r
            .iter()
            .enumerate()
            .fold((0, 0.0), |a, (i, &v)| if v > a.1 { (i, v) } else { a });
        (v, o.signals.time[i])
    };
    let ((rm, tm), (rr, tr)) = (peak(&mb), peak(&rf));
    let dx = relative_rms_difference(&mb.signals.x, &rf.signals.x);
    println!("peak orbit: multibody {rm:.6e} m at {tm:.4} s, reference {rr:.6e} m at {tr:.4} s; X relative RMS {dx:.2e}");
    assert!(((rm - rr) / rr).abs() < 5e-3 && (tm - tr).abs() < 5e-3);
    assert!(dx < 0.01, "{dx}");
}
