//! `rig live` end to end, through the real binaries: `rig replay REC --to - | rig live -`, the
//! record the bench's 8 s run-up at 10 kHz made by `rig run --csv`.
//!
//! - `as_fast_as_it_goes/<model>`: the record sent as fast as `rig live` takes it; 8 s (2 s for
//!   the segmented shaft) over the median is the real-time factor the twin sustains.
//! - `real_time_x5/multibody`: the record sent at 5 times its rate, as a rig five times faster
//!   would; the twin keeps pace when the summary's `max_lag_s` stays near 0.
//!
//! After each, the last run's summary figures are printed: the largest lag behind the stream's
//! clock and the latency from a line's arrival to its indicators and alarms (50th, 90th, 99th
//! percentile, largest). Targets: multibody at least 5× real time, latency p99 at most 20 ms.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // a bench may fail loudly

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

const RIG: &str = env!("CARGO_BIN_EXE_rig");

fn shipped(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name)
}

/// Replays `record` at `rate` into `rig live` with `twin`; returns the summary.
fn stream(dir: &Path, record: &str, twin: &str, rate: &str) -> serde_json::Value {
    let mut replay = Command::new(RIG)
        .args(["replay", record, "--to", "-", "--rate", rate])
        .current_dir(dir)
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let pipe = replay.stdout.take().unwrap();
    let live = Command::new(RIG)
        .args([
            "live",
            "-",
            "--scenario",
            twin,
            "--quiet",
            "--out",
            "bench.rrd",
        ])
        .current_dir(dir)
        .stdin(pipe)
        .stdout(Stdio::null())
        .output()
        .unwrap();
    assert!(replay.wait().unwrap().success());
    assert!(
        live.status.success(),
        "{}",
        String::from_utf8_lossy(&live.stderr)
    );
    let text = std::fs::read_to_string(dir.join("bench.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn report(name: &str, s: &serde_json::Value) {
    let l = &s["latency_s"];
    let ms = |k: usize| l[k].as_f64().unwrap() * 1e3;
    println!(
        "{name}: {} samples, max lag {:.4} s, latency p50 {:.3} ms, p90 {:.3} ms, p99 {:.3} ms, max {:.2} ms",
        s["samples"],
        s["max_lag_s"].as_f64().unwrap(),
        ms(0),
        ms(1),
        ms(2),
        ms(3)
    );
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = Command::new(RIG)
        .arg("run")
        .arg(shipped("default.toml"))
        .args(["--quiet", "--out", "rec.rrd", "--csv", "rec.csv"])
        .current_dir(d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The first 2 s (20 001 samples) for the segmented shaft, slower than real time.
    let text = std::fs::read_to_string(d.join("rec.csv")).unwrap();
    let short: String = text.lines().take(20_002).flat_map(|l| [l, "\n"]).collect();
    std::fs::write(d.join("rec2s.csv"), short).unwrap();
    let twin = std::fs::read_to_string(shipped("live/twin.toml")).unwrap();
    for model in ["multibody", "reference", "segmented"] {
        let mut changed = twin.replace("model = \"multibody\"", &format!("model = \"{model}\""));
        if model == "segmented" {
            // N = 21 segments need a step of 12.5 µs; sampled at the stream's 0.1 ms
            changed = changed.replace("dt = 1e-4", "dt = 1.25e-5\nsample_dt = 1e-4");
        }
        assert!(changed.contains(model));
        std::fs::write(d.join(format!("{model}.toml")), changed).unwrap();
    }
    let mut group = c.benchmark_group("live");
    group.sample_size(10);
    for (model, record) in [
        ("multibody", "rec.csv"),
        ("reference", "rec.csv"),
        ("segmented", "rec2s.csv"),
    ] {
        let twin = format!("{model}.toml");
        let mut last = None;
        group.bench_function(format!("as_fast_as_it_goes/{model}"), |b| {
            b.iter(|| last = Some(stream(d, record, &twin, "1e6")))
        });
        if let Some(s) = last {
            report(&format!("as fast as it goes, {model}"), &s);
        }
    }
    let mut last = None;
    group.bench_function("real_time_x5/multibody", |b| {
        b.iter(|| last = Some(stream(d, "rec.csv", "multibody.toml", "5")))
    });
    if let Some(s) = last {
        report("5 times real time, multibody", &s);
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
