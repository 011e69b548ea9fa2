//! The measured figures of the checks and `docs/validation.md`, their one record.
//!
//! A check calls [`figure`] with what it measured. Normally the figure must equal, as formatted,
//! the one `docs/validation.md` documents under its key: a test fails when the document is stale.
//! With `TWIN_WRITE_VALIDATION=1` the figure is written to `target/validation/KEY.tsv` instead,
//! and `cargo run --release -p rig-tests --bin write-validation` writes the document (and the
//! README's headline figures) from those files:
//!
//! ```text
//! TWIN_WRITE_VALIDATION=1 cargo test --release --workspace
//! cargo run --release -p rig-tests --bin write-validation
//! ```

use std::path::{Path, PathBuf};

/// The workspace's root: the first folder above the calling crate's that holds
/// `ARCHITECTURE.md` (this file is also included, by path, into the tests of `geometry` and
/// `twin-signal`, which cannot depend on this crate).
pub fn root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest
        .ancestors()
        .find(|dir| dir.join("ARCHITECTURE.md").is_file())
        .unwrap_or(manifest)
        .to_path_buf()
}

/// Where the measured figures are written.
pub fn figures_dir() -> PathBuf {
    root().join("target").join("validation")
}

/// The figures the README repeats, in its order.
pub const HEADLINE: [&str; 6] = [
    "crosscheck.frequency.reference",
    "crosscheck.frequency.multibody",
    "crosscheck.unbalance.multibody",
    "crosscheck.multibody_vs_reference.x",
    "crosscheck.energy.reference",
    "drive.stick_slip.period.multibody",
];

/// One row of the document: key, what was checked, the figure, the file of the test.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub key: String,
    pub what: String,
    pub value: String,
    pub test: String,
}

impl Row {
    /// The row as a line of the document's table.
    pub fn line(&self) -> String {
        format!(
            "| `{}` | {} | {} | `{}` |",
            self.key, self.what, self.value, self.test
        )
    }

    /// A row from a line of the table (`None` for other lines).
    pub fn parse(line: &str) -> Option<Row> {
        let cells: Vec<&str> = line.split(" | ").collect();
        let key = cells.first()?.strip_prefix("| `")?.strip_suffix('`')?;
        if cells.len() != 4 {
            return None;
        }
        Some(Row {
            key: key.to_owned(),
            what: cells[1].to_owned(),
            value: cells[2].to_owned(),
            test: cells[3].strip_prefix('`')?.strip_suffix("` |")?.to_owned(),
        })
    }
}

/// The rows of `docs/validation.md`.
pub fn documented() -> Vec<Row> {
    let text = std::fs::read_to_string(root().join("docs/validation.md")).unwrap_or_default();
    text.lines().filter_map(Row::parse).collect()
}

/// Records the measured `value` (as the check formats it) of the check `key`: `what` says what
/// was measured against what. Fails if `docs/validation.md` documents another figure (or none),
/// unless `TWIN_WRITE_VALIDATION` is set, when it writes the figure for `write-validation`.
#[track_caller]
pub fn figure(key: &str, what: &str, value: String) {
    let test = std::panic::Location::caller().file().to_owned();
    let row = Row {
        key: key.to_owned(),
        what: what.to_owned(),
        value,
        test,
    };
    if std::env::var_os("TWIN_WRITE_VALIDATION").is_some() {
        let dir = figures_dir();
        std::fs::create_dir_all(&dir).expect("target/validation is writable");
        std::fs::write(dir.join(format!("{key}.tsv")), row.line()).expect("figure written");
        return;
    }
    let documented = documented();
    match documented.iter().find(|r| r.key == key) {
        Some(d) if d.value == row.value && d.what == row.what => {}
        Some(d) => panic!(
            "docs/validation.md is stale: `{key}` measured {} (documented {}); regenerate it: \
             TWIN_WRITE_VALIDATION=1 cargo test --release --workspace, then \
             cargo run --release -p rig-tests --bin write-validation",
            row.value, d.value
        ),
        None => panic!(
            "docs/validation.md has no figure `{key}` (measured {}); regenerate it: \
             TWIN_WRITE_VALIDATION=1 cargo test --release --workspace, then \
             cargo run --release -p rig-tests --bin write-validation",
            row.value
        ),
    }
}

/// The document for the rows.
pub fn render_document(rows: &[Row]) -> String {
    let mut out = String::from(
        "# What is checked\n\n\
         Written by `cargo run --release -p rig-tests --bin write-validation` from the figures the \
         tests measured in `TWIN_WRITE_VALIDATION=1 cargo test --release --workspace`; every test \
         that reports a figure fails when it differs from the one here. The closed forms the \
         checks compare with are in [physics.md](physics.md); the benchmarks are in \
         [performance.md](performance.md).\n\n\
         | key | check | measured | test |\n|---|---|---|---|\n",
    );
    for r in rows {
        out.push_str(&r.line());
        out.push('\n');
    }
    out
}

/// The README's block of headline figures for the documented rows.
pub fn render_headline(rows: &[Row]) -> String {
    let mut out = String::from("<!-- headline -->\n");
    for key in HEADLINE {
        if let Some(r) = rows.iter().find(|r| r.key == key) {
            out.push_str(&format!("- {}: {}\n", r.what, r.value));
        }
    }
    out.push_str("<!-- /headline -->");
    out
}
