//! `cargo run --release -p build-fmu`: builds the shared library of every
//! model of the workspace in release mode and writes, into `target/fmu/`,
//! one FMU per model and FMI version (`modelDescription.xml`, the binary,
//! `documentation/index.html`, all generated from the model's variable
//! table): FMI 2.0 as `ID.fmu` (binary `binaries/linux64/ID.so`), FMI 3.0 as
//! `fmi3/ID.fmu` (`binaries/x86_64-linux/ID.so`; the same library exports
//! both versions' entry points), and the system archive that connects the
//! FMI 2.0 FMUs (`BeamSystem.ssp`). `--model NAME` builds just that model's FMUs.

#![forbid(unsafe_code)]

mod archive;
mod cargo;
mod documentation;
mod models;
mod ssp;
mod system;

use std::path::{Path, PathBuf};

use clap::Parser;

use models::{ModelEntry, MODELS};

/// Command line.
#[derive(Parser, Debug)]
#[command(
    version,
    about = "Builds the FMUs of the workspace (FMI 2.0 and FMI 3.0) and the system that connects them"
)]
struct Args {
    /// Build only this FMU (its model identifier, e.g. FlexibleBeam).
    #[arg(long)]
    model: Option<String>,
    /// With --model: where to write the FMI 2.0 FMU (default: TARGET_DIR/fmu/ID.fmu; the FMI 3.0 one goes to fmi3/ beside it, with the same file name).
    #[arg(long, requires = "model")]
    out: Option<PathBuf>,
    /// Where to write the FMUs and the system (default: TARGET_DIR/fmu).
    #[arg(long, conflicts_with = "out")]
    out_dir: Option<PathBuf>,
    /// Also write each generated modelDescription.xml beside its FMU, as ID.xml.
    #[arg(long)]
    write_model_description: bool,
}

fn main() {
    if let Err(e) = run(Args::parse()) {
        eprintln!("build-fmu: error: {e}");
        std::process::exit(1);
    }
}

fn run(args: Args) -> Result<(), String> {
    let selected: Vec<&ModelEntry> = match &args.model {
        Some(name) => vec![MODELS
            .iter()
            .find(|m| m.identifier == name)
            .ok_or_else(|| {
                let known: Vec<&str> = MODELS.iter().map(|m| m.identifier).collect();
                format!("no model {name} (known: {})", known.join(", "))
            })?],
        None => MODELS.iter().collect(),
    };
    let built = cargo::build_libraries(&selected)?;
    let out_dir = args
        .out_dir
        .clone()
        .unwrap_or_else(|| built.target_dir.join("fmu"));
    let mut fmus = Vec::new();
    for (model, library) in selected.iter().zip(&built.libraries) {
        let out = match &args.out {
            Some(path) => path.clone(),
            None => out_dir.join(format!("{}.fmu", model.identifier)),
        };
        write_fmu(
            model,
            library,
            &out,
            Version::Fmi2,
            args.write_model_description,
        )?;
        // The FMI 3.0 FMU: the same file name in `fmi3/` beside it.
        let out3 = out
            .parent()
            .unwrap_or(Path::new("."))
            .join("fmi3")
            .join(out.file_name().unwrap_or_default());
        write_fmu(
            model,
            library,
            &out3,
            Version::Fmi3,
            args.write_model_description,
        )?;
        fmus.push(out);
    }
    if args.model.is_none() {
        write_system(&out_dir, &fmus)?;
    }
    Ok(())
}

/// Writes `BeamSystem.ssp`: the system description and the FMUs it uses.
fn write_system(out_dir: &Path, fmus: &[PathBuf]) -> Result<(), String> {
    let [beam, controller] = [&MODELS[0], &MODELS[1]].map(|m| (m.table)());
    let system = system::beam_system(beam.info(), controller.info())?;
    let ssd = ssp::system_description(&system)?;
    let mut entries: Vec<(String, Vec<u8>)> =
        vec![("SystemStructure.ssd".into(), ssd.into_bytes())];
    for (model, fmu) in MODELS.iter().zip(fmus) {
        let bytes = std::fs::read(fmu).map_err(|e| format!("reading {}: {e}", fmu.display()))?;
        entries.push((format!("resources/{}.fmu", model.identifier), bytes));
    }
    let out = out_dir.join(format!("{}.ssp", system::NAME));
    let borrowed: Vec<(String, &[u8])> = entries.iter().map(|(n, b)| (n.clone(), &b[..])).collect();
    archive::write_zip(&out, &borrowed)?;
    println!("wrote {}", out.display());
    for (name, bytes) in &entries {
        println!("  {name} ({} bytes)", bytes.len());
    }
    Ok(())
}

/// The FMI versions an FMU is written for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Version {
    Fmi2,
    Fmi3,
}

/// Writes one FMU: the model description, the binary and the documentation.
fn write_fmu(
    model: &ModelEntry,
    library: &Path,
    out: &Path,
    version: Version,
    write_model_description: bool,
) -> Result<(), String> {
    let table = (model.table)();
    let info = table.info();
    let binary =
        std::fs::read(library).map_err(|e| format!("reading {}: {e}", library.display()))?;
    let (xml, platform) = match version {
        Version::Fmi2 => (model_description::generate(info), "linux64"),
        Version::Fmi3 => (model_description::v3::generate(&table), "x86_64-linux"),
    };
    let xml = xml.map_err(|e| e.to_string())?;
    let html = (model.documentation)(&table)?;
    let entries = [
        ("modelDescription.xml".to_string(), xml.as_bytes()),
        (
            format!("binaries/{platform}/{}.so", info.model_identifier),
            &binary[..],
        ),
        ("documentation/index.html".to_string(), html.as_bytes()),
    ];
    archive::write_zip(out, &entries)?;
    println!("wrote {}", out.display());
    for (name, bytes) in &entries {
        println!("  {name} ({} bytes)", bytes.len());
    }
    println!("  GUID {}", table.guid());
    if write_model_description {
        let md = out.with_file_name(format!("{}.xml", info.model_identifier));
        std::fs::write(&md, &xml).map_err(|e| format!("writing {}: {e}", md.display()))?;
        println!("wrote {}", md.display());
    }
    Ok(())
}
