//! The models of the workspace: every package whose `Cargo.toml` has a
//! `[package.metadata.fmu]` table, found with `cargo metadata`, with what
//! that table says (the model identifier, the resources folder).
//!
//! ```toml
//! [package.metadata.fmu]
//! identifier = "Dahlquist"   # the model identifier (checked against the library's)
//! resources = "resources"    # optional: a folder shipped as the FMU's resources/
//! ```

use std::path::{Path, PathBuf};
use std::process::Command;

/// A model crate of the workspace.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelCrate {
    /// The cargo package.
    pub package: String,
    /// The model identifier its metadata gives.
    pub identifier: String,
    /// The name of its `cdylib` target (the library is `lib<name>.so`).
    pub lib_target: String,
    /// The folder of its `Cargo.toml`.
    pub dir: PathBuf,
    /// The folder shipped as the FMU's `resources/`, when it has one.
    pub resources: Option<PathBuf>,
}

/// The workspace: where it is, where cargo builds, its models.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// The workspace root (systems are in `systems/` under it).
    pub root: PathBuf,
    /// cargo's target directory.
    pub target_dir: PathBuf,
    /// The model crates, in the order cargo lists them.
    pub models: Vec<ModelCrate>,
}

impl Workspace {
    /// The workspace of `manifest`, from `cargo metadata`.
    pub fn load(manifest: &Path) -> Result<Workspace, String> {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let output = Command::new(&cargo)
            .args([
                "metadata",
                "--no-deps",
                "--format-version",
                "1",
                "--manifest-path",
            ])
            .arg(manifest)
            .output()
            .map_err(|e| format!("cannot run `{cargo} metadata`: {e}"))?;
        if !output.status.success() {
            return Err(format!(
                "`cargo metadata` failed: {}",
                String::from_utf8_lossy(&output.stderr)
            ));
        }
        let json: serde_json::Value = serde_json::from_slice(&output.stdout)
            .map_err(|e| format!("reading `cargo metadata`: {e}"))?;
        Self::from_metadata(&json)
    }

    /// The workspace that `cargo metadata` printed as `json`.
    pub fn from_metadata(json: &serde_json::Value) -> Result<Workspace, String> {
        let path = |key: &str| {
            json[key]
                .as_str()
                .map(PathBuf::from)
                .ok_or_else(|| format!("`cargo metadata` gave no {key}"))
        };
        let mut models = Vec::new();
        for package in json["packages"].as_array().into_iter().flatten() {
            let name = package["name"].as_str().unwrap_or_default();
            let Some(fmu) = package["metadata"].get("fmu") else {
                continue;
            };
            models.push(model_crate(name, package, fmu)?);
        }
        for (i, m) in models.iter().enumerate() {
            if let Some(other) = models[..i].iter().find(|o| o.identifier == m.identifier) {
                return Err(format!(
                    "packages {} and {} both declare the model identifier {}",
                    other.package, m.package, m.identifier
                ));
            }
        }
        Ok(Workspace {
            root: path("workspace_root")?,
            target_dir: path("target_directory")?,
            models,
        })
    }

    /// The model named `name` (its identifier or its package).
    pub fn model(&self, name: &str) -> Result<&ModelCrate, String> {
        self.models
            .iter()
            .find(|m| m.identifier == name || m.package == name)
            .ok_or_else(|| {
                let known: Vec<&str> = self.models.iter().map(|m| m.identifier.as_str()).collect();
                format!(
                    "no model {name} in the workspace (known: {}); a model is a crate with [package.metadata.fmu] (`build-fmu new {name}` writes one)",
                    known.join(", ")
                )
            })
    }
}

fn model_crate(
    name: &str,
    package: &serde_json::Value,
    fmu: &serde_json::Value,
) -> Result<ModelCrate, String> {
    let what = |e: &str| format!("package {name}, [package.metadata.fmu]: {e}");
    let table = fmu.as_object().ok_or_else(|| what("not a table"))?;
    for key in table.keys() {
        if !matches!(key.as_str(), "identifier" | "resources") {
            return Err(what(&format!(
                "unknown key {key} (known: identifier, resources)"
            )));
        }
    }
    let identifier = table
        .get("identifier")
        .and_then(|v| v.as_str())
        .ok_or_else(|| what("no identifier = \"...\" (the model identifier)"))?;
    if !is_identifier(identifier) {
        return Err(what(&format!(
            "identifier {identifier:?} is not a C identifier (it names the library's file and the FMI functions' prefix)"
        )));
    }
    let manifest = package["manifest_path"]
        .as_str()
        .ok_or_else(|| what("no manifest path"))?;
    let dir = Path::new(manifest)
        .parent()
        .ok_or_else(|| what("no folder"))?
        .to_path_buf();
    let lib_target = package["targets"]
        .as_array()
        .into_iter()
        .flatten()
        .find(|t| {
            t["crate_types"]
                .as_array()
                .is_some_and(|k| k.iter().any(|k| k == "cdylib"))
        })
        .and_then(|t| t["name"].as_str())
        .ok_or_else(|| {
            what("the package has no cdylib target ([lib] crate-type = [\"cdylib\", ...])")
        })?
        .to_owned();
    let resources = match table.get("resources") {
        None => Some(dir.join("resources")).filter(|d| d.is_dir()),
        Some(v) => {
            let rel = v.as_str().ok_or_else(|| what("resources is not a path"))?;
            let d = dir.join(rel);
            if !d.is_dir() {
                return Err(what(&format!(
                    "resources = {rel:?}: {} is no folder",
                    d.display()
                )));
            }
            Some(d)
        }
    };
    Ok(ModelCrate {
        package: name.to_owned(),
        identifier: identifier.to_owned(),
        lib_target,
        dir,
        resources,
    })
}

/// Whether `s` is a C identifier (FMI's modelIdentifier).
pub fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

#[cfg(test)]
mod tests {
    use super::*;

    fn metadata(fmu: serde_json::Value, crate_types: &[&str]) -> serde_json::Value {
        serde_json::json!({
            "workspace_root": "/w",
            "target_directory": "/w/target",
            "packages": [
                {"name": "plain", "manifest_path": "/w/plain/Cargo.toml", "metadata": null, "targets": []},
                {"name": "m", "manifest_path": "/w/fmu/m/Cargo.toml", "metadata": {"fmu": fmu},
                 "targets": [{"name": "m", "crate_types": crate_types}]},
            ]
        })
    }

    #[test]
    fn a_crate_with_the_table_is_a_model() {
        let w = Workspace::from_metadata(&metadata(
            serde_json::json!({"identifier": "M"}),
            &["cdylib", "rlib"],
        ))
        .unwrap();
        assert_eq!(w.models.len(), 1, "the plain package is not a model");
        let m = w.model("M").unwrap();
        assert_eq!((m.package.as_str(), m.lib_target.as_str()), ("m", "m"));
        assert_eq!(m.dir, Path::new("/w/fmu/m"));
        assert_eq!(m.resources, None);
        assert_eq!(w.model("m").unwrap().identifier, "M", "by package name too");
        let e = w.model("Other").unwrap_err();
        assert!(
            e.contains("known: M") && e.contains("build-fmu new Other"),
            "{e}"
        );
    }

    #[test]
    fn a_bad_table_is_refused_naming_the_package_and_what_is_wrong() {
        for (fmu, types, why) in [
            (serde_json::json!({}), vec!["cdylib"], "no identifier"),
            (
                serde_json::json!({"identifier": "1x"}),
                vec!["cdylib"],
                "not a C identifier",
            ),
            (
                serde_json::json!({"identifier": "M", "resource": "r"}),
                vec!["cdylib"],
                "unknown key resource",
            ),
            (
                serde_json::json!({"identifier": "M"}),
                vec!["rlib"],
                "no cdylib target",
            ),
            (
                serde_json::json!({"identifier": "M", "resources": "missing"}),
                vec!["cdylib"],
                "is no folder",
            ),
        ] {
            let e = Workspace::from_metadata(&metadata(fmu, &types)).unwrap_err();
            assert!(e.contains("package m") && e.contains(why), "{e}");
        }
    }

    #[test]
    fn identifiers_are_c_identifiers() {
        for ok in ["Dahlquist", "_x", "A1_b"] {
            assert!(is_identifier(ok), "{ok}");
        }
        for bad in ["", "1a", "a-b", "a b", "ä"] {
            assert!(!is_identifier(bad), "{bad}");
        }
    }
}
