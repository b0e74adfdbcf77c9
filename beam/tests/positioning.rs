//! Positioning (issue 22): the set-point's sensor reference (the rigid
//! motion and the quasi-static bending of the continuum) against the
//! converged modal model, the slew that puts the hub and the tip where
//! they were asked on the plant the design knows, and the payload and
//! friction identified from a slew the controller does not know the
//! plant of, which the next slew's feedforward uses.

use beam::control::closed_loop::{positioning, rest_time, run};
use beam::control::positioning::Beam;
use beam::plant::state_space::Output;
use beam::{Basis, BeamSystem, ControllerDesign, ControllerParameters, DesignMethod, Parameters};

fn design(hub_inertia: f64) -> Parameters {
    Parameters {
        hub_inertia,
        n_modes: 4,
        basis: Basis::System,
        ..Parameters::DEFAULT
    }
}

fn controller(hub_inertia: f64) -> ControllerDesign {
    let method = if hub_inertia == 0.0 {
        DesignMethod::Structured
    } else {
        DesignMethod::Collocated
    };
    ControllerDesign::new(&ControllerParameters {
        design: design(hub_inertia),
        method,
        ..ControllerParameters::DEFAULT
    })
    .unwrap()
}

/// The quasi-static hub angle per unit torque of a modal open loop: the
/// flexible part's DC gain, −c_f A_f⁻¹ B_f.
fn modal_lead(plant: &BeamSystem) -> f64 {
    let open = plant.open_loop();
    let n = open.a.nrows();
    let a_f = open.a.view((2, 2), (n - 2, n - 2)).clone_owned();
    let b_f = open.b.rows(2, n - 2).clone_owned();
    let x = a_f.lu().solve(&b_f).unwrap();
    -open
        .c
        .view((Output::Theta.index(), 2), (1, n - 2))
        .dot(&x.transpose())
}

#[test]
fn the_quasi_static_lead_is_the_converged_models() {
    // The cantilever bent by its inertial load (positioning's closed form)
    // against the system basis's modal sum: with a hub the modes' hub
    // residues fall fast and N = 20 agrees to 1e-4 relative (measured
    // 2e-5); on the direct drive every mode has the same residue, the sum
    // converges as 1/N and N = 20 is 4.1 % short (N = 4: 18 %).
    for (hub, m, tolerance) in [(0.5, 0.0, 1e-4), (0.5, 0.3, 1e-4), (0.0, 0.0, 5e-2)] {
        let p = Parameters {
            tip_mass: m,
            n_modes: 20,
            ..design(hub)
        };
        let plant = BeamSystem::new(&p).unwrap();
        let beam = Beam {
            bare_inertia: p.rigid_inertia() - m * p.length * p.length,
            length: p.length,
            ei: p.ei,
            rho: p.rho,
            tip_mass: m,
        };
        let (exact, modal) = (beam.lead(m), modal_lead(&plant));
        assert!(
            (exact - modal).abs() < tolerance * exact,
            "hub {hub}, m {m}: {exact} against {modal}"
        );
    }
}

#[test]
fn the_slew_positions_the_plant_the_design_knows() {
    // The default slew on the converged plant (N = 12 here, for the debug
    // build's time), the design's payload: after the set-point rests (10 s
    // later on the direct drive, 5 s with a hub) the hub within 1 mrad and
    // the tip within 2 mm, and there to 30 s. Measured with N = 20
    // (`cargo run --release -p beam --example positioning`): 0.035 mrad
    // and 0.48 mm at hub 0, 0.004 mrad and 0.04 mm at hub 0.5.
    for (hub, settle) in [(0.0, 10.0), (0.5, 5.0)] {
        let c = controller(hub);
        let plant = BeamSystem::new(&Parameters {
            n_modes: 12,
            ..design(hub)
        })
        .unwrap();
        let rows = run(&plant, &c, 10_000, 0.0, |_| 0.5, |_| 0.0).unwrap();
        let p = positioning(&rows, 0.5, 5.0, rest_time(&c) + settle).unwrap();
        assert!(p.worst_hub_error < 1e-3, "hub {hub}: {p:?}");
        assert!(p.worst_tip_error < 2e-3, "hub {hub}: {p:?}");
    }
}

#[test]
fn a_slew_identifies_the_payload_and_the_friction_for_the_next() {
    // 0.3 kg and 0.01 N.m the design does not know: the identification at
    // the end of the first slew (the balance's least squares over it) finds
    // the payload to 3 % (measured 0.294 and 0.306 kg at hubs 0 and 0.5)
    // and the friction to 20 % (0.0117 and 0.0091 N.m: over one slew its
    // impulse is small against the inertia's), and the slew back, whose
    // feedforward has them, ends nearer its target than the first.
    for hub in [0.0, 0.5] {
        let c = controller(hub);
        let plant = BeamSystem::new(&Parameters {
            n_modes: 12,
            tip_mass: 0.3,
            hub_friction: 0.01,
            ..design(hub)
        })
        .unwrap();
        let back = 30.0;
        let rows = run(
            &plant,
            &c,
            20_000,
            0.0,
            |t| if t < back { 0.5 } else { 0.0 },
            |_| 0.0,
        )
        .unwrap();
        let split = rows.partition_point(|r| r.t < back);
        let during = rows.partition_point(|r| r.t < 5.0);
        assert_eq!(rows[during].payload, 0.0, "unknown during the first slew");
        let payload = rows[split].payload;
        assert!((payload - 0.3).abs() < 0.03 * 0.3, "hub {hub}: {payload}");
        let friction = rows[split].friction;
        assert!(
            (friction - 0.01).abs() < 0.2 * 0.01,
            "hub {hub}: {friction}"
        );
        let at = rest_time(&c) + 5.0;
        let first = positioning(&rows[..split], 0.5, 5.0, at).unwrap();
        let second = positioning(&rows[split..], 0.0, 5.0, back + at).unwrap();
        assert!(
            second.hub_error < first.hub_error,
            "hub {hub}: {first:?} then {second:?}"
        );
    }
}
