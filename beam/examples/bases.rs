//! The three bases against the free system's exact roots: for the thesis
//! beam with and without the 0.5 kg·m² hub and a 0.3 kg tip mass, at each
//! N, the relative error of omega[1] and of the top retained frequency and
//! the worst hub residue. `cargo run --release -p beam --example bases`.

use beam::{Basis, FidelityReport, MAX_MODES};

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
                    let [first, top, residue] =
                        FidelityReport::of_default_beam(n_modes, basis, hub_inertia, tip_mass)?
                            .errors();
                    print!("  {:>15} {first:>9.1e} {top:>9.1e} {residue:>9.1e}", "");
                }
                println!();
            }
        }
    }
    Ok(())
}
