//! The probe CSV as a stream: the header (with its separator), then one row at a time into a
//! reused buffer, without allocation per row.
//!
//! A record is read in two passes of [`ProbeScan`]:
//! 1. [`ProbeScan::scan`] reads every row once: it checks each cell, that time increases, counts
//!    the rows and keeps the first and last time, the extreme steps and running means and
//!    variances (Welford). The sampling is then judged against the mean step
//!    `(t_last − t_first)/(n − 1)`.
//! 2. [`ProbeScan::for_each_sample`] reads the rows again and hands out the samples on the even
//!    grid: as they are when every step is within [`SAMPLING_TOLERANCE`] of the mean step, else
//!    linearly interpolated onto `t_first + k·dt` when every step is within
//!    [`RESAMPLE_TOLERANCE`] of it. Beyond that the record is refused, at the first line whose
//!    step departs by more.
//!
//! Times are taken relative to the first sample before any step is formed, so that Unix-epoch
//! times (≈1.7e9 s, where an f64 resolves 0.24 µs) keep their microseconds.
//!
//! Memory is bounded: one line buffer and a few scalars, whatever the record's length.

use super::{ProbeError, MIN_ROWS, SAMPLING_TOLERANCE};
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

/// Largest deviation of one time step from the mean step, relative to the mean step, that is
/// resampled onto the mean step (linear interpolation); a larger one is refused.
pub const RESAMPLE_TOLERANCE: f64 = 0.05;

/// Size of the read buffer \[bytes\].
const READ_BUFFER: usize = 1 << 20;

/// Where the CSV text comes from. Each pass opens it afresh.
#[derive(Debug, Clone, Copy)]
pub enum Source<'a> {
    /// A file on disk.
    File(&'a Path),
    /// Text in memory; the path names it in errors.
    Text(&'a [u8], &'a Path),
}

impl Source<'_> {
    fn path(&self) -> &Path {
        match self {
            Source::File(p) | Source::Text(_, p) => p,
        }
    }

    fn open(&self) -> Result<Box<dyn BufRead + '_>, ProbeError> {
        match self {
            Source::File(p) => {
                let f = File::open(p).map_err(|e| ProbeError::Read {
                    path: p.to_path_buf(),
                    line: None,
                    message: e.to_string(),
                })?;
                Ok(Box::new(BufReader::with_capacity(READ_BUFFER, f)))
            }
            Source::Text(t, _) => Ok(Box::new(*t)),
        }
    }
}

/// A time range in the record's time base (the file's `time` column) \[s\]: rows with
/// `from_s ≤ time ≤ to_s` are read.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TimeRange {
    /// First time read \[s\]; from the first row when `None`.
    pub from_s: Option<f64>,
    /// Last time read \[s\]; to the last row when `None`.
    pub to_s: Option<f64>,
}

impl TimeRange {
    /// The whole record.
    pub const ALL: TimeRange = TimeRange {
        from_s: None,
        to_s: None,
    };

    /// Whether the range is the whole record.
    pub fn is_all(&self) -> bool {
        self.from_s.is_none() && self.to_s.is_none()
    }

    fn check(&self, path: &Path) -> Result<(), ProbeError> {
        let bad = |bound: &'static str, value: f64, allowed: String| ProbeError::Range {
            path: path.to_owned(),
            bound,
            value,
            allowed,
        };
        for (bound, v) in [("--from", self.from_s), ("--to", self.to_s)] {
            if let Some(v) = v {
                if !v.is_finite() {
                    return Err(bad(bound, v, "a finite time in s".into()));
                }
            }
        }
        if let (Some(a), Some(b)) = (self.from_s, self.to_s) {
            if b <= a {
                return Err(bad("--to", b, format!("> --from = {a} s")));
            }
        }
        Ok(())
    }

    fn describe(&self) -> String {
        let f = |v: Option<f64>| v.map(|v| format!("{v} s")).unwrap_or_else(|| "…".into());
        format!("{} to {}", f(self.from_s), f(self.to_s))
    }
}

/// What one column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Slot {
    Ignored,
    Time,
    X,
    Y,
    Z,
    Speed,
    Keyphasor,
}

/// The header: the separator and where each column is.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    /// The field separator: `,`, `;` or a tab.
    pub separator: u8,
    /// Fields per line.
    pub fields: usize,
    /// Whether the file gives `z`.
    pub has_z: bool,
    /// The speed column's name (`speed_rpm` or `speed_rad_s`), when given.
    pub speed_column: Option<String>,
    /// The keyphasor column's name, when asked for.
    pub keyphasor_column: Option<String>,
    /// Factor from the speed column's unit to rad/s.
    speed_factor: f64,
    slots: Vec<Slot>,
}

impl Columns {
    /// The separator as a name for messages and reports.
    pub fn separator_name(&self) -> &'static str {
        separator_name(self.separator)
    }
}

/// `,` → "comma", `;` → "semicolon", tab → "tab".
pub fn separator_name(sep: u8) -> &'static str {
    match sep {
        b';' => "semicolon",
        b'\t' => "tab",
        _ => "comma",
    }
}

/// One data row, SI units. Cells that the file does not give are 0.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Row {
    /// The row's line (1 = the first line of the file).
    pub line: u64,
    /// Time, as in the file \[s\].
    pub time: f64,
    /// Lateral displacement x \[m\].
    pub x: f64,
    /// Lateral displacement y \[m\].
    pub y: f64,
    /// Axial displacement z \[m\] (0 when not given).
    pub z: f64,
    /// Shaft speed [rad/s] (0 when not given).
    pub speed_rad_s: f64,
    /// The keyphasor signal, in its own unit (0 when not asked for).
    pub keyphasor: f64,
}

fn trim(mut s: &[u8]) -> &[u8] {
    while let [first, rest @ ..] = s {
        if first.is_ascii_whitespace() {
            s = rest;
        } else {
            break;
        }
    }
    while let [rest @ .., last] = s {
        if last.is_ascii_whitespace() {
            s = rest;
        } else {
            break;
        }
    }
    if let [b'"', inner @ .., b'"'] = s {
        inner
    } else {
        s
    }
}

/// Reads rows one at a time into one reused line buffer.
pub struct RowReader<R> {
    reader: R,
    path: PathBuf,
    line: u64,
    buf: Vec<u8>,
    columns: Columns,
}

impl<R: BufRead> RowReader<R> {
    /// Reads the header (comment lines, starting with `#`, and empty lines before it are
    /// skipped) and finds the columns; `path` names the file in errors.
    pub fn new(reader: R, path: &Path) -> Result<Self, ProbeError> {
        Self::with_speed_column(reader, path, None)
    }

    /// As [`RowReader::new`], with the speed read from the column `speed` when given (in rpm
    /// when its name ends in `_rpm`, else in rad/s; for example `motor_speed_rad_s` of
    /// `rig run --csv`) instead of `speed_rpm` or `speed_rad_s`.
    pub fn with_speed_column(
        reader: R,
        path: &Path,
        speed: Option<&str>,
    ) -> Result<Self, ProbeError> {
        Self::with_columns(reader, path, speed, None)
    }

    /// As [`RowReader::with_speed_column`], with a keyphasor column `keyphasor` too (read into
    /// [`Row::keyphasor`]; `twin_signal::keyphasor` turns it into speed).
    pub fn with_columns(
        mut reader: R,
        path: &Path,
        speed: Option<&str>,
        keyphasor: Option<&str>,
    ) -> Result<Self, ProbeError> {
        let mut buf = Vec::with_capacity(256);
        let mut line = 0u64;
        loop {
            buf.clear();
            let read = reader
                .read_until(b'\n', &mut buf)
                .map_err(|e| read_error(path, Some(line + 1), e.to_string()))?;
            if read == 0 {
                return Err(read_error(
                    path,
                    None,
                    "no header line: the file is empty".into(),
                ));
            }
            line += 1;
            let t = trim(&buf);
            if !t.is_empty() && t[0] != b'#' {
                break;
            }
        }
        let header = std::str::from_utf8(trim_line(&buf))
            .map_err(|_| read_error(path, Some(line), "the header is not UTF-8".into()))?;
        let separator = [b',', b';', b'\t']
            .into_iter()
            .max_by_key(|&s| (header.bytes().filter(|&b| b == s).count(), s == b','))
            .unwrap_or(b',');
        let names: Vec<String> = header
            .split(separator as char)
            .map(|n| String::from_utf8_lossy(trim(n.as_bytes())).into_owned())
            .collect();
        let find = |name: &str| names.iter().position(|h| h == name);
        let need = |name: &'static str| {
            find(name).ok_or(ProbeError::MissingColumn {
                path: path.to_owned(),
                column: name,
            })
        };
        let (it, ix, iy) = (need("time")?, need("x")?, need("y")?);
        let iz = find("z");
        let chosen = match speed {
            None => None,
            Some(name) => {
                let i = find(name).ok_or_else(|| {
                    read_error(
                        path,
                        Some(line),
                        format!("no column `{name}` in the header (the speed column asked for)"),
                    )
                })?;
                let factor = if name.ends_with("_rpm") {
                    2.0 * std::f64::consts::PI / 60.0
                } else {
                    1.0
                };
                Some((i, name.to_owned(), factor))
            }
        };
        let speed = match chosen {
            Some(c) => Some(c),
            None => match (find("speed_rpm"), find("speed_rad_s")) {
                (Some(_), Some(_)) => {
                    return Err(ProbeError::TwoSpeeds {
                        path: path.to_owned(),
                    })
                }
                (Some(i), None) => {
                    Some((i, "speed_rpm".to_owned(), 2.0 * std::f64::consts::PI / 60.0))
                }
                (None, Some(i)) => Some((i, "speed_rad_s".to_owned(), 1.0)),
                (None, None) => None,
            },
        };
        let keyphasor = match keyphasor {
            None => None,
            Some(name) => Some(find(name).ok_or_else(|| {
                read_error(
                    path,
                    Some(line),
                    format!("no column `{name}` in the header (the keyphasor column asked for)"),
                )
            })?),
        };
        let mut slots = vec![Slot::Ignored; names.len()];
        slots[it] = Slot::Time;
        slots[ix] = Slot::X;
        slots[iy] = Slot::Y;
        if let Some(i) = iz {
            slots[i] = Slot::Z;
        }
        if let Some((i, _, _)) = speed {
            slots[i] = Slot::Speed;
        }
        if let Some(i) = keyphasor {
            slots[i] = Slot::Keyphasor;
        }
        Ok(Self {
            reader,
            path: path.to_owned(),
            line,
            buf,
            columns: Columns {
                separator,
                fields: names.len(),
                has_z: iz.is_some(),
                speed_column: speed.as_ref().map(|s| s.1.clone()),
                keyphasor_column: keyphasor.and_then(|i| names.get(i).cloned()),
                speed_factor: speed.map(|s| s.2).unwrap_or(1.0),
                slots,
            },
        })
    }

    /// The header's columns.
    pub fn columns(&self) -> &Columns {
        &self.columns
    }

    /// The next data row (comment and empty lines skipped), or `None` at the end. With
    /// `time_only`, only the time cell is parsed and checked (the others are counted).
    pub fn next_row(&mut self, time_only: bool) -> Result<Option<Row>, ProbeError> {
        loop {
            self.buf.clear();
            let read = self
                .reader
                .read_until(b'\n', &mut self.buf)
                .map_err(|e| read_error(&self.path, Some(self.line + 1), e.to_string()))?;
            if read == 0 {
                return Ok(None);
            }
            self.line += 1;
            let text = trim_line(&self.buf);
            if text.is_empty() || text[0] == b'#' {
                continue;
            }
            let mut row = Row {
                line: self.line,
                ..Row::default()
            };
            let mut n = 0usize;
            for field in text.split(|&b| b == self.columns.separator) {
                let slot = self.columns.slots.get(n).copied().unwrap_or(Slot::Ignored);
                n += 1;
                if slot == Slot::Ignored || (time_only && slot != Slot::Time) {
                    continue;
                }
                let v = self.cell(field, slot)?;
                match slot {
                    Slot::Time => row.time = v,
                    Slot::X => row.x = v,
                    Slot::Y => row.y = v,
                    Slot::Z => row.z = v,
                    Slot::Speed => row.speed_rad_s = self.columns.speed_factor * v,
                    Slot::Keyphasor => row.keyphasor = v,
                    Slot::Ignored => {}
                }
            }
            if n != self.columns.fields {
                return Err(ProbeError::FieldCount {
                    path: self.path.clone(),
                    line: self.line,
                    fields: n,
                    expected: self.columns.fields,
                });
            }
            return Ok(Some(row));
        }
    }

    fn cell(&self, field: &[u8], slot: Slot) -> Result<f64, ProbeError> {
        let column = || {
            match slot {
                Slot::Time => "time",
                Slot::X => "x",
                Slot::Y => "y",
                Slot::Z => "z",
                Slot::Speed => self.columns.speed_column.as_deref().unwrap_or("speed"),
                Slot::Keyphasor => self
                    .columns
                    .keyphasor_column
                    .as_deref()
                    .unwrap_or("keyphasor"),
                Slot::Ignored => "",
            }
            .to_owned()
        };
        let text = trim(field);
        let value: f64 = std::str::from_utf8(text)
            .ok()
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| ProbeError::NotANumber {
                path: self.path.clone(),
                line: self.line,
                column: column(),
                value: String::from_utf8_lossy(text).into_owned(),
            })?;
        if value.is_finite() {
            Ok(value)
        } else {
            Err(ProbeError::NonFinite {
                path: self.path.clone(),
                line: self.line,
                column: column(),
                value,
            })
        }
    }
}

fn trim_line(buf: &[u8]) -> &[u8] {
    let mut s = buf;
    while let [rest @ .., b'\n' | b'\r'] = s {
        s = rest;
    }
    s
}

fn read_error(path: &Path, line: Option<u64>, message: String) -> ProbeError {
    ProbeError::Read {
        path: path.to_owned(),
        line,
        message,
    }
}

/// How the samples reach the analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sampling {
    /// Every step within [`SAMPLING_TOLERANCE`] of the mean step: the samples as they are.
    Even,
    /// Steps within [`RESAMPLE_TOLERANCE`] of the mean step: linearly interpolated onto
    /// `t_first + k·dt`.
    Resampled,
}

/// Running mean and variance (Welford).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Running {
    n: f64,
    mean: f64,
    m2: f64,
}

impl Running {
    fn push(&mut self, v: f64) {
        self.n += 1.0;
        let d = v - self.mean;
        self.mean += d / self.n;
        self.m2 += d * (v - self.mean);
    }

    fn std(&self) -> f64 {
        if self.n > 0.0 {
            (self.m2 / self.n).sqrt()
        } else {
            0.0
        }
    }
}

/// The first pass over a probe record: everything the second pass and the analysis need to know
/// in advance, in bounded memory.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeScan {
    /// The file.
    pub path: PathBuf,
    /// The header's columns and separator.
    pub columns: Columns,
    /// The time range read.
    pub range: TimeRange,
    /// Data rows read (within the range).
    pub rows: usize,
    /// Line of the first and of the last row read.
    pub lines: [u64; 2],
    /// Time of the first row read, as in the file \[s\].
    pub first_time_s: f64,
    /// Time of the last row read minus the first \[s\].
    pub span_s: f64,
    /// Mean step `span/(rows − 1)` \[s\].
    pub dt: f64,
    /// Largest |step − dt|/dt over the rows read.
    pub max_step_deviation: f64,
    /// As the samples are handed out.
    pub sampling: Sampling,
    /// Means of x \[m\] and y \[m\] over the rows read (sum / n, in file order).
    pub mean_m: [f64; 2],
    /// Population standard deviations of x \[m\] and y \[m\] about their means.
    pub std_m: [f64; 2],
    /// Mean shaft speed [rad/s] (sum / n, in file order), when given.
    pub mean_speed_rad_s: Option<f64>,
    /// Lowest and highest shaft speed [rad/s] over the rows read, when given.
    pub speed_range_rad_s: Option<[f64; 2]>,
}

/// A sample on the even grid, SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Index on the grid, from 0.
    pub index: usize,
    /// Time in the record's time base \[s\]: as in the file, or `t_first + index·dt` when
    /// resampled.
    pub time: f64,
    /// Lateral displacement x \[m\].
    pub x: f64,
    /// Lateral displacement y \[m\].
    pub y: f64,
    /// Axial displacement z \[m\] (0 when not given).
    pub z: f64,
    /// Shaft speed [rad/s] (0 when not given).
    pub speed_rad_s: f64,
}

fn lerp(a: &Row, b: &Row, t_rel: f64, t0: f64) -> (f64, f64, f64, f64) {
    let (ta, tb) = (a.time - t0, b.time - t0);
    let u = if tb > ta {
        ((t_rel - ta) / (tb - ta)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let l = |p: f64, q: f64| p + u * (q - p);
    (
        l(a.x, b.x),
        l(a.y, b.y),
        l(a.z, b.z),
        l(a.speed_rad_s, b.speed_rad_s),
    )
}

impl ProbeScan {
    /// The first pass: reads every row of `source` within `range` and judges the sampling.
    pub fn scan(source: Source<'_>, range: TimeRange) -> Result<Self, ProbeError> {
        let path = source.path();
        range.check(path)?;
        let mut reader = RowReader::new(source.open()?, path)?;
        let columns = reader.columns().clone();
        let mut rows = 0usize;
        let mut lines = [0u64; 2];
        let (mut t0, mut prev_rel, mut prev_abs) = (0.0, 0.0, f64::NEG_INFINITY);
        let (mut min_step, mut max_step) = (f64::INFINITY, 0.0f64);
        let (mut sx, mut sy, mut sw) = (0.0, 0.0, 0.0);
        let (mut w_lo, mut w_hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut rx, mut ry) = (Running::default(), Running::default());
        // With a range, a row's time is parsed first and its other cells only within the range.
        let ranged = !range.is_all();
        while let Some(mut row) = reader.next_row(ranged)? {
            check_increasing(path, &row, prev_abs)?;
            prev_abs = row.time;
            if range.from_s.is_some_and(|f| row.time < f) {
                continue;
            }
            if range.to_s.is_some_and(|t| row.time > t) {
                break;
            }
            if ranged {
                row = reader.reparse_last()?;
            }
            if rows == 0 {
                t0 = row.time;
                lines[0] = row.line;
            } else {
                let rel = row.time - t0;
                let step = rel - prev_rel;
                min_step = min_step.min(step);
                max_step = max_step.max(step);
                prev_rel = rel;
            }
            lines[1] = row.line;
            rows += 1;
            sx += row.x;
            sy += row.y;
            sw += row.speed_rad_s;
            w_lo = w_lo.min(row.speed_rad_s);
            w_hi = w_hi.max(row.speed_rad_s);
            rx.push(row.x);
            ry.push(row.y);
        }
        if rows < MIN_ROWS {
            return Err(ProbeError::TooFewRows {
                path: path.to_owned(),
                rows,
                min: MIN_ROWS,
                range: if range.is_all() {
                    String::new()
                } else {
                    format!(" in the time range {}", range.describe())
                },
            });
        }
        let dt = prev_rel / (rows - 1) as f64;
        let max_step_deviation = ((max_step - dt).abs()).max((min_step - dt).abs()) / dt;
        let sampling = if max_step_deviation <= SAMPLING_TOLERANCE {
            Sampling::Even
        } else if max_step_deviation <= RESAMPLE_TOLERANCE {
            Sampling::Resampled
        } else {
            return Err(Self::first_uneven_step(source, range, dt)?);
        };
        let n = rows as f64;
        Ok(Self {
            path: path.to_owned(),
            columns: columns.clone(),
            range,
            rows,
            lines,
            first_time_s: t0,
            span_s: prev_rel,
            dt,
            max_step_deviation,
            sampling,
            mean_m: [sx / n, sy / n],
            std_m: [rx.std(), ry.std()],
            mean_speed_rad_s: columns.speed_column.as_ref().map(|_| sw / n),
            speed_range_rad_s: columns.speed_column.as_ref().map(|_| [w_lo, w_hi]),
        })
    }

    /// The refusal of an uneven record: finds the first step beyond [`RESAMPLE_TOLERANCE`]
    /// (one more pass over the time column).
    fn first_uneven_step(
        source: Source<'_>,
        range: TimeRange,
        dt: f64,
    ) -> Result<ProbeError, ProbeError> {
        let path = source.path();
        let mut reader = RowReader::new(source.open()?, path)?;
        let (mut t0, mut prev_rel, mut first) = (0.0, 0.0, true);
        while let Some(row) = reader.next_row(true)? {
            if range.from_s.is_some_and(|f| row.time < f) {
                continue;
            }
            if range.to_s.is_some_and(|t| row.time > t) {
                break;
            }
            if first {
                t0 = row.time;
                first = false;
                continue;
            }
            let rel = row.time - t0;
            let step = rel - prev_rel;
            prev_rel = rel;
            if (step - dt).abs() > RESAMPLE_TOLERANCE * dt {
                return Ok(ProbeError::UnevenSampling {
                    path: path.to_owned(),
                    line: row.line,
                    value: row.time,
                    step,
                    mean_step: dt,
                    tolerance: RESAMPLE_TOLERANCE,
                });
            }
        }
        Err(read_error(
            path,
            None,
            "the file changed while it was read".into(),
        ))
    }

    /// Record length on the grid, `rows·dt` \[s\].
    pub fn duration_s(&self) -> f64 {
        self.rows as f64 * self.dt
    }

    /// The second pass: hands every sample on the even grid to `f`, in order.
    pub fn for_each_sample<E>(
        &self,
        source: Source<'_>,
        mut f: impl FnMut(&Sample) -> Result<(), E>,
    ) -> Result<(), E>
    where
        E: From<ProbeError>,
    {
        let path = source.path();
        let mut reader = RowReader::new(source.open()?, path)?;
        let t0 = self.first_time_s;
        let mut k = 0usize;
        let mut prev: Option<Row> = None;
        let changed = || read_error(path, None, "the file changed while it was read".into());
        let ranged = !self.range.is_all();
        while let Some(mut row) = reader.next_row(ranged)? {
            if self.range.from_s.is_some_and(|f| row.time < f) {
                continue;
            }
            if self.range.to_s.is_some_and(|t| row.time > t) {
                break;
            }
            if ranged {
                row = reader.reparse_last()?;
            }
            match self.sampling {
                Sampling::Even => {
                    if k >= self.rows {
                        return Err(changed().into());
                    }
                    f(&Sample {
                        index: k,
                        time: row.time,
                        x: row.x,
                        y: row.y,
                        z: row.z,
                        speed_rad_s: row.speed_rad_s,
                    })?;
                    k += 1;
                }
                Sampling::Resampled => {
                    let a = prev.unwrap_or(row);
                    let rel = row.time - t0;
                    let mut emit = |k: usize, t_rel: f64, v: (f64, f64, f64, f64)| {
                        f(&Sample {
                            index: k,
                            time: t0 + t_rel,
                            x: v.0,
                            y: v.1,
                            z: v.2,
                            speed_rad_s: v.3,
                        })
                    };
                    // The grid times up to this row's time; the last grid time is the last row's.
                    while k + 1 < self.rows && k as f64 * self.dt <= rel {
                        emit(
                            k,
                            k as f64 * self.dt,
                            lerp(&a, &row, k as f64 * self.dt, t0),
                        )?;
                        k += 1;
                    }
                    if row.line == self.lines[1] && k + 1 == self.rows {
                        emit(k, self.span_s, (row.x, row.y, row.z, row.speed_rad_s))?;
                        k += 1;
                    }
                    prev = Some(row);
                }
            }
        }
        if k != self.rows {
            return Err(changed().into());
        }
        Ok(())
    }
}

impl<R: BufRead> RowReader<R> {
    /// Parses every cell of the row last read by [`RowReader::next_row`] (which may have parsed
    /// its time only).
    fn reparse_last(&mut self) -> Result<Row, ProbeError> {
        let mut row = Row {
            line: self.line,
            ..Row::default()
        };
        let text = trim_line(&self.buf);
        for (n, field) in text.split(|&b| b == self.columns.separator).enumerate() {
            let slot = self.columns.slots.get(n).copied().unwrap_or(Slot::Ignored);
            if slot == Slot::Ignored {
                continue;
            }
            let v = self.cell(field, slot)?;
            match slot {
                Slot::Time => row.time = v,
                Slot::X => row.x = v,
                Slot::Y => row.y = v,
                Slot::Z => row.z = v,
                Slot::Speed => row.speed_rad_s = self.columns.speed_factor * v,
                Slot::Keyphasor => row.keyphasor = v,
                Slot::Ignored => {}
            }
        }
        Ok(row)
    }
}

fn check_increasing(path: &Path, row: &Row, previous: f64) -> Result<(), ProbeError> {
    if row.time <= previous {
        return Err(ProbeError::NonMonotonic {
            path: path.to_owned(),
            line: row.line,
            value: row.time,
            previous,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// `n` rows at `fs` Hz of x = cos(2π·f·t), y = sin(2π·f·t), f = 17.3 Hz, with the time of
    /// row i given by `time(i)` and the cells separated by `sep`.
    fn text(n: usize, fs: f64, sep: &str, time: impl Fn(usize) -> String) -> String {
        let mut s = ["time", "x", "y"].join(sep) + "\n";
        for i in 0..n {
            let t = i as f64 / fs;
            let p = TAU * 17.3 * t;
            s.push_str(&format!(
                "{}{sep}{:e}{sep}{:e}\n",
                time(i),
                p.cos(),
                p.sin()
            ));
        }
        s
    }

    fn read(t: &str, range: TimeRange) -> Result<(ProbeRecord, ProbeScan), ProbeError> {
        ProbeRecord::read(Source::Text(t.as_bytes(), Path::new("p.csv")), range)
    }

    use super::super::ProbeRecord;

    #[test]
    fn semicolons_and_tabs_read_as_commas() {
        let plain = |i: usize| format!("{}", i as f64 * 1e-3);
        let (comma, s0) = read(&text(500, 1e3, ",", plain), TimeRange::ALL).unwrap();
        for sep in [";", "\t", " ; "] {
            let (r, s) = read(&text(500, 1e3, sep, plain), TimeRange::ALL).unwrap();
            assert_eq!(r, comma, "separator {sep:?}");
            assert_eq!(s.sampling, Sampling::Even);
            assert_eq!(
                s.columns.separator_name(),
                if sep == "\t" { "tab" } else { "semicolon" }
            );
        }
        assert_eq!(s0.columns.separator_name(), "comma");
    }

    /// Times rounded to 1 µs at 3 kHz (steps of 333 or 334 µs, 1.0e-3 of the step): resampled
    /// onto the mean step. The samples were taken at the exact times, so the grid's values depart
    /// from the exact signal by up to |x'|·0.5 µs = 5.4e-5 (measured 3.6e-5; allowed 1e-4).
    #[test]
    fn microsecond_rounding_is_resampled() {
        let fs = 3e3;
        let t = text(3000, fs, ",", |i| format!("{:.6}", i as f64 / fs));
        let (r, s) = read(&t, TimeRange::ALL).unwrap();
        assert_eq!(s.sampling, Sampling::Resampled);
        assert!(
            s.max_step_deviation > 1e-3 && s.max_step_deviation < 2e-3,
            "{s:?}"
        );
        assert_eq!(r.len(), 3000);
        let dt = r.dt;
        // The last time's rounding (≤ 0.5 µs) spread over 2999 steps.
        assert!((dt - 1.0 / fs).abs() < 2e-10, "{dt}");
        let mut worst = 0.0f64;
        for (k, x) in r.x.iter().enumerate() {
            worst = worst.max((x - (TAU * 17.3 * k as f64 * dt).cos()).abs());
            assert!((r.time[k] - k as f64 * dt).abs() < 1e-12);
        }
        println!("µs rounding: worst interpolation error {worst:.3e}");
        assert!(worst < 1e-4, "{worst}");
    }

    /// Unix-epoch times (1.7e9 s + t, printed to 1 µs) at 10 kHz: the steps are exact to the
    /// f64 resolution of 1.7e9 (2.4e-7 s), i.e. within 2.4e-3 of dt, so they are resampled; the
    /// samples are within 2e-4 of the record without the offset (measured 2.0e-5: cos(2π·17.3·t)
    /// moves 1.1e-4 per 1 µs).
    #[test]
    fn epoch_offsets_keep_their_microseconds() {
        let fs = 1e4;
        let t0 = 1.7e9;
        let plain = text(2000, fs, ",", |i| format!("{:.6}", i as f64 / fs));
        let epoch = text(2000, fs, ",", |i| format!("{:.6}", t0 + i as f64 / fs));
        let (a, _) = read(&plain, TimeRange::ALL).unwrap();
        let (b, s) = read(&epoch, TimeRange::ALL).unwrap();
        assert!((s.first_time_s - t0).abs() < 1e-6);
        assert!((b.dt - 1e-4).abs() < 1e-9 * 1e-4 * 1e4, "{}", b.dt);
        assert!(s.max_step_deviation < RESAMPLE_TOLERANCE);
        let worst =
            a.x.iter()
                .zip(&b.x)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max);
        println!(
            "epoch: worst difference {worst:.3e}, deviation {:.3e}",
            s.max_step_deviation
        );
        assert!(worst < 2e-4, "{worst}");
        assert!((b.time[1999] - (t0 + 0.1999)).abs() < 1e-6);
    }

    /// Jitter of ±2 % of the step is resampled; one step 6 % long is refused at its line.
    #[test]
    fn jitter_below_the_threshold_is_resampled_and_above_refused() {
        let fs = 1e3;
        let jitter =
            |i: usize| 0.02 * if i.is_multiple_of(2) { 0.5 } else { -0.5 } * (i % 3) as f64;
        let t = text(1000, fs, ",", |i| {
            format!("{}", (i as f64 + jitter(i)) / fs)
        });
        let (_, s) = read(&t, TimeRange::ALL).unwrap();
        assert_eq!(s.sampling, Sampling::Resampled);
        assert!(
            s.max_step_deviation > 0.01 && s.max_step_deviation <= 0.04,
            "{s:?}"
        );
        let t = text(1000, fs, ",", |i| {
            format!("{}", (i as f64 + if i >= 500 { 0.06 } else { 0.0 }) / fs)
        });
        let e = read(&t, TimeRange::ALL).unwrap_err().to_string();
        assert!(
            e.contains("p.csv")
                && e.contains("line 502")
                && e.contains("`time`")
                && e.contains("1.0599999")
                && e.contains("5e-2"),
            "{e}"
        );
    }

    #[test]
    fn a_time_range_reads_its_rows_only() {
        let t = text(1000, 1e3, ",", |i| format!("{}", 10.0 + i as f64 * 1e-3));
        let (r, s) = read(
            &t,
            TimeRange {
                from_s: Some(10.2),
                to_s: Some(10.5),
            },
        )
        .unwrap();
        assert_eq!(r.len(), 301);
        assert!((r.time[0] - 10.2).abs() < 1e-12 && (r.time[300] - 10.5).abs() < 1e-12);
        assert_eq!(s.lines, [202, 502]);
        let (r, _) = read(
            &t,
            TimeRange {
                from_s: Some(10.9),
                to_s: None,
            },
        )
        .unwrap();
        assert_eq!(r.len(), 100);
        let range = |a, b| TimeRange { from_s: a, to_s: b };
        let e = read(&t, range(Some(10.5), Some(10.2)))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("--to = 10.2") && e.contains("> --from = 10.5"),
            "{e}"
        );
        let e = read(&t, range(Some(f64::NAN), None))
            .unwrap_err()
            .to_string();
        assert!(e.contains("--from = NaN"), "{e}");
        let e = read(&t, range(Some(20.0), None)).unwrap_err().to_string();
        assert!(
            e.contains("0 data rows in the time range 20 s to …") && e.contains("64"),
            "{e}"
        );
        // A bad cell before the range is not read; a bad time is.
        let bad = t.replacen("10.001,", "10.001,abc", 1);
        let bad = bad.replacen("10.001,abc", "10.001,", 1).replacen(
            &format!("10.001,{:e}", (TAU * 17.3 * 1e-3).cos()),
            "10.001,abc",
            1,
        );
        assert!(read(&bad, range(Some(10.2), None)).is_ok());
        let e = read(&bad, TimeRange::ALL).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("`x`"), "{e}");
    }
}
