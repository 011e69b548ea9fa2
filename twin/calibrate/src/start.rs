//! The state a record starts in, for a rerun that starts where the record does.
//!
//! A linear rotor's motion from a start state (x₀, v₀) is its motion from rest plus the free
//! response x₀ h₁(t) + v₀ h₂(t) of its mode (ω_n, ζ):
//!
//! ```text
//!   h₁(t) = e^{−ζω_n t} (cos ω_d t + ζω_n/ω_d sin ω_d t),   h₂(t) = e^{−ζω_n t} sin(ω_d t)/ω_d,
//! ```
//!
//! ω_d = ω_n √(1 − ζ²). So the start state is the least-squares fit of h₁ and h₂ to the record less
//! the model's motion from rest over the first stretch of the record: every sample of it counts,
//! so the noise averages out, where a derivative at the first sample would amplify it.

use nalgebra::{Matrix2, Vector2};

/// The start state (x₀ [unit], v₀ [unit/s]) of a mode of natural frequency `omega_n` [rad/s] and
/// damping ratio `zeta` (< 1) from `residual`: the record less the model's motion from rest, at
/// the samples k·`dt` \[s\]. `None` for fewer than two samples or a degenerate fit.
pub fn start_from_residual(residual: &[f64], dt: f64, omega_n: f64, zeta: f64) -> Option<[f64; 2]> {
    if residual.len() < 2 || !(dt > 0.0 && omega_n > 0.0 && (0.0..1.0).contains(&zeta)) {
        return None;
    }
    let decay = zeta * omega_n;
    let omega_d = omega_n * (1.0 - zeta * zeta).sqrt();
    let mut normal = Matrix2::<f64>::zeros();
    let mut rhs = Vector2::<f64>::zeros();
    for (k, &r) in residual.iter().enumerate() {
        let t = k as f64 * dt;
        let (s, c) = (omega_d * t).sin_cos();
        let e = (-decay * t).exp();
        let row = Vector2::new(e * (c + decay / omega_d * s), e * s / omega_d);
        normal += row * row.transpose();
        rhs += row * r;
    }
    let x = normal.try_inverse()? * rhs;
    (x[0].is_finite() && x[1].is_finite()).then_some([x[0], x[1]])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The free response of a mode with noise on it: the start state back within the noise's
    /// reach (measured 4.4e-3 of x₀ and 8.3e-3 of v₀ under a uniform noise of ±5 % of x₀, 0.3 s).
    #[test]
    fn the_start_of_a_ringing_mode() {
        let (wn, zeta, dt) = (140.0, 0.035, 5e-4);
        let (x0, v0) = (-1.2e-4, 6.6e-3);
        let wd = wn * (1.0f64 - zeta * zeta).sqrt();
        let mut seed = 0x2545_F491_4F6C_DD1Du64;
        let mut noise = || {
            // a uniform variate in [−1, 1)
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        };
        let signal: Vec<f64> = (0..600)
            .map(|k| {
                let t = k as f64 * dt;
                let e = (-zeta * wn * t).exp();
                e * (x0 * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin())
                    + v0 * (wd * t).sin() / wd)
                    + 0.05 * x0.abs() * noise()
            })
            .collect();
        let [x, v] = start_from_residual(&signal, dt, wn, zeta).unwrap();
        let (dx, dv) = ((x / x0 - 1.0).abs(), (v / v0 - 1.0).abs());
        println!("x0 off by {dx:.2e}, v0 by {dv:.2e}");
        assert!(dx < 1.5e-2 && dv < 3e-2, "{dx} {dv}");
        assert!(start_from_residual(&signal[..1], dt, wn, zeta).is_none());
    }
}
