//! Zip archives (FMUs and SSPs) with fixed timestamps, so that equal inputs
//! give equal bytes.

use std::io::Write;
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
