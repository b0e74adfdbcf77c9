//! One FMU: the model description generated from the model's table, the
//! library in its platform folder, `documentation/index.html`, and the
//! model's resources.

use std::path::Path;

use fmi_core::ModelTable;

use crate::archive;
use crate::documentation;
use crate::platform::Platform;

/// The FMI versions an FMU is written for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Version {
    /// FMI 2.0.
    Fmi2,
    /// FMI 3.0.
    Fmi3,
}

/// What goes into a model's FMUs besides its table.
pub struct Parts<'a> {
    /// The model's table (from its library's description).
    pub table: &'a ModelTable,
    /// The model's own documentation sections.
    pub sections: &'a str,
    /// The shared library.
    pub library: &'a Path,
    /// The platform it was built for.
    pub platform: &'a Platform,
    /// The folder shipped as `resources/`, if any.
    pub resources: Option<&'a Path>,
}

/// The files of the FMU of `version`: (name in the archive, bytes).
pub fn entries(parts: &Parts<'_>, version: Version) -> Result<Vec<(String, Vec<u8>)>, String> {
    let info = parts.table.info();
    let library = parts.library;
    let binary =
        std::fs::read(library).map_err(|e| format!("reading {}: {e}", library.display()))?;
    let (xml, folder) = match version {
        Version::Fmi2 => (
            model_description::generate(info),
            parts.platform.fmi2.ok_or_else(|| {
                format!(
                    "FMI 2.0 names no platform for {} (only the FMI 3.0 FMU can be built for it)",
                    parts.platform.triple
                )
            })?,
        ),
        Version::Fmi3 => (
            model_description::v3::generate(parts.table),
            parts.platform.fmi3.as_str(),
        ),
    };
    let xml = xml.map_err(|e| e.to_string())?;
    let html = documentation::page(parts.table, parts.sections)?;
    let mut entries = vec![
        ("modelDescription.xml".to_string(), xml.into_bytes()),
        (
            format!(
                "binaries/{folder}/{}{}",
                info.model_identifier, parts.platform.suffix
            ),
            binary,
        ),
        ("documentation/index.html".to_string(), html.into_bytes()),
    ];
    if let Some(dir) = parts.resources {
        for (name, bytes) in archive::files_under(dir)? {
            entries.push((format!("resources/{name}"), bytes));
        }
    }
    Ok(entries)
}

/// Writes the FMU of `version` to `out`; prints what it holds.
pub fn write(parts: &Parts<'_>, version: Version, out: &Path) -> Result<(), String> {
    let entries = entries(parts, version)?;
    let borrowed: Vec<(String, &[u8])> = entries.iter().map(|(n, b)| (n.clone(), &b[..])).collect();
    archive::write_zip(out, &borrowed)?;
    println!("wrote {}", out.display());
    for (name, bytes) in &entries {
        println!("  {name} ({} bytes)", bytes.len());
    }
    println!("  GUID {}", parts.table.guid());
    Ok(())
}
