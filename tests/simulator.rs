//! The stepped `Simulator`: inputs between steps against closed forms, and the refusals.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use twin::stations::Station;
use twin::{ModelKind, RunSpec, Scenario, Simulator};

const BENCH: &str =
    "preset = \"bench\"\n[imbalance]\nmass = 0.0\n[drive]\nprofile = \"constant\"\n\
                     speed_rpm = 600.0\n[simulation]\nduration = 0.05\ndt = 1e-4\n";

fn simulator(text: &str, model: ModelKind) -> Simulator {
    let scenario = Scenario::from_toml(text, "test scenario", "test").unwrap();
    Simulator::from_spec(RunSpec::new(&scenario, Some(model)).unwrap()).unwrap()
}

/// A force F on the disc for one step of the multibody changes Ẋ by F dt / m against the same
/// run without it (no imbalance: X decouples from the spin; the springs act alike on both).
/// Measured relative error 4.4e-16; tolerance 4e-15.
#[test]
fn a_station_force_changes_the_disc_velocity_by_its_impulse() {
    let (mut pushed, mut free) = (
        simulator(BENCH, ModelKind::Multibody),
        simulator(BENCH, ModelKind::Multibody),
    );
    pushed.advance_to(0.02).unwrap();
    free.advance_to(0.02).unwrap();
    let force = 50.0;
    pushed
        .set_station_force(Station::Disc, [force, 0.0, 0.0].into())
        .unwrap();
    pushed.step().unwrap();
    free.step().unwrap();
    let dv = pushed.state().q.disc_velocity.x - free.state().q.disc_velocity.x;
    let rig = pushed.spec().rig();
    // Without imbalance and liquid the multibody's lateral and disc links carry a trace of mass,
    // 1e-9 M each (a massless link is singular): part of the inertia the push meets.
    let traces = 2.0e-9 * rig.params().disc.mass;
    let expected = force * pushed.spec().sim().dt() / (rig.lateral_mass() + traces);
    let err = (dv / expected - 1.0).abs();
    println!("Δẋ = {dv:.6e} m/s, F dt/m = {expected:.6e} m/s, relative error {err:.2e}");
    assert!(err < 4e-15, "relative error {err:.3e}");
    // The run goes on to its end with the push applied.
    let out = pushed.run_to_end(&mut |_| {}).unwrap();
    assert!(out.failure.is_none());
}

/// A prescribed motor set to a new speed turns at it from the next step on, in each model.
#[test]
fn a_motor_speed_input_is_followed() {
    for model in [
        ModelKind::Multibody,
        ModelKind::Reference,
        ModelKind::Segmented,
    ] {
        let text = BENCH.replace("dt = 1e-4", "dt = 1.25e-5\nsample_dt = 1e-4");
        let mut sim = simulator(&text, model);
        sim.advance_to(0.01).unwrap();
        sim.set_motor_speed(100.0).unwrap();
        sim.advance_to(0.02).unwrap();
        let w = sim.state().stations[Station::Motor as usize].spin_rate;
        println!("{model:?}: motor speed {w} rad/s after the input 100 rad/s");
        // Measured: 2.0e-11 rad/s (multibody, segmented: θ̇ from the joint step), 0 (reference).
        assert!((w - 100.0).abs() < 2e-10, "{model:?}: {w}");
        let out = sim.run_to_end(&mut |_| {}).unwrap();
        assert!(out.failure.is_none(), "{model:?}: {:?}", out.failure);
        assert!((out.simulated_s() - 0.05).abs() < 1e-12);
    }
}

/// Inputs that do not fit are refused with one line naming the input, the value and what is
/// allowed; the run goes on unchanged.
#[test]
fn inputs_that_do_not_fit_are_refused() {
    let mut sim = simulator(BENCH, ModelKind::Multibody);
    let e = sim.set_motor_torque(5.0).unwrap_err().to_string();
    assert_eq!(
        e,
        "input `motor torque` = 5 N m: allowed for a torque-driven motor only (this drive \
         prescribes the speed: set the speed)"
    );
    let e = sim.set_motor_speed(-1.0).unwrap_err().to_string();
    assert_eq!(
        e,
        "input `motor speed` = -1 rad/s: allowed 0 ..= 10472.0 rad/s (1e5 rpm)"
    );
    let e = sim
        .set_station_force(Station::Bit, [f64::NAN, 0.0, 0.0].into())
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "input `force at the bit station` = NaN N: allowed finite values"
    );
    let out = sim.run_to_end(&mut |_| {}).unwrap();
    assert!(out.failure.is_none());
}

/// The streamed run is the whole run: its chunks put end to end are the signals `run_to_end`
/// keeps, bit for bit, and the summary of the running figures is the summary of the whole
/// signals (every figure exact, the spectra's included), for all three dynamics.
#[test]
fn a_streamed_run_has_the_samples_and_the_summary_of_the_whole_run() {
    use std::ops::ControlFlow;
    use twin::signals::Signals;
    use twin::sim::SampleSink;
    use twin::summary::{summarize, RunStats};
    struct Chunks {
        all: Signals,
        stats: RunStats,
        chunks: usize,
    }
    impl SampleSink for Chunks {
        fn samples(&mut self, chunk: &Signals) -> ControlFlow<()> {
            self.all.append(chunk);
            self.stats.absorb(chunk);
            self.chunks += 1;
            ControlFlow::Continue(())
        }
    }
    // With an imbalance, the casing close enough to rub and long enough for a 2 s window.
    let text = "preset = \"bench\"\n[drive]\nprofile = \"constant\"\nspeed_rpm = 1600.0\n\
                [casing]\nclearance = 3.0e-4\n[simulation]\nduration = 0.3\ndt = 1.25e-5\n";
    for model in [
        ModelKind::Multibody,
        ModelKind::Reference,
        ModelKind::Segmented,
    ] {
        let scenario = Scenario::from_toml(text, "test scenario", "test").unwrap();
        let spec = RunSpec::new(&scenario, Some(model)).unwrap();
        let whole = Simulator::from_spec(spec.clone())
            .unwrap()
            .run_to_end(&mut |_| {})
            .unwrap();
        let mut sink = Chunks {
            all: Signals::default(),
            stats: RunStats::new(spec.sim().sample_dt()),
            chunks: 0,
        };
        let streamed = Simulator::from_spec(spec.clone())
            .unwrap()
            .run_streaming(97, &mut sink)
            .unwrap();
        assert!(sink.chunks > 10, "{model:?}: {} chunks", sink.chunks);
        assert!(streamed.signals.is_empty() && !streamed.stopped);
        assert_eq!(sink.all, whole.signals, "{model:?}");
        let mut a = serde_json::to_value(summarize(&spec, &whole)).unwrap();
        let mut b = serde_json::to_value(sink.stats.summary(&spec, &streamed)).unwrap();
        for v in [&mut a, &mut b] {
            for key in ["wall_s", "real_time_factor"] {
                v[key] = serde_json::Value::Null;
            }
        }
        assert_eq!(a, b, "{model:?}");
        assert!(!whole.signals.casing.events.is_empty(), "{model:?}: no rub");
    }
}

/// A run too short for a spectrum still has its summary, with the figures it lacks named.
#[test]
fn a_run_too_short_for_a_spectrum_is_summarised_with_its_missing_figures() {
    let text = "preset = \"bench\"\n[simulation]\nduration = 0.001\n";
    let scenario = Scenario::from_toml(text, "test scenario", "test").unwrap();
    let spec = RunSpec::new(&scenario, None).unwrap();
    let out = twin::sim::run(&spec, &mut |_| {}).unwrap();
    let summary = twin::summary::summarize(&spec, &out);
    assert!(summary.completed);
    assert_eq!(summary.samples, out.signals.len());
    assert!(summary.samples < 16);
    assert!(summary.spectrum_window_s.is_none());
    assert!(summary.dominant_frequencies_hz.is_empty());
    assert_eq!(summary.missing.len(), 1, "{:?}", summary.missing);
    assert!(
        summary.missing[0].contains("at least 16 samples"),
        "{:?}",
        summary.missing
    );
}
