//! Times one pass of the probe-CSV reader over a file (the first pass of `rig analyze`):
//!
//! ```sh
//! cargo run --release -p twin-signal --example probe_scan -- PROBES.csv
//! ```

use std::path::Path;
use twin_signal::probes::{ProbeScan, Source, TimeRange};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .ok_or("usage: probe_scan PROBES.csv")?;
    let start = std::time::Instant::now();
    let scan = ProbeScan::scan(Source::File(Path::new(&path)), TimeRange::ALL)?;
    let s = start.elapsed().as_secs_f64();
    println!(
        "{} rows in {s:.3} s: {:.3e} rows/s ({:?}, max step deviation {:.2e})",
        scan.rows,
        scan.rows as f64 / s,
        scan.sampling,
        scan.max_step_deviation
    );
    Ok(())
}
