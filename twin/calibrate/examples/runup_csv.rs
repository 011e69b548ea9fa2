//! Writes a long synthetic probe record of a Jeffcott run-up, as a CSV that `rig calibrate`
//! reads (`time,x,y,speed_rad_s`), for measuring the calibration on records of any length:
//!
//! ```sh
//! cargo run --release -p twin-calibrate --example runup_csv -- ROWS RATE_HZ PATH [casing]
//! ```
//!
//! The rotor is the bench preset's lateral one (m = 1.384707 kg, k = 3.0e4 N/m, c = 16.3 N·s/m,
//! m_u e = 8e-5 kg·m at 0.7 rad), run up linearly from 0 to 1600 rpm over 75 % of the record and
//! held, read by probes with offsets (20, −10) µm and 0.5 µm of white noise. With `casing`, a
//! casing at 0.25 mm clearance (K_s = 2e5 N/m, μ = 0.05) stops the orbit at resonance. The
//! equations of motion are those of the crate docs, integrated by RK4 with four steps per sample.

use std::f64::consts::PI;
use std::io::Write;

const MASS: f64 = 1.384707;
const STIFFNESS: f64 = 3.0e4;
const DAMPING: f64 = 16.30533;
const UNBALANCE: f64 = 8.0e-5;
const PHASE: f64 = 0.7;
const TOP_RPM: f64 = 1600.0;

fn main() -> std::io::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 4 {
        eprintln!("usage: runup_csv ROWS RATE_HZ PATH [casing]");
        std::process::exit(2);
    }
    let (Ok(rows), Ok(rate)) = (args[1].parse::<usize>(), args[2].parse::<f64>()) else {
        eprintln!("ROWS must be an integer and RATE_HZ a number");
        std::process::exit(2);
    };
    let casing = args.get(4).is_some_and(|a| a == "casing");
    let (clearance, k_s, mu) = (0.25e-3, 2e5, 0.05);
    let dt = 1.0 / rate;
    let duration = rows as f64 * dt;
    let ramp_end = 0.75 * duration;
    let top = TOP_RPM * 2.0 * PI / 60.0;
    let speed = |t: f64| top * (t / ramp_end).min(1.0);
    let accel = |t: f64| if t < ramp_end { top / ramp_end } else { 0.0 };
    // state: [x, y, vx, vy], disc angle integrated exactly (piecewise quadratic)
    let phase = |t: f64| {
        if t < ramp_end {
            0.5 * top / ramp_end * t * t
        } else {
            0.5 * top * ramp_end + top * (t - ramp_end)
        }
    };
    let f = |t: f64, s: [f64; 4]| -> [f64; 4] {
        let (w, wd, p) = (speed(t), accel(t), phase(t) + PHASE);
        let mut fx = UNBALANCE * (w * w * p.cos() + wd * p.sin());
        let mut fy = UNBALANCE * (w * w * p.sin() - wd * p.cos());
        let r = s[0].hypot(s[1]);
        if casing && r > clearance {
            let fnorm = k_s * (r - clearance);
            let (ux, uy) = (s[0] / r, s[1] / r);
            // −K_s (r − δ)(1 + iμ sgn Ω) z/r
            fx += -fnorm * (ux - mu * uy);
            fy += -fnorm * (uy + mu * ux);
        }
        [
            s[2],
            s[3],
            (fx - DAMPING * s[2] - STIFFNESS * s[0]) / MASS,
            (fy - DAMPING * s[3] - STIFFNESS * s[1]) / MASS,
        ]
    };
    let mut out = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(&args[3])?);
    writeln!(out, "time,x,y,speed_rad_s")?;
    let mut s = [0.0; 4];
    let sub = 4;
    let h = dt / sub as f64;
    let mut noise = 0x9E37_79B9_7F4A_7C15u64;
    let mut uniform = || {
        noise ^= noise << 13;
        noise ^= noise >> 7;
        noise ^= noise << 17;
        ((noise >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let mut normal = || (-2.0 * uniform().ln()).sqrt() * (2.0 * PI * uniform()).cos();
    for i in 0..rows {
        let t = i as f64 * dt;
        writeln!(
            out,
            "{:.9},{:.6e},{:.6e},{:.6e}",
            t,
            s[0] + 20e-6 + 0.5e-6 * normal(),
            s[1] - 10e-6 + 0.5e-6 * normal(),
            speed(t)
        )?;
        for j in 0..sub {
            let t = t + j as f64 * h;
            let k1 = f(t, s);
            let k2 = f(t + 0.5 * h, std::array::from_fn(|q| s[q] + 0.5 * h * k1[q]));
            let k3 = f(t + 0.5 * h, std::array::from_fn(|q| s[q] + 0.5 * h * k2[q]));
            let k4 = f(t + h, std::array::from_fn(|q| s[q] + h * k3[q]));
            for q in 0..4 {
                s[q] += h / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q]);
            }
        }
    }
    out.flush()?;
    println!(
        "{rows} rows at {rate} Hz: m {MASS} kg, k {STIFFNESS} N/m, c {DAMPING} N s/m, m_u e {UNBALANCE} kg m at {PHASE} rad{}",
        if casing {
            format!(", casing {clearance} m, K_s {k_s} N/m, mu {mu}")
        } else {
            String::new()
        }
    );
    Ok(())
}
