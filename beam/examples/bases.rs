//! The three bases against the free system's exact roots: for the thesis
//! beam with and without the 0.5 kg·m² hub and a 0.3 kg tip mass, at each
//! N, the relative error of omega[1] and of the top retained frequency and
//! the worst hub residue. `cargo run --release -p beam --example bases`.

use beam::{AssumedModesModel, Basis, FidelityReport, Parameters, MAX_MODES};

fn main() -> Result<(), beam::ModelError> {
    for hub_inertia in [0.0, 0.5] {
        for tip_mass in [0.0, 0.3] {
            println!("\nhub_inertia {hub_inertia} kg.m2, tip_mass {tip_mass} kg: relative errors against the exact roots");
            print!("{:>3}", "N");
            for basis in Basis::ALL {
                print!(
                    "  {:>15} {:>9} {:>9} {:>9}",
                    basis.name(),
                    "omega[1]",
                    "omega[N]",
                    "residue"
                );
            }
            println!();
            for n_modes in 1..=MAX_MODES {
                print!("{n_modes:>3}");
                for basis in Basis::ALL {
                    let model = AssumedModesModel::new(&Parameters {
                        n_modes,
                        basis,
                        hub_inertia,
                        tip_mass,
                        ..Parameters::DEFAULT
                    })?;
                    let report = FidelityReport::new(&model)?;
                    print!(
                        "  {:>15} {:>9.1e} {:>9.1e} {:>9.1e}",
                        "",
                        report.rows[0].relative_error,
                        report.top_error(),
                        report.worst_residue_error()
                    );
                }
                println!();
            }
        }
    }
    Ok(())
}
