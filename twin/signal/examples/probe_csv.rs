//! Writes a synthetic probe CSV (a forward 1X whirl at 17.3 Hz with a 2X line and a 61.7 Hz
//! line, constant speed) for measuring `rig analyze`:
//!
//! ```sh
//! cargo run --release -p twin-signal --example probe_csv -- ROWS FS_HZ OUT.csv [epoch] [us]
//! ```
//!
//! `epoch` adds 1.7e9 s to every time (Unix-epoch seconds); `us` rounds the times to 1 µs.

use std::f64::consts::TAU;
use std::io::Write;

fn main() -> std::io::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let usage = || {
        std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "usage: probe_csv ROWS FS_HZ OUT.csv [epoch] [us]",
        )
    };
    let rows: usize = args.get(1).and_then(|s| s.parse().ok()).ok_or_else(usage)?;
    let fs: f64 = args.get(2).and_then(|s| s.parse().ok()).ok_or_else(usage)?;
    let path = args.get(3).ok_or_else(usage)?;
    let epoch = args.iter().any(|a| a == "epoch");
    let micro = args.iter().any(|a| a == "us");
    let mut out = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(path)?);
    writeln!(out, "time,x,y,speed_rpm")?;
    let w = TAU * 17.3;
    let rpm = 17.3 * 60.0;
    for i in 0..rows {
        let mut t = i as f64 / fs;
        if micro {
            t = (t * 1e6).round() / 1e6;
        }
        let x = 1e-4 * (w * t + 0.7).cos()
            + 3e-5 * (2.0 * w * t + 0.4).cos()
            + 1e-5 * (TAU * 61.7 * t).cos();
        let y = 1e-4 * (w * t + 0.7).sin()
            + 3e-5 * (2.0 * w * t + 0.4).sin()
            + 1e-5 * (TAU * 61.7 * t).sin();
        if epoch {
            writeln!(out, "{:.6},{x:.6e},{y:.6e},{rpm}", 1.7e9 + t)?;
        } else {
            writeln!(out, "{t},{x:.6e},{y:.6e},{rpm}")?;
        }
    }
    out.flush()
}
