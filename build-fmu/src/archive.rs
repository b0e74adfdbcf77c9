//! Zip archives (FMUs and SSPs) with fixed timestamps, so that equal inputs
//! give equal bytes; reading them back (to merge FMUs); the files of a
//! folder (a model's resources).

use std::io::{Read, Write};
use std::path::Path;

/// Writes `entries` (name, bytes) into a new zip at `path`, deflated, dated
/// 1980-01-01, creating the directory when missing.
pub fn write_zip(path: &Path, entries: &[(String, &[u8])]) -> Result<(), String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("creating {}: {e}", dir.display()))?;
    }
    let file =
        std::fs::File::create(path).map_err(|e| format!("creating {}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip::DateTime::default())
        .unix_permissions(0o644);
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options)
            .and_then(|_| zip.write_all(bytes).map_err(Into::into))
            .map_err(|e| format!("zipping {name} into {}: {e}", path.display()))?;
    }
    zip.finish()
        .map_err(|e| format!("finishing {}: {e}", path.display()))?;
    Ok(())
}

/// Every file of the zip at `path`: (name, bytes), in the archive's order.
pub fn read_zip(path: &Path) -> Result<Vec<(String, Vec<u8>)>, String> {
    let shown = path.display();
    let file = std::fs::File::open(path).map_err(|e| format!("opening {shown}: {e}"))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("{shown} is not a zip: {e}"))?;
    let mut entries = Vec::with_capacity(zip.len());
    for i in 0..zip.len() {
        let mut entry = zip
            .by_index(i)
            .map_err(|e| format!("reading {shown}: {e}"))?;
        if entry.is_dir() {
            continue;
        }
        let name = entry
            .name()
            .map_err(|e| format!("a name in {shown}: {e}"))?
            .into_owned();
        let mut bytes = Vec::with_capacity(entry.size() as usize);
        entry
            .read_to_end(&mut bytes)
            .map_err(|e| format!("reading {name} in {shown}: {e}"))?;
        entries.push((name, bytes));
    }
    Ok(entries)
}

/// Every file under `dir`, with its path relative to `dir` ('/'-separated),
/// sorted by path.
pub fn files_under(dir: &Path) -> Result<Vec<(String, Vec<u8>)>, String> {
    let mut out = Vec::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(d) = pending.pop() {
        let listing = std::fs::read_dir(&d).map_err(|e| format!("listing {}: {e}", d.display()))?;
        for entry in listing {
            let path = entry
                .map_err(|e| format!("listing {}: {e}", d.display()))?
                .path();
            if path.is_dir() {
                pending.push(path);
                continue;
            }
            let rel = path
                .strip_prefix(dir)
                .map_err(|e| e.to_string())?
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect::<Vec<_>>()
                .join("/");
            let bytes =
                std::fs::read(&path).map_err(|e| format!("reading {}: {e}", path.display()))?;
            out.push((rel, bytes));
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(out)
}
