//! Embeds the git commit of the checkout into the twin (`recording::GIT_COMMIT`), so that every
//! recording and report names the code that made it.

use std::path::PathBuf;
use std::process::Command;

/// The output of `git ARGS` in this crate's directory, trimmed, when git answers.
fn git(args: &[&str]) -> Option<String> {
    Command::new("git")
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_owned())
        .filter(|s| !s.is_empty())
}

fn main() {
    let commit = git(&["rev-parse", "--short=12", "HEAD"]).unwrap_or_else(|| "unknown".to_owned());
    println!("cargo:rustc-env=TWIN_GIT_COMMIT={commit}");
    // Rebuild when HEAD moves: a checkout changes HEAD, a commit the branch's ref (a loose file
    // in the common git directory, or packed-refs). The directories come from git itself, so a
    // worktree's HEAD and the shared refs are both found.
    let dirs = git(&[
        "rev-parse",
        "--path-format=absolute",
        "--git-dir",
        "--git-common-dir",
    ]);
    if let Some(dirs) = dirs {
        let mut lines = dirs.lines().map(PathBuf::from);
        if let (Some(git_dir), Some(common)) = (lines.next(), lines.next()) {
            let head = git_dir.join("HEAD");
            let mut watch = vec![head.clone(), common.join("packed-refs")];
            if let Ok(text) = std::fs::read_to_string(&head) {
                if let Some(r) = text.trim().strip_prefix("ref: ") {
                    watch.push(common.join(r));
                }
            }
            // Only existing files: a missing one would rerun the script on every build.
            for path in watch.iter().filter(|p| p.exists()) {
                println!("cargo:rerun-if-changed={}", path.display());
            }
        }
    }
    println!("cargo:rerun-if-changed=build.rs");
}
