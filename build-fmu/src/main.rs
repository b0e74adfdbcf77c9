//! `cargo run --release -p build-fmu [-- --out PATH]`: builds the FlexibleBeam
//! library in release mode and writes `target/fmu/FlexibleBeam.fmu` with
//! `modelDescription.xml`, `binaries/linux64/FlexibleBeam.so` and
//! `documentation/index.html`, all generated from the model's variable table.

#![forbid(unsafe_code)]

mod documentation;

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use clap::Parser;

/// Command line.
#[derive(Parser, Debug)]
#[command(version, about = "Builds FlexibleBeam.fmu (FMI 2.0 Co-Simulation)")]
struct Args {
    /// Where to write the FMU (default: TARGET_DIR/fmu/FlexibleBeam.fmu)
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also write the generated modelDescription.xml beside the FMU.
    #[arg(long)]
    write_model_description: bool,
}

/// The package and library target that make the FMU binary.
const PACKAGE: &str = "flexible-beam-fmu";
const LIB_TARGET: &str = "flexible_beam";

fn main() {
    if let Err(e) = run(Args::parse()) {
        eprintln!("build-fmu: error: {e}");
        std::process::exit(1);
    }
}

/// Builds the library in release mode; returns the path of the shared object
/// and the target directory, both as cargo reports them.
fn build_library() -> Result<(PathBuf, PathBuf), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("../Cargo.toml");
    let mut child = Command::new(&cargo)
        .args([
            "build",
            "--release",
            "--lib",
            "-p",
            PACKAGE,
            "--message-format=json-render-diagnostics",
            "--manifest-path",
        ])
        .arg(&manifest)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .map_err(|e| format!("cannot run `{cargo} build`: {e}"))?;
    let stdout = child.stdout.take().ok_or("no stdout from cargo")?;
    let mut library = None;
    for line in BufReader::new(stdout).lines() {
        let line = line.map_err(|e| format!("reading cargo's output: {e}"))?;
        let Ok(msg) = serde_json::from_str::<serde_json::Value>(&line) else {
            continue;
        };
        if msg["reason"] == "compiler-artifact" && msg["target"]["name"] == LIB_TARGET {
            if let Some(files) = msg["filenames"].as_array() {
                library = files
                    .iter()
                    .filter_map(|f| f.as_str())
                    .find(|f| f.ends_with(".so"))
                    .map(PathBuf::from)
                    .or(library);
            }
        }
    }
    let status = child
        .wait()
        .map_err(|e| format!("waiting for cargo: {e}"))?;
    if !status.success() {
        return Err(format!(
            "`cargo build --release -p {PACKAGE}` failed ({status})"
        ));
    }
    let library = library.ok_or_else(|| {
        format!("cargo built no shared library for {LIB_TARGET} (is this Linux?)")
    })?;
    // <target>/release/lib….so
    let target_dir = library
        .parent()
        .and_then(Path::parent)
        .ok_or("unexpected library path")?
        .to_path_buf();
    Ok((library, target_dir))
}

fn run(args: Args) -> Result<(), String> {
    let table = flexible_beam::variables::table();
    let info = table.info();
    let (library, target_dir) = build_library()?;
    let binary =
        std::fs::read(&library).map_err(|e| format!("reading {}: {e}", library.display()))?;
    let xml = model_description::generate(info).map_err(|e| e.to_string())?;
    let html = documentation::index_html(info)?;

    let out = args.out.unwrap_or_else(|| {
        target_dir
            .join("fmu")
            .join(format!("{}.fmu", info.model_identifier))
    });
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("creating {}: {e}", dir.display()))?;
    }
    let entries = [
        ("modelDescription.xml".to_string(), xml.as_bytes()),
        (
            format!("binaries/linux64/{}.so", info.model_identifier),
            &binary[..],
        ),
        ("documentation/index.html".to_string(), html.as_bytes()),
    ];
    write_zip(&out, &entries)?;
    println!("wrote {}", out.display());
    for (name, bytes) in &entries {
        println!("  {name} ({} bytes)", bytes.len());
    }
    println!("  GUID {}", table.guid());
    if args.write_model_description {
        let md = out.with_file_name("modelDescription.xml");
        std::fs::write(&md, &xml).map_err(|e| format!("writing {}: {e}", md.display()))?;
        println!("wrote {}", md.display());
    }
    Ok(())
}

/// A zip with fixed timestamps (1980-01-01), so equal inputs give equal bytes.
fn write_zip(path: &Path, entries: &[(String, &[u8])]) -> Result<(), String> {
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
