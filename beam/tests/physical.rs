//! The system in physical coordinates, assembled from M, C, K, against the
//! modal system transformed by T: the same system, with the exact structure
//! kept exact.

use beam::plant::state_space::in_physical_coordinates;
use beam::{BeamSystem, Parameters, StateSpace};

#[test]
fn the_physical_system_is_the_modal_system_in_other_coordinates() {
    for (n_modes, tip_mass, control) in [(1, 0.0, false), (4, 0.1, true), (20, 0.0, true)] {
        let params = Parameters {
            n_modes,
            tip_mass,
            control_enabled: control,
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
        if !control {
            // A rigid rotation feels neither stiffness nor damping.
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
