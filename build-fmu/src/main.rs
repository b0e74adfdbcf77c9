//! `cargo run --release -p build-fmu`: packages every model of the workspace
//! (each crate with a `[package.metadata.fmu]` table) as FMUs: builds its
//! shared library in release mode, reads the library's description of
//! itself (its variable table and documentation sections), and writes into
//! `target/fmu/` one FMU per FMI version (`modelDescription.xml`, the
//! binary, `documentation/index.html`, the model's resources): FMI 2.0 as
//! `ID.fmu` (`binaries/linux64/ID.so`), FMI 3.0 as `fmi3/ID.fmu`
//! (`binaries/x86_64-linux/ID.so`; one library exports both versions'
//! entry points); then the systems of `systems/*.toml` as `NAME.ssp`.
//!
//! `--model NAME` packages just that model; `--target TRIPLE` builds for a
//! Rust target (its FMI platform folders and library suffix; the
//! description is read from a build for this machine); `new NAME` writes a
//! model crate to start from; `merge A.fmu B.fmu --out C.fmu` unites the
//! binaries of one model built on different machines.

#![forbid(unsafe_code)]

mod archive;
mod cargo;
mod documentation;
mod fmu;
mod merge;
mod platform;
mod scaffold;
mod ssp;
mod system;
mod workspace;

use std::path::{Path, PathBuf};

use clap::{Args, Parser, Subcommand};
use fmi_export::description::{describe_library, Description};

use fmu::Version;
use platform::Platform;
use workspace::{ModelCrate, Workspace};

/// Command line.
#[derive(Parser, Debug)]
#[command(
    version,
    about = "Packages the models of the workspace as FMUs (FMI 2.0 and FMI 3.0) and writes the systems that connect them",
    args_conflicts_with_subcommands = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    build: BuildArgs,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Writes a model crate to start from, `fmu/<name>/` (a first-order lag
    /// with its test and documentation), that builds and packages as it is.
    New {
        /// The model identifier (a C identifier, e.g. MyModel).
        name: String,
    },
    /// Merges FMUs of one model (same GUID, same model description) built
    /// for different platforms into one FMU with all their binaries.
    Merge {
        /// The first FMU (its documentation is kept).
        a: PathBuf,
        /// The second FMU.
        b: PathBuf,
        /// The merged FMU.
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(Args, Debug)]
struct BuildArgs {
    /// Package only this model (its identifier or package name, e.g. FlexibleBeam).
    #[arg(long)]
    model: Option<String>,
    /// With --model: where to write the FMI 2.0 FMU (default: TARGET_DIR/fmu/ID.fmu; the FMI 3.0 one goes to fmi3/ beside it, with the same file name).
    #[arg(long, requires = "model")]
    out: Option<PathBuf>,
    /// Where to write the FMUs and the systems (default: TARGET_DIR/fmu, or TARGET_DIR/fmu/TRIPLE with --target).
    #[arg(long, conflicts_with = "out")]
    out_dir: Option<PathBuf>,
    /// Also write each generated modelDescription.xml beside its FMU, as ID.xml.
    #[arg(long)]
    write_model_description: bool,
    /// Build for this Rust target triple (e.g. x86_64-pc-windows-gnu): its
    /// FMI 2.0 and FMI 3.0 platform folders and library suffix.
    #[arg(long)]
    target: Option<String>,
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::New { name }) => new_model(&name),
        Some(Command::Merge { a, b, out }) => merge::merge(&a, &b, &out),
        None => build(&cli.build),
    };
    if let Err(e) = result {
        eprintln!("build-fmu: error: {e}");
        std::process::exit(1);
    }
}

/// The workspace build-fmu belongs to.
fn manifest() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../Cargo.toml")
}

fn new_model(name: &str) -> Result<(), String> {
    let workspace = Workspace::load(&manifest())?;
    let dir = scaffold::new_model(&workspace.root, name)?;
    println!("wrote {}", dir.display());
    println!("  cargo test -p {}", scaffold::package_name(name));
    println!("  cargo run --release -p build-fmu -- --model {name}");
    Ok(())
}

/// A model as built and described.
struct Built<'a> {
    model: &'a ModelCrate,
    library: PathBuf,
    description: Description,
}

fn build(args: &BuildArgs) -> Result<(), String> {
    let manifest = manifest();
    let workspace = Workspace::load(&manifest)?;
    let selected: Vec<&ModelCrate> = match &args.model {
        Some(name) => vec![workspace.model(name)?],
        None => workspace.models.iter().collect(),
    };
    let host = platform::host();
    let platform: Platform = match &args.target {
        Some(t) => platform::of_triple(t)?,
        None => host.clone(),
    };
    let cross = platform.fmi3 != host.fmi3;
    // For this machine every model's library is built, whichever are
    // packaged: cargo unifies the dependencies' features (syn's, through the
    // exporter's proc-macro) over the packages of one invocation, so building
    // one model alone and then all of them would relink that model each time.
    // A cross build (its own target folder) builds what it packages.
    let every: Vec<&ModelCrate> = workspace.models.iter().collect();
    let host_libraries = |models: &[&ModelCrate]| -> Result<Vec<PathBuf>, String> {
        let libraries = cargo::build_libraries(&manifest, &every, None, host.suffix)?;
        Ok(every
            .iter()
            .zip(libraries)
            .filter(|(m, _)| models.iter().any(|s| std::ptr::eq(**m, *s)))
            .map(|(_, l)| l)
            .collect())
    };
    let libraries = match &args.target {
        None => host_libraries(&selected)?,
        Some(t) => cargo::build_libraries(&manifest, &selected, Some(t), platform.suffix)?,
    };
    // The description is the same on every platform: read from a library
    // this machine can load.
    let describable = if cross {
        host_libraries(&selected)?
    } else {
        libraries.clone()
    };
    let mut built = Vec::new();
    for ((model, library), describable) in selected.iter().zip(libraries).zip(&describable) {
        let description = describe_library(describable)?;
        if description.info.model_identifier != model.identifier {
            return Err(format!(
                "package {} declares the identifier {} in [package.metadata.fmu], its library {}",
                model.package, model.identifier, description.info.model_identifier
            ));
        }
        built.push(Built {
            model,
            library,
            description,
        });
    }
    let out_dir = match (&args.out_dir, cross) {
        (Some(d), _) => d.clone(),
        (None, false) => workspace.target_dir.join("fmu"),
        (None, true) => workspace.target_dir.join("fmu").join(&platform.triple),
    };
    let mut fmi2_fmus = Vec::new();
    for b in &built {
        let table = b.description.table()?;
        let parts = fmu::Parts {
            table: &table,
            sections: &b.description.documentation,
            library: &b.library,
            platform: &platform,
            resources: b.model.resources.as_deref(),
        };
        let id = &b.model.identifier;
        let out = match &args.out {
            Some(path) => path.clone(),
            None => out_dir.join(format!("{id}.fmu")),
        };
        if platform.fmi2.is_some() {
            fmu::write(&parts, Version::Fmi2, &out)?;
            fmi2_fmus.push((id.clone(), out.clone()));
            if args.write_model_description {
                write_description(&out, model_description::generate(table.info()))?;
            }
        } else {
            println!(
                "FMI 2.0 names no platform for {}: {id} is packaged as FMI 3.0 only",
                platform.triple
            );
        }
        // The FMI 3.0 FMU: the same file name in `fmi3/` beside it.
        let out3 = out
            .parent()
            .unwrap_or(Path::new("."))
            .join("fmi3")
            .join(out.file_name().unwrap_or_default());
        fmu::write(&parts, Version::Fmi3, &out3)?;
        if args.write_model_description {
            write_description(&out3, model_description::v3::generate(&table))?;
        }
    }
    if args.model.is_none() && !cross {
        let infos: Vec<&fmi_core::ModelInfo> = built.iter().map(|b| &b.description.info).collect();
        for file in system::read_all(&workspace.root.join("systems"))? {
            write_system(&file, &infos, &fmi2_fmus, &out_dir)?;
        }
    }
    Ok(())
}

fn write_description(
    fmu: &Path,
    xml: Result<String, model_description::Error>,
) -> Result<(), String> {
    let xml = xml.map_err(|e| e.to_string())?;
    let md = fmu.with_extension("xml");
    std::fs::write(&md, xml).map_err(|e| format!("writing {}: {e}", md.display()))?;
    println!("wrote {}", md.display());
    Ok(())
}

/// Writes `NAME.ssp`: the system description and the FMI 2.0 FMUs it uses.
fn write_system(
    file: &system::SystemFile,
    infos: &[&fmi_core::ModelInfo],
    fmus: &[(String, PathBuf)],
    out_dir: &Path,
) -> Result<(), String> {
    let what = |e: String| format!("system {}: {e}", file.name);
    let system = system::resolve(file, infos).map_err(what)?;
    let ssd = ssp::system_description(&system).map_err(what)?;
    let mut entries: Vec<(String, Vec<u8>)> =
        vec![("SystemStructure.ssd".into(), ssd.into_bytes())];
    let mut models: Vec<&str> = system
        .components
        .iter()
        .map(|c| c.info.model_identifier.as_str())
        .collect();
    models.dedup();
    for id in models {
        let (_, path) = fmus
            .iter()
            .find(|(m, _)| m == id)
            .ok_or_else(|| what(format!("no FMI 2.0 FMU of {id} was built")))?;
        let bytes = std::fs::read(path).map_err(|e| format!("reading {}: {e}", path.display()))?;
        entries.push((format!("resources/{id}.fmu"), bytes));
    }
    let out = out_dir.join(format!("{}.ssp", file.name));
    let borrowed: Vec<(String, &[u8])> = entries.iter().map(|(n, b)| (n.clone(), &b[..])).collect();
    archive::write_zip(&out, &borrowed)?;
    println!("wrote {}", out.display());
    for (name, bytes) in &entries {
        println!("  {name} ({} bytes)", bytes.len());
    }
    Ok(())
}
