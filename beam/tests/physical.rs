//! The system in physical coordinates, assembled from M, C, K, against the
//! modal system transformed by T: the same system, with the exact structure
//! kept exact.

use beam::plant::state_space::in_physical_coordinates;
use beam::{BeamSystem, Output, Parameters, StateSpace};

#[test]
fn the_physical_system_is_the_modal_system_in_other_coordinates() {
    for (n_modes, tip_mass, control, hub_damping) in [
        (1, 0.0, false, 0.0),
        (4, 0.1, true, 0.0),
        (20, 0.0, true, 0.0),
        (6, 0.2, false, 0.05),
        (5, 0.1, true, 0.3),
    ] {
        let params = Parameters {
            n_modes,
            tip_mass,
            control_enabled: control,
            hub_damping,
            hub_inertia: if hub_damping > 0.0 { 0.5 } else { 0.0 },
            ..Parameters::DEFAULT
        };
        let system = BeamSystem::new(&params).unwrap();
        let direct = system.physical_system();
        let transformed = in_physical_coordinates(system.system(), system.model());
        let close = |a: &nalgebra::DMatrix<f64>, b: &nalgebra::DMatrix<f64>, what: &str| {
            let scale = b.amax().max(1.0);
            let err = (a - b).amax() / scale;
            // Both are rounding of the same matrices; the transformation's
            // products of T, A and T⁻¹ with entries up to ω_N² ~ 1e7 reach
            // 6.3e-12 relative for N = 20 (4e-13 for N = 4).
            assert!(err < 1e-11, "N = {n_modes} {what}: {err:e}");
        };
        close(&direct.a, &transformed.a, "A");
        close(
            &nalgebra::DMatrix::from_column_slice(direct.b.len(), 1, direct.b.as_slice()),
            &nalgebra::DMatrix::from_column_slice(transformed.b.len(), 1, transformed.b.as_slice()),
            "B",
        );
        close(&direct.c, &transformed.c, "C");
        close(
            &nalgebra::DMatrix::from_column_slice(direct.d.len(), 1, direct.d.as_slice()),
            &nalgebra::DMatrix::from_column_slice(transformed.d.len(), 1, transformed.d.as_slice()),
            "D",
        );
        // Exact: q' = q̇ is a copy, θ and θ̇ are outputs with weight 1.
        let nq = n_modes + 1;
        for i in 0..nq {
            for j in 0..2 * nq {
                let expected = if j == nq + i { 1.0 } else { 0.0 };
                assert_eq!(direct.a[(i, j)], expected);
            }
        }
        let theta = beam::Output::Theta.index();
        assert_eq!(direct.c[(theta, n_modes)], 1.0);
        assert_eq!(direct.c.row(theta).iter().filter(|c| **c != 0.0).count(), 1);
        if !control && hub_damping == 0.0 {
            // A rigid rotation feels neither stiffness nor damping (but the
            // hub's bearing's friction).
            let open = StateSpace::physical_open_loop(system.model());
            assert!(open.a.column(n_modes).iter().all(|x| *x == 0.0));
            assert!(open
                .a
                .column(2 * nq - 1)
                .rows(nq, nq)
                .iter()
                .all(|x| *x == 0.0));
        }
    }
}

#[test]
fn the_hubs_friction_takes_the_angular_momentum_and_the_root_moment_it_says() {
    // The θ row of M z̈ + C ż + K z = e_θ (τ − c θ̇) is d/dt (M ż)_θ = τ − c θ̇
    // (C and K have no θ row): the momentum J θ̇_r = (M ż)_θ, J the rigid
    // inertia, grows by τ t − c Δθ, exactly, from rest. And the hub passes on
    // to the beam the root moment τ − c θ̇ − J_h θ̈.
    for (n_modes, hub_inertia, hub_damping) in [(4, 0.5, 0.05), (8, 0.0, 0.3)] {
        let params = Parameters {
            n_modes,
            hub_inertia,
            hub_damping,
            tip_mass: 0.1,
            ..Parameters::DEFAULT
        };
        let system = BeamSystem::new(&params).unwrap();
        let j = params.rigid_inertia();
        let mut sim = system.simulator();
        let (tau, h) = (0.2, 0.05);
        for k in 1..=400 {
            sim.step(tau, h).unwrap();
            let t = h * f64::from(k);
            let momentum = j * sim.output(Output::BeamRate, tau);
            let theta = sim.output(Output::Theta, tau);
            let expected = tau * t - hub_damping * theta;
            // Exact steps of a linear system: rounding of the state's
            // transition, 1e-13 of the momentum's scale τ t is reached.
            assert!(
                (momentum - expected).abs() <= 1e-12 * tau * t,
                "N = {n_modes}, t = {t}: {momentum} vs {expected}"
            );
        }
        // The root moment at the end: τ − c θ̇ − J_h θ̈, with θ̈ from the
        // physical system's acceleration row.
        let physical = system.physical_system();
        let z = beam::plant::state_space::physical_from_modal(system.model()) * sim.state();
        let theta_ddot =
            (physical.a.row(2 * n_modes + 1) * &z)[0] + physical.b[2 * n_modes + 1] * tau;
        let rate = z[2 * n_modes + 1];
        let root = sim.output(Output::RootMoment, tau);
        let expected = tau - hub_damping * rate - hub_inertia * theta_ddot;
        assert!(
            (root - expected).abs() <= 1e-12 * tau,
            "N = {n_modes}: {root} vs {expected}"
        );
        // The drive's torque is the drive's: the friction is not in it.
        assert_eq!(sim.output(Output::Tau, tau), tau);
    }
}
