//! The Reference-FMUs written with fmi-export against their C originals,
//! through the same C-ABI loops, measured in the same run: per call, the
//! Co-Simulation step (fmi2DoStep at the default experiment's step, the
//! internal Euler steps and events included), the read of the outputs
//! (fmi2GetReal), and Model Exchange's right-hand side (fmi2SetTime,
//! fmi2SetContinuousStates, fmi2GetDerivatives, and fmi2GetEventIndicators
//! for a model with events); Feedthrough's set and get of an input and its
//! output. Prints the ratio ours / C (the goal: ≤ 1.2), each cost the least
//! of three rounds measured in turn.
//!
//! The originals are not part of the repository: build them from source
//! (modelica/Reference-FMUs, `cmake -DFMI_VERSION=2`, see
//! tests/python/reference_fmus/manifest.json) and point REFERENCE_FMUS at
//! the folder of their FMI 2.0 `.fmu` files:
//!
//! ```text
//! REFERENCE_FMUS=/path/to/build2/fmus cargo bench -p fmu-tests --bench reference
//! ```

#[path = "../../beam/benches/timer.rs"]
mod timer;

use std::ffi::c_int;
use std::io::Read;
use std::path::{Path, PathBuf};

use fmu_tests::{Instance, Library, Model, CO_SIMULATION, MODEL_EXCHANGE, OK};

/// A model as each FMU numbers it.
struct Fmu {
    lib: Library,
    guid: String,
    variables: Vec<(String, u32)>,
}

impl Fmu {
    fn vr(&self, name: &str) -> u32 {
        self.variables
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("no {name}"))
            .1
    }

    fn instance(&self, kind: c_int) -> (Instance<'_>, Box<fmu_tests::LogStore>) {
        let (i, log) = self
            .lib
            .instantiate_full(Some("bench"), kind, Some(&self.guid), false);
        let i = i.unwrap_or_else(|| panic!("instantiation refused: {:?}", log.records()));
        (i, log)
    }
}

/// Ours: the release library beside the bench, its table.
fn ours(model: &Model) -> Fmu {
    let lib = Library::load_model(model);
    let info = lib.table.info();
    let variables = info
        .variables
        .iter()
        .map(|v| (v.name.clone(), v.value_reference))
        .collect();
    Fmu {
        guid: lib.table.guid().to_owned(),
        variables,
        lib,
    }
}

/// The original: its library unpacked from its FMU into `dir`, its GUID and
/// value references from its model description.
fn original(folder: &Path, model: &Model, identifier: &str, dir: &Path) -> Fmu {
    let fmu = folder.join(format!("{identifier}.fmu"));
    let mut zip = zip::ZipArchive::new(
        std::fs::File::open(&fmu).unwrap_or_else(|e| panic!("{}: {e}", fmu.display())),
    )
    .expect("an FMU is a zip");
    let mut read = |name: &str| {
        let mut bytes = Vec::new();
        zip.by_name(name)
            .unwrap_or_else(|e| panic!("{name} in {}: {e}", fmu.display()))
            .read_to_end(&mut bytes)
            .unwrap();
        bytes
    };
    let xml = String::from_utf8(read("modelDescription.xml")).unwrap();
    let so = dir.join(format!("{identifier}.so"));
    std::fs::write(&so, read(&format!("binaries/linux64/{identifier}.so"))).unwrap();
    Fmu {
        lib: Library::load_path(&so, (model.table)()),
        guid: attribute(&xml, "guid").expect("a GUID").to_owned(),
        variables: xml
            .split("<ScalarVariable")
            .skip(1)
            .filter_map(|tag| {
                let name = attribute(tag, "name")?;
                let vr = attribute(tag, "valueReference")?.parse().ok()?;
                Some((name.to_owned(), vr))
            })
            .collect(),
    }
}

/// The value of the first attribute `key` in `text`.
fn attribute<'a>(text: &'a str, key: &str) -> Option<&'a str> {
    let pattern = format!(" {key}=\"");
    let start = text.find(&pattern)? + pattern.len();
    let end = start + text[start..].find('"')?;
    Some(&text[start..end])
}

fn ns(seconds: f64) -> f64 {
    seconds * 1e9
}

/// One line of the table: which call, its cost in C and in Rust (s).
struct Row {
    model: &'static str,
    call: &'static str,
    c: f64,
    rust: f64,
}

fn row(rows: &mut Vec<Row>, model: &'static str, call: &'static str, c: f64, rust: f64) {
    rows.push(Row {
        model,
        call,
        c,
        rust,
    });
}

/// Co-Simulation: fmi2DoStep of `h` from an initialized instance (no stop
/// time, the `parameters` set), then fmi2GetReal of `outputs`.
fn co_simulation(fmu: &Fmu, h: f64, parameters: &[(&str, f64)], outputs: &[&str]) -> (f64, f64) {
    let (inst, _log) = fmu.instance(CO_SIMULATION);
    for (name, value) in parameters {
        assert_eq!(inst.set_real(&[fmu.vr(name)], &[*value]), OK);
    }
    assert_eq!(inst.initialize(), OK);
    let mut t = 0.0;
    let step = timer::seconds_per_call(|| {
        // SAFETY: a live instance.
        let s = unsafe { (inst.api().fmi2DoStep)(inst.c, t, h, 1) };
        assert_eq!(s, OK);
        t += h;
    });
    let vrs: Vec<u32> = outputs.iter().map(|n| fmu.vr(n)).collect();
    let mut out = vec![0.0; vrs.len()];
    let get = timer::seconds_per_call(|| {
        // SAFETY: arrays of their sizes.
        let s =
            unsafe { (inst.api().fmi2GetReal)(inst.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        assert_eq!(s, OK);
    });
    (step, get)
}

/// Model Exchange: fmi2SetTime, fmi2SetContinuousStates of `x`,
/// fmi2GetDerivatives (and fmi2GetEventIndicators of `nz`).
fn model_exchange(fmu: &Fmu, x: &[f64], nz: usize) -> f64 {
    let (inst, _log) = fmu.instance(MODEL_EXCHANGE);
    assert_eq!(inst.initialize_me(), OK);
    let mut dx = vec![0.0; x.len()];
    let mut z = vec![0.0; nz];
    let mut t = 0.0;
    timer::seconds_per_call(|| {
        t += 1e-3;
        // SAFETY: arrays of their sizes.
        unsafe {
            assert_eq!((inst.api().fmi2SetTime)(inst.c, t), OK);
            assert_eq!(
                (inst.api().fmi2SetContinuousStates)(inst.c, x.as_ptr(), x.len()),
                OK
            );
            assert_eq!(
                (inst.api().fmi2GetDerivatives)(inst.c, dx.as_mut_ptr(), dx.len()),
                OK
            );
            if nz > 0 {
                assert_eq!(
                    (inst.api().fmi2GetEventIndicators)(inst.c, z.as_mut_ptr(), nz),
                    OK
                );
            }
        }
        std::hint::black_box(&dx);
    })
}

/// Feedthrough: fmi2SetReal of the continuous input, fmi2GetReal of its output.
fn feedthrough(fmu: &Fmu) -> f64 {
    let (inst, _log) = fmu.instance(CO_SIMULATION);
    assert_eq!(inst.initialize(), OK);
    let (input, output) = (
        [fmu.vr("Float64_continuous_input")],
        [fmu.vr("Float64_continuous_output")],
    );
    let mut u = 0.0;
    let mut y = [0.0];
    timer::seconds_per_call(|| {
        u += 1.0;
        // SAFETY: arrays of their sizes.
        unsafe {
            assert_eq!((inst.api().fmi2SetReal)(inst.c, input.as_ptr(), 1, &u), OK);
            assert_eq!(
                (inst.api().fmi2GetReal)(inst.c, output.as_ptr(), 1, y.as_mut_ptr()),
                OK
            );
        }
        assert_eq!(y[0], u);
    })
}

fn main() {
    let Some(folder) = std::env::var_os("REFERENCE_FMUS").map(PathBuf::from) else {
        println!("REFERENCE_FMUS is not set: no originals to compare with (see the comment at the top of tests/abi/bench_reference.rs)");
        return;
    };
    let dir = std::env::temp_dir().join(format!("reference-fmus-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The table three times, C and Rust in turn; each cell the least of
    // its three medians (the run least disturbed by the machine's other work).
    let mut best: Vec<Row> = Vec::new();
    for _ in 0..ROUNDS {
        let mut rows = Vec::new();
        measure(&folder, &dir, &mut rows);
        if best.is_empty() {
            best = rows;
        } else {
            for (b, r) in best.iter_mut().zip(rows) {
                b.c = b.c.min(r.c);
                b.rust = b.rust.min(r.rust);
            }
        }
    }
    println!(
        "{:<13} {:<46} {:>9} {:>9} {:>7}",
        "model", "call (per call)", "C (ns)", "Rust (ns)", "ratio"
    );
    for r in &best {
        println!(
            "{:<13} {:<46} {:>9.1} {:>9.1} {:>7.2}",
            r.model,
            r.call,
            ns(r.c),
            ns(r.rust),
            r.rust / r.c
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// How many times the table is measured.
const ROUNDS: usize = 3;

/// Every row of the table, measured once.
fn measure(folder: &Path, dir: &Path, rows: &mut Vec<Row>) {
    let pair = |model: &Model, id: &str| (original(folder, model, id, dir), ours(model));
    let (c, rust) = pair(&fmu_tests::DAHLQUIST, "Dahlquist");
    // k = 1e-6: x decays slowly, and no run reaches subnormal numbers
    // (whose arithmetic is slow in C and Rust alike).
    let slow = [("k", 1e-6)];
    let (cs_c, get_c) = co_simulation(&c, 0.1, &slow, &["x"]);
    let (cs_r, get_r) = co_simulation(&rust, 0.1, &slow, &["x"]);
    row(
        rows,
        "Dahlquist",
        "fmi2DoStep(0.1): 1 Euler step",
        cs_c,
        cs_r,
    );
    row(rows, "Dahlquist", "fmi2GetReal(x)", get_c, get_r);
    row(
        rows,
        "Dahlquist",
        "ME: SetTime, SetContinuousStates, GetDerivatives",
        model_exchange(&c, &[0.5], 0),
        model_exchange(&rust, &[0.5], 0),
    );
    let (c, rust) = pair(&fmu_tests::VAN_DER_POL, "VanDerPol");
    let (cs_c, get_c) = co_simulation(&c, 0.01, &[], &["x0", "x1"]);
    let (cs_r, get_r) = co_simulation(&rust, 0.01, &[], &["x0", "x1"]);
    row(
        rows,
        "VanDerPol",
        "fmi2DoStep(0.01): 1 Euler step",
        cs_c,
        cs_r,
    );
    row(rows, "VanDerPol", "fmi2GetReal(x0, x1)", get_c, get_r);
    row(
        rows,
        "VanDerPol",
        "ME: SetTime, SetContinuousStates, GetDerivatives",
        model_exchange(&c, &[2.0, 0.1], 0),
        model_exchange(&rust, &[2.0, 0.1], 0),
    );
    let (c, rust) = pair(&fmu_tests::BOUNCING_BALL, "BouncingBall");
    let (cs_c, get_c) = co_simulation(&c, 0.01, &[], &["h", "v"]);
    let (cs_r, get_r) = co_simulation(&rust, 0.01, &[], &["h", "v"]);
    row(
        rows,
        "BouncingBall",
        "fmi2DoStep(0.01): 10 Euler steps, indicators",
        cs_c,
        cs_r,
    );
    row(rows, "BouncingBall", "fmi2GetReal(h, v)", get_c, get_r);
    row(
        rows,
        "BouncingBall",
        "ME: ... GetDerivatives, GetEventIndicators",
        model_exchange(&c, &[0.5, -1.0], 1),
        model_exchange(&rust, &[0.5, -1.0], 1),
    );
    let (c, rust) = pair(&fmu_tests::FEEDTHROUGH, "Feedthrough");
    row(
        rows,
        "Feedthrough",
        "fmi2SetReal(input), fmi2GetReal(output)",
        feedthrough(&c),
        feedthrough(&rust),
    );
}
