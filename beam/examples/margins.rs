//! The margins of the digital controller's loop, broken at the plant's
//! input (`beam::control::margins`), over the physical robustness set
//! (`robustness::physical_set`: the system basis from the design's N to 20
//! and the converged clamped-payload plant, payloads 0 to 0.5 kg the design
//! does not know), per law and hub, against the targets of
//! shared/spec/system.md: ζ₁ ≥ 0.10 (hub 0) or 0.40 (hub 0.5), gain ×2 and
//! ×0.5 and 30° of lag stable, no other flexible mode below ζ = 0.005, the
//! rigid pair at 0.15 rad/s or more on the direct drive.
//!
//! `cargo run --release -p beam --example margins`

use beam::control::margins::{Margins, WorstMargins};
use beam::control::robustness::{controllers, physical_set};
use beam::{BeamSystem, ControllerDesign, ControllerParameters};

fn main() -> Result<(), beam::ModelError> {
    println!(
        "{:<15} {:>4}  {:>5}  {:>21}  {:>16}  {:>17}  {:>17}  {:>13}  {:>12}",
        "design",
        "hub",
        "cases",
        "unstable",
        "least zeta_1",
        "least other zeta",
        "gain margin",
        "phase margin",
        "rigid pair"
    );
    for params in controllers(&ControllerParameters::DEFAULT, &[0.0, 0.5]) {
        let controller = ControllerDesign::new(&params)?;
        let design = Margins::new(&controller, controller.system())?;
        let cases = physical_set(&params.design);
        let mut worst = WorstMargins::default();
        for case in &cases {
            worst.add(
                &case.label,
                &Margins::new(&controller, &BeamSystem::new(&case.plant)?)?,
            );
        }
        let WorstMargins {
            unstable,
            first_mode: first,
            other_modes: other,
            gain_up: up,
            gain_down: down,
            phase,
            rigid,
        } = worst;
        println!(
            "{:<15} {:>4}  {:>5}  {:>21}  {:>16.4}  {:>17.4}  {:>8.3} / {:>6.3}  {:>11.1}°  {:>8.3} rad/s",
            params.method.name(),
            params.design.hub_inertia,
            cases.len(),
            format!("{} ({})", unstable.len(), unstable.first().map_or("", |s| s.as_str())),
            first.0,
            other,
            up,
            down,
            phase,
            rigid
        );
        println!(
            "    on its design model: zeta_1 {:.4}, gain margin {:.3} / {:.3}, phase margin {:.1}°, rigid pair {:.3} rad/s (zeta {:.3}); least zeta_1 on {}",
            design.first_mode.zeta, design.gain_up, design.gain_down, design.phase, design.rigid.omega, design.rigid.zeta, first.1
        );
    }
    Ok(())
}
