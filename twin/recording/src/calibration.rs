//! The calibration recording: the measured record and the calibrated twin, overlaid.
//!
//! Schema (timeline `sim_time`, seconds from the record's start): `/measured/{x,y}` and
//! `/twin/{x,y}` \[m\] (the record less its fitted probe offsets), `/orbit/{measured,twin}` the two
//! orbits in mm; `/bode/{amplitude,phase,speed_rpm}` the record's 1X amplitude \[m\], phase \[rad\]
//! and speed \[rpm\] at each 1X window's centre (a Bode plot over the run-up), `/bode/polar` the 1X
//! vector's path in µm, `/spectra/{measured_x,twin_x}` the spectra of X.

use crate::common::{log_series, rgb, TIMELINE};
use crate::rrd_file::{write_rrd_atomically, Live, RecordingName};
use crate::writer::{RecordingError, GIT_COMMIT, VERSION};
use rerun::blueprint::{
    BarChartView, Blueprint, Horizontal, Spatial2DView, Spatial3DView, Tabs, TextDocumentView,
    TimeSeriesView, Vertical,
};
use std::path::Path;
use twin_calibrate::frequency_fit::OneXBin;

/// What the calibration recording draws, bounded whatever the record's length.
#[derive(Debug, Clone, Copy)]
pub struct Overlay<'a> {
    /// Every `stride`-th sample's time from the record's start \[s\].
    pub time: &'a [f64],
    /// Samples of the record per drawn point.
    pub stride: usize,
    /// The record less its fitted probe offsets, x and y \[m\], at `time`.
    pub measured: (&'a [f64], &'a [f64]),
    /// The calibrated twin's x and y \[m\] at `time` (shorter when the twin stopped early).
    pub twin: (&'a [f64], &'a [f64]),
    /// Mean amplitude spectra of x over segments of `spectrum_segment` samples (Hann, each
    /// segment's mean removed): frequencies \[Hz\], the record's and the twin's amplitudes \[m\].
    pub spectra: Option<(&'a [f64], &'a [f64], &'a [f64])>,
    /// Samples per spectrum segment.
    pub spectrum_segment: usize,
    /// The record's 1X bins and the time \[s\] their `t_center` counts from.
    pub bode: Option<(&'a [OneXBin], f64)>,
}

/// Writes the overlay recording to `path` atomically.
pub fn write_overlay_recording(
    path: &Path,
    name: &str,
    overlay: &Overlay<'_>,
) -> Result<(), RecordingError> {
    let Overlay {
        time: t,
        stride,
        measured: (mx, my),
        twin,
        spectra,
        spectrum_segment,
        bode,
    } = *overlay;
    write_rrd_atomically(
        path,
        RecordingName::unnamed(format!("{name} (calibration)")),
        Blueprint::new(Horizontal::new([
            Vertical::new([
                TimeSeriesView::new("X: measured and calibrated twin [m]")
                    .with_contents(["/measured/x", "/twin/x"])
                    .into(),
                TimeSeriesView::new("Y: measured and calibrated twin [m]")
                    .with_contents(["/measured/y", "/twin/y"])
                    .into(),
            ])
            .into(),
            Vertical::new([
                Spatial3DView::new("Orbits [mm]")
                    .with_origin("/orbit")
                    .into(),
                Tabs::new([
                    TimeSeriesView::new("1X amplitude of the record [m] over the run-up")
                        .with_contents(["/bode/amplitude"])
                        .into(),
                    TimeSeriesView::new("1X phase [rad] and speed [rpm] over the run-up")
                        .with_contents(["/bode/phase", "/bode/speed_rpm"])
                        .into(),
                    Spatial2DView::new("1X polar plot of the record [µm] (Re right, Im up)")
                        .with_origin("/bode/polar")
                        .into(),
                ])
                .into(),
                Tabs::new([
                    BarChartView::new("Spectrum of the measured X [m]")
                        .with_origin("/spectra/measured_x")
                        .into(),
                    BarChartView::new("Spectrum of the twin's X [m]")
                        .with_origin("/spectra/twin_x")
                        .into(),
                    TextDocumentView::new("About").with_origin("/about").into(),
                ])
                .into(),
            ])
            .into(),
        ])),
        &Live::None,
        |rec| {
            let n = twin.0.len().min(t.len());
            log_series(
                rec,
                "/measured/x",
                "measured X [m]",
                rgb(200, 200, 200),
                t,
                mx,
            )?;
            log_series(
                rec,
                "/measured/y",
                "measured Y [m]",
                rgb(200, 200, 200),
                t,
                my,
            )?;
            log_series(
                rec,
                "/twin/x",
                "twin X [m]",
                rgb(214, 39, 40),
                &t[..n],
                &twin.0[..n],
            )?;
            log_series(
                rec,
                "/twin/y",
                "twin Y [m]",
                rgb(31, 119, 180),
                &t[..n],
                &twin.1[..n],
            )?;
            let strip = |x: &[f64], y: &[f64]| -> Vec<[f32; 3]> {
                let step = (x.len() / 20_000).max(1);
                x.iter()
                    .zip(y)
                    .step_by(step)
                    .map(|(a, b)| [(a * 1e3) as f32, (b * 1e3) as f32, 0.0])
                    .collect()
            };
            rec.log_static("/orbit", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
            rec.log_static(
                "/orbit/measured",
                &rerun::LineStrips3D::new([strip(mx, my)]).with_colors([rgb(200, 200, 200)]),
            )?;
            rec.log_static(
                "/orbit/twin",
                &rerun::LineStrips3D::new([strip(&twin.0[..n], &twin.1[..n])])
                    .with_colors([rgb(214, 39, 40)]),
            )?;
            // Spectra of X, up to 6 × the top 1X frequency.
            let top = bode
                .and_then(|(b, _)| b.iter().map(|x| x.speed).reduce(f64::max))
                .unwrap_or(0.0);
            let f_max = (6.0 * top / std::f64::consts::TAU).max(50.0);
            if let Some((freq, measured, twin)) = spectra {
                let k = freq.partition_point(|&f| f <= f_max);
                for (path, amplitude, color) in [
                    ("/spectra/measured_x", measured, rgb(200, 200, 200)),
                    ("/spectra/twin_x", twin, rgb(214, 39, 40)),
                ] {
                    rec.log_static(
                        path,
                        &rerun::BarChart::new(&amplitude[..k])
                            .with_abscissa(&freq[..k])
                            .with_color(color),
                    )?;
                }
            }
            if let Some((bins, t0)) = bode {
                rec.log_static(
                    "/bode/polar",
                    &rerun::LineStrips2D::new([bins
                        .iter()
                        .map(|b| [(b.z.re * 1e6) as f32, (-b.z.im * 1e6) as f32])
                        .collect::<Vec<_>>()])
                    .with_colors([rgb(214, 39, 40)]),
                )?;
                // Against the run-up's time (each bin at its window centre): the speed rises with it.
                let times: Vec<f64> = bins.iter().map(|b| b.t_center - t0).collect();
                let amplitude: Vec<f64> = bins.iter().map(|b| b.z.norm()).collect();
                let phase: Vec<f64> = bins.iter().map(|b| b.z.arg()).collect();
                let speed: Vec<f64> = bins
                    .iter()
                    .map(|b| b.speed * 60.0 / std::f64::consts::TAU)
                    .collect();
                log_series(
                    rec,
                    "/bode/amplitude",
                    "1X amplitude [m]",
                    rgb(214, 39, 40),
                    &times,
                    &amplitude,
                )?;
                log_series(
                    rec,
                    "/bode/phase",
                    "1X phase [rad]",
                    rgb(31, 119, 180),
                    &times,
                    &phase,
                )?;
                log_series(
                    rec,
                    "/bode/speed_rpm",
                    "speed [rpm]",
                    rgb(120, 120, 120),
                    &times,
                    &speed,
                )?;
            }
            rec.log_static(
            "/about",
            &rerun::TextDocument::from_markdown(format!(
                "# {name}\n\ntwin {VERSION}, commit `{GIT_COMMIT}`\n\nThe probe record (less its fitted \
                 offsets) and the calibrated twin rerun on the record's speed profile; timeline `{TIMELINE}` \
                 from the record's start. The traces hold every sample in {stride}; the spectra are the \
                 mean of segments of {spectrum_segment} samples.\n"
            )),
        )?;
            Ok(())
        },
    )
}
