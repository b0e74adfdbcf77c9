//! Builds the models' shared libraries with cargo, in release mode, and
//! finds them from cargo's JSON messages.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use crate::models::ModelEntry;

/// What one `cargo build` gave.
pub struct Built {
    /// The shared library of each model, in the order asked for.
    pub libraries: Vec<PathBuf>,
    /// The target directory, as cargo reports it.
    pub target_dir: PathBuf,
}

/// Builds the cdylib packages of `models` in one cargo invocation.
pub fn build_libraries(models: &[&ModelEntry]) -> Result<Built, String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("../Cargo.toml");
    let mut command = Command::new(&cargo);
    command.args(["build", "--release", "--lib"]);
    for m in models {
        command.args(["-p", m.package]);
    }
    let mut child = command
        .args([
            "--message-format=json-render-diagnostics",
            "--manifest-path",
        ])
        .arg(&manifest)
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
            if msg["target"]["name"] == m.lib_target {
                if let Some(files) = msg["filenames"].as_array() {
                    if let Some(so) = files
                        .iter()
                        .filter_map(|f| f.as_str())
                        .find(|f| f.ends_with(".so"))
                    {
                        *slot = Some(PathBuf::from(so));
                    }
                }
            }
        }
    }
    let status = child
        .wait()
        .map_err(|e| format!("waiting for cargo: {e}"))?;
    if !status.success() {
        let packages: Vec<&str> = models.iter().map(|m| m.package).collect();
        return Err(format!(
            "`cargo build --release -p {}` failed ({status})",
            packages.join(" -p ")
        ));
    }
    let libraries = models
        .iter()
        .zip(libraries)
        .map(|(m, lib)| {
            lib.ok_or_else(|| {
                format!(
                    "cargo built no shared library for {} (is this Linux?)",
                    m.lib_target
                )
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    // <target>/release/lib….so
    let target_dir = libraries[0]
        .parent()
        .and_then(Path::parent)
        .ok_or("unexpected library path")?
        .to_path_buf();
    Ok(Built {
        libraries,
        target_dir,
    })
}
