//! Measured probe data: a CSV file of lateral displacements (and optionally the axial
//! displacement and the shaft speed) sampled evenly in time.
//!
//! Columns, by header name (order free, extra columns ignored, `#` starts a comment line),
//! separated by `,`, `;` or a tab (the one the header line holds most of):
//! - `time` \[s\], strictly increasing, evenly spaced: steps within [`SAMPLING_TOLERANCE`] of
//!   the mean step are taken as they are; steps within [`RESAMPLE_TOLERANCE`] of it (clock jitter,
//!   times rounded to 1 µs) are resampled onto the mean step by linear interpolation; any
//!   offset (Unix-epoch seconds) is allowed, since times are taken relative to the first;
//! - `x`, `y` \[m\], the two lateral probes;
//! - `z` \[m\], optional;
//! - the shaft speed, optional: `speed_rpm` [rev/min] or `speed_rad_s` [rad/s], not both.
//!
//! Every value must be a finite number. Errors name the file, the line (1 = the header), the
//! column and the value.
//!
//! [`reader`] reads the file as a stream in bounded memory ([`ProbeScan`]); [`ProbeRecord`]
//! holds a whole record in memory.

pub mod reader;

pub use reader::{ProbeScan, Sample, Sampling, Source, TimeRange, RESAMPLE_TOLERANCE};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Fewest data rows accepted.
pub const MIN_ROWS: usize = 64;

/// Largest deviation of one time step from the mean step, relative to the mean step, for which
/// the samples are taken as they are (beyond it, up to [`RESAMPLE_TOLERANCE`], they are
/// resampled onto the mean step).
pub const SAMPLING_TOLERANCE: f64 = 1e-6;

/// Why a probe file was refused. Line numbers count from 1, the header being line 1.
#[derive(Debug, Error)]
pub enum ProbeError {
    /// The file cannot be opened or read, or is not CSV (ragged rows, bad UTF-8).
    #[error("probe file {path}{}: {message}", at_line(*line))]
    Read {
        /// The file.
        path: PathBuf,
        /// The line, when known.
        line: Option<u64>,
        /// What went wrong.
        message: String,
    },
    /// A required column is not in the header.
    #[error("probe file {path}, line 1: no column `{column}` in the header (required: time, x, y; optional: z, speed_rpm or speed_rad_s)")]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The missing column.
        column: &'static str,
    },
    /// Both speed columns are present.
    #[error("probe file {path}, line 1: columns `speed_rpm` and `speed_rad_s` both given; allowed one of them")]
    TwoSpeeds {
        /// The file.
        path: PathBuf,
    },
    /// A row has more or fewer cells than the header.
    #[error("probe file {path}, line {line}: {fields} fields, the header has {expected}; allowed rows of the header's width")]
    FieldCount {
        /// The file.
        path: PathBuf,
        /// Line of the row.
        line: u64,
        /// Fields in the row.
        fields: usize,
        /// Fields in the header.
        expected: usize,
    },
    /// A cell is not a number.
    #[error("probe file {path}, line {line}, column `{column}`: {value:?} is not a number")]
    NotANumber {
        /// The file.
        path: PathBuf,
        /// The line.
        line: u64,
        /// The column.
        column: String,
        /// The cell's text.
        value: String,
    },
    /// A cell is NaN or ±∞.
    #[error("probe file {path}, line {line}, column `{column}`: {value} is not finite; allowed finite values only")]
    NonFinite {
        /// The file.
        path: PathBuf,
        /// The line.
        line: u64,
        /// The column.
        column: String,
        /// The value.
        value: f64,
    },
    /// Time does not increase.
    #[error("probe file {path}, line {line}, column `time`: {value} s does not exceed the previous time {previous} s; allowed strictly increasing times")]
    NonMonotonic {
        /// The file.
        path: PathBuf,
        /// The line.
        line: u64,
        /// The time on that line \[s\].
        value: f64,
        /// The time on the line before \[s\].
        previous: f64,
    },
    /// A time step departs from the mean step by more than [`RESAMPLE_TOLERANCE`].
    #[error("probe file {path}, line {line}, column `time`: {value} s is {step:e} s after the previous sample, the mean step is {mean_step:e} s; allowed within {tolerance:e} of it (relative; the sampling must be even up to jitter, which is resampled)")]
    UnevenSampling {
        /// The file.
        path: PathBuf,
        /// The line.
        line: u64,
        /// The time on that line \[s\].
        value: f64,
        /// Its step from the previous sample \[s\].
        step: f64,
        /// The mean step \[s\].
        mean_step: f64,
        /// The relative tolerance ([`RESAMPLE_TOLERANCE`]).
        tolerance: f64,
    },
    /// Too few data rows (in the time range read).
    #[error("probe file {path}: {rows} data rows{range}; allowed at least {min}")]
    TooFewRows {
        /// The file.
        path: PathBuf,
        /// The rows read.
        rows: usize,
        /// The minimum ([`MIN_ROWS`]).
        min: usize,
        /// ` in the time range …`, or empty for the whole file.
        range: String,
    },
    /// A bound of the time range is not usable.
    #[error("probe file {path}: {bound} = {value} s is out of range: allowed {allowed}")]
    Range {
        /// The file.
        path: PathBuf,
        /// `--from` or `--to`.
        bound: &'static str,
        /// The bound \[s\].
        value: f64,
        /// The allowed range.
        allowed: String,
    },
}

fn at_line(line: Option<u64>) -> String {
    line.map(|l| format!(", line {l}")).unwrap_or_default()
}

/// An evenly sampled probe record, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeRecord {
    /// Sample times \[s\], as in the file (on the mean step, `t_first + k·dt`, when resampled).
    pub time: Vec<f64>,
    /// Lateral displacement x \[m\].
    pub x: Vec<f64>,
    /// Lateral displacement y \[m\].
    pub y: Vec<f64>,
    /// Axial displacement z \[m\], when given.
    pub z: Option<Vec<f64>>,
    /// Shaft speed [rad/s] (converted from rpm if the file gives `speed_rpm`), when given.
    pub speed_rad_s: Option<Vec<f64>>,
    /// Sampling interval: the mean time step \[s\].
    pub dt: f64,
}

impl ProbeRecord {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether the record has no samples (never, for a record that was read).
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Reads and checks a probe CSV file.
    pub fn from_path(path: &Path) -> Result<Self, ProbeError> {
        Self::read(Source::File(path), TimeRange::ALL).map(|(r, _)| r)
    }

    /// Reads and checks probe CSV `text`; `path` names it in errors.
    pub fn from_csv(text: &str, path: &Path) -> Result<Self, ProbeError> {
        Self::read(Source::Text(text.as_bytes(), path), TimeRange::ALL).map(|(r, _)| r)
    }

    /// Reads and checks the rows of `source` within `range` (two passes, [`ProbeScan`]), with
    /// the first pass's account of the record (its sampling, whether it was resampled).
    pub fn read(source: Source<'_>, range: TimeRange) -> Result<(Self, ProbeScan), ProbeError> {
        let scan = ProbeScan::scan(source, range)?;
        let n = scan.rows;
        let mut time = Vec::with_capacity(n);
        let (mut x, mut y) = (Vec::with_capacity(n), Vec::with_capacity(n));
        let mut z = scan.columns.has_z.then(|| Vec::with_capacity(n));
        let mut w = scan
            .columns
            .speed_column
            .as_ref()
            .map(|_| Vec::with_capacity(n));
        scan.for_each_sample(source, |s| -> Result<(), ProbeError> {
            time.push(s.time);
            x.push(s.x);
            y.push(s.y);
            if let Some(z) = z.as_mut() {
                z.push(s.z);
            }
            if let Some(w) = w.as_mut() {
                w.push(s.speed_rad_s);
            }
            Ok(())
        })?;
        let dt = scan.dt;
        Ok((
            Self {
                time,
                x,
                y,
                z,
                speed_rad_s: w,
                dt,
            },
            scan,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A valid file of `n` rows at 1 kHz, with the given extra header and cells.
    fn csv_text(n: usize, header: &str, extra: impl Fn(usize) -> String) -> String {
        let mut s = format!("time,x,y{header}\n");
        for i in 0..n {
            let t = i as f64 * 1e-3;
            s.push_str(&format!(
                "{t},{},{}{}\n",
                1e-4 * (t * 60.0).cos(),
                1e-4 * (t * 60.0).sin(),
                extra(i)
            ));
        }
        s
    }

    fn parse(text: &str) -> Result<ProbeRecord, ProbeError> {
        ProbeRecord::from_csv(text, Path::new("p.csv"))
    }

    /// Replaces data row `row` (0-based; line `row + 2`) of `text` by `line`.
    fn with_row(text: &str, row: usize, line: &str) -> String {
        let mut lines: Vec<&str> = text.lines().collect();
        lines[row + 1] = line;
        lines.join("\n") + "\n"
    }

    #[test]
    fn reads_a_valid_file_with_rpm() {
        let r = parse(&csv_text(100, ",z,speed_rpm", |_| ",0.001,600".into())).unwrap();
        assert_eq!(r.len(), 100);
        assert!((r.dt - 1e-3).abs() < 1e-15);
        assert_eq!(r.z.as_ref().map(|z| z.len()), Some(100));
        let w = r.speed_rad_s.unwrap();
        assert!((w[0] - 20.0 * std::f64::consts::PI).abs() < 1e-12);
        let r = parse(&csv_text(64, ",speed_rad_s", |_| ",5.0".into())).unwrap();
        assert_eq!(r.speed_rad_s.unwrap()[63], 5.0);
        assert!(r.z.is_none());
    }

    #[test]
    fn each_error_names_its_line_and_column() {
        let good = csv_text(100, "", |_| String::new());
        let msg = |text: &str| parse(text).unwrap_err().to_string();

        let e = msg(&good.replacen("time,x,y", "time,x,yy", 1));
        assert!(e.contains("line 1") && e.contains("`y`"), "{e}");
        let e = msg(&csv_text(100, ",speed_rpm,speed_rad_s", |_| ",1,2".into()));
        assert!(e.contains("line 1") && e.contains("both"), "{e}");

        let e = msg(&with_row(&good, 10, "0.010,abc,0"));
        assert!(
            e.contains("p.csv") && e.contains("line 12") && e.contains("`x`") && e.contains("abc"),
            "{e}"
        );
        let e = msg(&with_row(&good, 20, "0.020,0,NaN"));
        assert!(
            e.contains("line 22") && e.contains("`y`") && e.contains("NaN"),
            "{e}"
        );
        let e = msg(&with_row(&good, 20, "0.020,inf,0"));
        assert!(
            e.contains("line 22") && e.contains("`x`") && e.contains("inf"),
            "{e}"
        );
        let e = msg(&with_row(&good, 30, "0.028,0,0"));
        assert!(
            e.contains("line 32") && e.contains("`time`") && e.contains("0.028"),
            "{e}"
        );
        let e = msg(&with_row(&good, 40, "0.0401,0,0"));
        assert!(e.contains("line 42") && e.contains("even"), "{e}");
        let e = msg(&csv_text(63, "", |_| String::new()));
        assert!(e.contains("63 data rows") && e.contains("64"), "{e}");
        let e = msg(&with_row(&good, 5, "0.005,0"));
        assert!(e.contains("line 7"), "{e}");
        let e = msg(&with_row(&good, 5, "0.005,0,0,7"));
        assert!(e.contains("line 7"), "{e}");
    }

    #[test]
    fn a_missing_file_is_named() {
        let e = ProbeRecord::from_path(Path::new("/nonexistent/p.csv")).unwrap_err();
        assert!(e.to_string().contains("/nonexistent/p.csv"), "{e}");
    }
}
