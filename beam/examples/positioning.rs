//! The positioning table of shared/spec/system.md: the default slew
//! (0.5 rad along the 10 s cycloid) on the converged plant (N = 20 in the
//! system basis) with a payload the controller does not know and Coulomb
//! friction on the hub, at both hubs (the direct drive under the
//! structured law, hub 0.5 under the collocated one; design models N = 4
//! in the system basis), and the slew back at 40 s, which the feedforward
//! makes with the payload and friction identified on the first. The hub's
//! and the tip's errors after each set-point comes to rest (5 s later at
//! hub 0.5, 10 s at hub 0), and the worst until the next slew or the end.
//!
//! `cargo run --release -p beam --example positioning`

use beam::control::closed_loop::{positioning, rest_time, run, Positioning};
use beam::{Basis, BeamSystem, ControllerDesign, ControllerParameters, DesignMethod, Parameters};

/// When the set-point goes back to 0 (s), and the run's end.
const BACK: f64 = 40.0;
const END: f64 = 80.0;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let target = 0.5;
    println!(
        "{:<11} {:>4} {:>8} {:>9}   {:>21} {:>21}   {:>21} {:>21}",
        "", "", "", "", "first slew (to 0.5)", "", "second slew (to 0)", ""
    );
    println!(
        "{:<11} {:>4} {:>8} {:>9}   {:>10} {:>10} {:>10} {:>10}  {:>9}   {:>10} {:>10} {:>10} {:>10}",
        "design", "hub", "payload", "friction", "hub mrad", "tip mm", "worst hub", "worst tip",
        "payload^", "hub mrad", "tip mm", "worst hub", "worst tip"
    );
    for (hub, method, settle) in [
        (0.0, DesignMethod::Structured, 10.0),
        (0.5, DesignMethod::Collocated, 5.0),
    ] {
        let design = Parameters {
            hub_inertia: hub,
            n_modes: 4,
            basis: Basis::System,
            ..Parameters::DEFAULT
        };
        let controller = ControllerDesign::new(&ControllerParameters {
            design,
            method,
            ..ControllerParameters::DEFAULT
        })?;
        let at = rest_time(&controller) + settle;
        let samples = (END / controller.params().sample_period) as usize;
        for payload in [0.0, 0.2, 0.5] {
            for friction in [0.0, 0.01] {
                let plant = BeamSystem::new(&Parameters {
                    n_modes: 20,
                    tip_mass: payload,
                    hub_friction: friction,
                    ..design
                })?;
                let set_point = |t: f64| if t < BACK { target } else { 0.0 };
                let rows = run(&plant, &controller, samples, 0.0, set_point, |_| 0.0)?;
                let split = rows.partition_point(|r| r.t < BACK);
                let first =
                    positioning(&rows[..split], target, design.length, at).ok_or("too short")?;
                let second = positioning(&rows[split..], 0.0, design.length, BACK + at)
                    .ok_or("too short")?;
                let cells = |p: &Positioning| {
                    format!(
                        "{:>10.3} {:>10.3} {:>10.3} {:>10.3}",
                        p.hub_error * 1e3,
                        p.tip_error * 1e3,
                        p.worst_hub_error * 1e3,
                        p.worst_tip_error * 1e3
                    )
                };
                println!(
                    "{:<11} {:>4} {:>8} {:>9}   {}  {:>9.3}   {}",
                    method.name(),
                    hub,
                    payload,
                    friction,
                    cells(&first),
                    rows[split].payload,
                    cells(&second),
                );
            }
        }
    }
    Ok(())
}
