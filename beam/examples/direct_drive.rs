//! The direct drive's design study (shared/spec/system.md, "Positioning,
//! margins and the plant basis"): the fixed-structure law of
//! `beam::control::structured` (a lead on θ, a low-passed hub rate, a PPF on
//! the strain gauge) tuned by Nelder–Mead to the largest least ζ₁ over the
//! physical robustness set at `hub_inertia` 0, under its constraints (gain
//! ×2 and ×0.5 and 30° of lag stable, other flexible modes ζ ≥ 0.005, the
//! rigid pair at 0.15 rad/s or more and ζ ≥ 0.4), against the collocated
//! default on the same set.
//!
//! `cargo run --release -p beam --example direct_drive` (`-- --check`: the
//! table of [`DampingLaw::DIRECT_DRIVE`] without tuning)

use argmin::core::{CostFunction, Error, Executor};
use argmin::solver::neldermead::NelderMead;
use beam::control::collocated::SampledPlant;
use beam::control::digital::DEFAULT_INTEGRAL_FACTOR;
use beam::control::loop_modes::{carrying_mode, spectral_radius};
use beam::control::margins::{complex_spectral_radius, Margins, WorstMargins};
use beam::control::positioning::with_integral;
use beam::control::robustness::{physical_set, Case};
use beam::control::structured::{
    command_index, gauge_feedthrough, loop_matrix, DampingLaw, LinearLaw,
};
use beam::{Basis, BeamSystem, ControllerDesign, ControllerParameters, Parameters};
use nalgebra::{Complex, DMatrix};

/// The controller's sample period (s).
const T: f64 = 0.003;

/// The tuning set: these numbers of modes and payloads of the physical set
/// (the full set is checked after).
const TUNING_MODES: [usize; 4] = [4, 9, 14, 20];
const TUNING_PAYLOADS: [&str; 3] = ["+0 kg", "+0.2 kg", "+0.5 kg"];

/// A plant sampled once, with its first flexible frequency for the bands.
#[derive(Clone)]
struct Plant {
    sampled: SampledPlant,
    omega_1: f64,
}

/// The worst of the quick measures over plants (eigenvalues classified by
/// frequency band: below 0.4 ω₁ the rigid pair, up to 2.2 ω₁ mode 1).
#[derive(Debug, Clone, Copy)]
struct Worst {
    radius: f64,
    zeta_1: f64,
    other: f64,
    rigid_omega: f64,
    rigid_zeta: f64,
}

/// The integral action's k_i T for `law` on the design plant `design`:
/// k_p times the default fraction of the design loop's rigid pair, as the
/// controller derives it.
fn integral(design: &Plant, lin: &LinearLaw, kp: f64) -> f64 {
    let g = loop_matrix(&design.sampled, lin, 1.0);
    let rigid = carrying_mode(&g, design.sampled.order(), 0, T);
    kp * DEFAULT_INTEGRAL_FACTOR * rigid.omega * T
}

/// The loop of `law` on `p`, with the integral, at input gain `k`.
fn closed(p: &Plant, lin: &LinearLaw, ki_t: f64, k: f64) -> DMatrix<f64> {
    let n = p.sampled.order();
    with_integral(
        &loop_matrix(&p.sampled, lin, k),
        &p.sampled.theta,
        command_index(n),
        ki_t,
    )
}

fn measure(plants: &[Plant], design: &Plant, law: &DampingLaw, d_gauge: f64) -> Worst {
    let lin = law.linear(d_gauge, T);
    let ki_t = integral(design, &lin, law.kp);
    let mut w = Worst {
        radius: 0.0,
        zeta_1: 1.0,
        other: 1.0,
        rigid_omega: f64::INFINITY,
        rigid_zeta: 1.0,
    };
    for p in plants {
        let g0 = closed(p, &lin, ki_t, 0.0);
        let g1 = closed(p, &lin, ki_t, 1.0);
        let d = &g1 - &g0;
        let lag = Complex::from_polar(1.0, -std::f64::consts::PI / 6.0);
        let rotated: DMatrix<Complex<f64>> =
            g0.map(|x| Complex::new(x, 0.0)) + d.map(|x| Complex::new(x, 0.0) * lag);
        w.radius = w
            .radius
            .max(spectral_radius(&g1))
            .max(spectral_radius(&(&g0 + &d * 2.0)))
            .max(spectral_radius(&(&g0 + &d * 0.5)))
            .max(complex_spectral_radius(rotated));
        for z in g1.complex_eigenvalues().iter() {
            let s = z.ln() / T;
            let omega = s.norm();
            if omega < 1e-6 || z.im < 0.0 {
                continue;
            }
            let zeta = if z.im == 0.0 { 1.0 } else { -s.re / omega };
            // The integral's slow real pole is not the rigid pair.
            if z.im == 0.0 && omega < 0.4 * p.omega_1 {
                continue;
            }
            if omega < 0.4 * p.omega_1 {
                w.rigid_omega = w.rigid_omega.min(omega);
                w.rigid_zeta = w.rigid_zeta.min(zeta);
            } else if omega < 2.2 * p.omega_1 {
                w.zeta_1 = w.zeta_1.min(zeta);
            } else {
                w.other = w.other.min(zeta);
            }
        }
    }
    w
}

struct Tuning {
    plants: Vec<Plant>,
    design: Plant,
    d_gauge: f64,
}

impl CostFunction for Tuning {
    type Param = Vec<f64>;
    type Output = f64;

    /// −ζ₁ plus penalties for each constraint missed (x: the logs of the
    /// law's numbers).
    fn cost(&self, x: &Vec<f64>) -> Result<f64, Error> {
        let mut v = [0.0; 8];
        for (vi, xi) in v.iter_mut().zip(x) {
            *vi = xi.exp();
        }
        let w = measure(
            &self.plants,
            &self.design,
            &DampingLaw::from_slice(&v),
            self.d_gauge,
        );
        let penalty = (w.radius - (1.0 - 1e-7)).max(0.0) * 1e4
            + (0.005 - w.other).max(0.0) * 20.0
            + (0.16 - w.rigid_omega).max(0.0) * 2.0
            + (0.4 - w.rigid_zeta).max(0.0) * 2.0;
        Ok(-w.zeta_1 + penalty)
    }
}

fn plant(case: &Case) -> Result<Plant, beam::ModelError> {
    let system = BeamSystem::new(&case.plant)?;
    Ok(Plant {
        sampled: SampledPlant::new(&system, T)?,
        omega_1: system.model().frequencies()[0],
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let design = Parameters {
        hub_inertia: 0.0,
        n_modes: 4,
        basis: Basis::System,
        ..Parameters::DEFAULT
    };
    let cases = physical_set(&design);
    let tuning: Vec<Plant> = cases
        .iter()
        .filter(|c| {
            TUNING_MODES
                .iter()
                .any(|n| c.label.starts_with(&format!("n_modes {n},")))
                && TUNING_PAYLOADS.iter().any(|m| c.label.ends_with(m))
        })
        .map(plant)
        .collect::<Result<_, _>>()?;
    let d_gauge = gauge_feedthrough(&BeamSystem::new(&design)?);
    // The start: the kept tuning (first found from a PPF at 1.2 ω₁ and a
    // lead a decade below ω₁; Nelder–Mead is local, so it refines it).
    let start = DampingLaw::DIRECT_DRIVE;
    let x0: Vec<f64> = start.to_vec().iter().map(|v| v.ln()).collect();
    let mut simplex = vec![x0.clone()];
    for i in 0..x0.len() {
        let mut x = x0.clone();
        x[i] += 0.1;
        simplex.push(x);
    }
    // Tuned on the tuning plants, then on them with every plant of the
    // full set that breaks a constraint, until none does.
    let all: Vec<Plant> = cases.iter().map(plant).collect::<Result<_, _>>()?;
    let mut problem = Tuning {
        plants: tuning,
        design: plant(&cases[0])?,
        d_gauge,
    };
    let mut law = start;
    // `-- --check`: the kept tuning's table only.
    let rounds = if std::env::args().any(|a| a == "--check") {
        0
    } else {
        4
    };
    for round in 1..=rounds {
        let result = Executor::new(
            problem,
            NelderMead::new(simplex.clone()).with_sd_tolerance(1e-8)?,
        )
        .configure(|s| s.max_iters(1200))
        .run()?;
        let best = result.state().best_param.clone().expect("a best point");
        let mut v = [0.0; 8];
        for (vi, xi) in v.iter_mut().zip(&best) {
            *vi = xi.exp();
        }
        law = DampingLaw::from_slice(&v);
        let tuned_on = -result.state().best_cost;
        problem = result.problem.problem.expect("the problem is returned");
        let mut added = 0;
        for p in &all {
            let w = measure(std::slice::from_ref(p), &problem.design, &law, d_gauge);
            if w.radius >= 1.0 - 1e-7 {
                problem.plants.push(p.clone());
                added += 1;
            }
        }
        println!(
            "round {round}: least zeta_1 {:.4} on {} plants, {added} plants of the full set added",
            tuned_on,
            problem.plants.len() - added
        );
        if added == 0 {
            break;
        }
        simplex = vec![best.clone()];
        for i in 0..best.len() {
            let mut x = best.clone();
            x[i] += 0.05;
            simplex.push(x);
        }
    }
    println!("tuned law (hub 0, design N = 4, system basis): {law:#?}");
    let kept = DampingLaw::DIRECT_DRIVE.to_vec();
    let drift = law
        .to_vec()
        .iter()
        .zip(&kept)
        .map(|(a, b)| ((a - b) / b).abs())
        .fold(0.0, f64::max);
    println!("largest relative difference from DampingLaw::DIRECT_DRIVE: {drift:.1e}");

    // Every plant of the physical set, with the full margins.
    let lin = law.linear(d_gauge, T);
    let ki_t = integral(&problem.design, &lin, law.kp);
    // The default collocated design (its design model N = 2 in the system
    // basis) and the same design on the structured law's model, N = 4.
    let default = ControllerDesign::new(&ControllerParameters {
        design: Parameters {
            hub_inertia: 0.0,
            ..ControllerParameters::DEFAULT.design
        },
        ..ControllerParameters::DEFAULT
    })?;
    let system_design = ControllerDesign::new(&ControllerParameters {
        design,
        ..ControllerParameters::DEFAULT
    })?;
    println!(
        "{:<18} {:>6} {:>9} {:>9} {:>17} {:>8} {:>14}",
        "law", "cases", "unstable", "least z1", "gain margin", "phase", "rigid pair"
    );
    for (name, which) in [
        ("structured", None),
        ("collocated default", Some(&default)),
        ("collocated N = 4", Some(&system_design)),
    ] {
        let mut worst = WorstMargins::default();
        for case in &cases {
            let system = BeamSystem::new(&case.plant)?;
            let m = match which {
                None => {
                    let p = Plant {
                        sampled: SampledPlant::new(&system, T)?,
                        omega_1: 0.0,
                    };
                    let g0 = closed(&p, &lin, ki_t, 0.0);
                    let g1 = closed(&p, &lin, ki_t, 1.0);
                    Margins::of_loop(&g0, &g1, &system, T)
                }
                Some(controller) => Margins::new(controller, &system)?,
            };
            worst.add(&case.label, &m);
        }
        let (unstable, z1, up, down, phase, rigid) = (
            worst.unstable.len(),
            worst.first_mode.0,
            worst.gain_up,
            worst.gain_down,
            worst.phase,
            worst.rigid,
        );
        println!(
            "{name:<18} {:>6} {unstable:>9} {z1:>9.4} {up:>8.3} / {down:>6.3} {phase:>7.1}° {rigid:>8.3} rad/s",
            cases.len()
        );
    }
    Ok(())
}
