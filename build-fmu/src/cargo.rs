//! Builds the models' shared libraries with cargo, in release mode, and
//! finds them from cargo's JSON messages.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use crate::workspace::ModelCrate;

/// Builds the cdylib targets of `models` in one cargo invocation, for
/// `target` (a Rust target triple; the host's when None); their libraries,
/// in the order asked for.
pub fn build_libraries(
    manifest: &Path,
    models: &[&ModelCrate],
    target: Option<&str>,
    suffix: &str,
) -> Result<Vec<PathBuf>, String> {
    if models.is_empty() {
        return Ok(Vec::new());
    }
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut command = Command::new(&cargo);
    command.args(["build", "--release", "--lib"]);
    for m in models {
        command.args(["-p", &m.package]);
    }
    if let Some(t) = target {
        command.args(["--target", t]);
    }
    let mut child = command
        .args([
            "--message-format=json-render-diagnostics",
            "--manifest-path",
        ])
        .arg(manifest)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .map_err(|e| format!("cannot run `{cargo} build`: {e}"))?;
    let stdout = child.stdout.take().ok_or("no stdout from cargo")?;
    let mut libraries: Vec<Option<PathBuf>> = vec![None; models.len()];
    for line in BufReader::new(stdout).lines() {
        let line = line.map_err(|e| format!("reading cargo's output: {e}"))?;
        let Ok(msg) = serde_json::from_str::<serde_json::Value>(&line) else {
            continue;
        };
        if msg["reason"] != "compiler-artifact" {
            continue;
        }
        for (m, slot) in models.iter().zip(libraries.iter_mut()) {
            if msg["target"]["name"] == m.lib_target.as_str()
                && msg["package_id"]
                    .as_str()
                    .is_some_and(|id| id.contains(&m.package))
            {
                let files = msg["filenames"].as_array().into_iter().flatten();
                if let Some(lib) = files
                    .filter_map(|f| f.as_str())
                    .find(|f| f.ends_with(suffix))
                {
                    *slot = Some(PathBuf::from(lib));
                }
            }
        }
    }
    let status = child
        .wait()
        .map_err(|e| format!("waiting for cargo: {e}"))?;
    if !status.success() {
        let packages: Vec<&str> = models.iter().map(|m| m.package.as_str()).collect();
        return Err(format!(
            "`cargo build --release -p {}` failed ({status})",
            packages.join(" -p ")
        ));
    }
    models
        .iter()
        .zip(libraries)
        .map(|(m, lib)| {
            lib.ok_or_else(|| {
                format!(
                    "cargo built no {suffix} library for {} (package {})",
                    m.lib_target, m.package
                )
            })
        })
        .collect()
}
