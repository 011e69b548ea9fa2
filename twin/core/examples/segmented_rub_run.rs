//! One run of the segmented benchmark's scenario (`experiments/benches/segmented.rs`: the bench
//! rig at N = 21 and 1.25e-5 s, 1600 rpm, rub at every step in a prestressed casing and at the rub
//! screw, 20 ms) through `twin::sim::run`, for instruction counts:
//!
//! ```sh
//! cargo build --release -p twin --example segmented_rub_run
//! valgrind --tool=callgrind --callgrind-out-file=cg.out target/release/examples/segmented_rub_run
//! callgrind_annotate --inclusive=yes cg.out | grep "twin::sim::run "
//! ```
//!
//! `segmented_rub_run [MODEL] [RUNS]`: MODEL `segmented` (default) or `multibody`; RUNS the number
//! of runs, whose mean wall time it prints.

use anyhow::{bail, Context, Result};
use twin::{ModelKind, RunSpec, Scenario};

const SCENARIO: &str = "preset = \"bench\"\n\
    [casing]\nclearance = 2e-5\npreload = 4e-5\n[rub_screw]\nclearance = 2e-5\n\
    [drive]\nprofile = \"constant\"\nspeed_rpm = 1600.0\n\
    [simulation]\nduration = 0.02\ndt = 1.25e-5\nsample_dt = 1e-4\n";

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let model = match args.next().as_deref() {
        None | Some("segmented") => ModelKind::Segmented,
        Some("multibody") => ModelKind::Multibody,
        Some(other) => bail!("model `{other}`: allowed `segmented` or `multibody`"),
    };
    let runs: usize = match args.next() {
        Some(n) => n.parse().context("RUNS: a positive integer")?,
        None => 1,
    };
    let scenario = Scenario::from_toml(SCENARIO, "segmented rub", "example")?;
    let spec = RunSpec::new(&scenario, Some(model))?;
    let start = std::time::Instant::now();
    for _ in 0..runs.max(1) {
        let out = twin::sim::run(&spec, &mut |_| {})?;
        if let Some(failure) = out.failure {
            bail!("the run failed: {failure:?}");
        }
    }
    println!(
        "{:.3} ms per run",
        start.elapsed().as_secs_f64() * 1e3 / runs.max(1) as f64
    );
    Ok(())
}
