//! BeamController's library through its C ABI: the lifecycle against the
//! controller design of the `beam` crate, steps of whole sample periods
//! only, FMU state, refused parameters, and the tags that keep two FMUs of
//! the layer apart.

use beam::{ControllerDesign, ControllerParameters};
use beam_controller::variables::Var;
use fmu_tests::{Library, BEAM_CONTROLLER, ERROR, FLEXIBLE_BEAM, OK};

const T: f64 = 0.003;

/// Sensor values at sample k: a slow swing with a moment that rings.
fn sensors(k: u32) -> [f64; 3] {
    let t = f64::from(k) * T;
    [
        0.3 * (1.0 - (-t).exp()),
        0.3 * (-t).exp(),
        0.05 * (7.0 * t).sin(),
    ]
}

fn initialized(lib: &Library) -> (fmu_tests::Instance<'_>, Box<fmu_tests::LogStore>) {
    let (inst, log) = lib.instantiate("controller");
    assert_eq!(inst.set_real(&[Var::ThetaRef.vr()], &[0.5]), OK);
    assert_eq!(inst.initialize(), OK, "{:?}", inst.last_log());
    (inst, log)
}

/// Steps k0..k1, one sample each, returning (tau, estimate) after each.
fn run(inst: &fmu_tests::Instance, k0: u32, k1: u32) -> Vec<f64> {
    let inputs = [Var::Theta.vr(), Var::ThetaDot.vr(), Var::RootMoment.vr()];
    let outputs = [Var::Tau.vr(), Var::TipDeflectionEst.vr()];
    let mut out = Vec::new();
    for k in k0..k1 {
        assert_eq!(inst.set_real(&inputs, &sensors(k)), OK);
        assert_eq!(
            inst.do_step_keeping_states(f64::from(k) * T, T),
            OK,
            "{:?}",
            inst.last_log()
        );
        out.extend(inst.get_real(&outputs).1);
    }
    out
}

#[test]
fn the_library_runs_the_designed_controller_sample_by_sample() {
    let lib = Library::load_model(&BEAM_CONTROLLER);
    let (inst, _log) = initialized(&lib);
    // Before any sample: no command, no estimate.
    let outputs = [Var::Tau.vr(), Var::TipDeflectionEst.vr()];
    assert_eq!(inst.get_real(&outputs), (OK, vec![0.0, 0.0]));
    let got = run(&inst, 0, 400);
    let design = ControllerDesign::new(&ControllerParameters::DEFAULT).unwrap();
    let mut state = design.rest();
    for k in 0..400u32 {
        design.sample(&mut state, &sensors(k), 0.0, 0.5);
        let i = 2 * k as usize;
        assert_eq!(got[i], state.command, "tau at sample {k}");
        assert_eq!(
            got[i + 1],
            design.tip_deflection_estimate(&state),
            "estimate at sample {k}"
        );
    }
    let (s, gain) = inst.get_real(&[Var::SetPointGain.vr()]);
    assert_eq!((s, gain[0]), (OK, design.set_point_gain()));
}

#[test]
fn a_step_of_several_periods_runs_as_many_samples_and_others_are_refused() {
    let lib = Library::load_model(&BEAM_CONTROLLER);
    let (a, _la) = initialized(&lib);
    let (b, lb) = initialized(&lib);
    let inputs = [Var::Theta.vr(), Var::ThetaDot.vr(), Var::RootMoment.vr()];
    assert_eq!(a.set_real(&inputs, &sensors(0)), OK);
    assert_eq!(b.set_real(&inputs, &sensors(0)), OK);
    assert_eq!(a.do_step(0.0, 5.0 * T), OK);
    for k in 0..5 {
        assert_eq!(b.do_step(f64::from(k) * T, T), OK);
    }
    let outputs = [Var::Tau.vr(), Var::TipDeflectionEst.vr()];
    assert_eq!(a.get_real(&outputs), b.get_real(&outputs));
    let before = b.get_real(&outputs);
    for h in [0.004, 0.0015, 1.5 * T, T * (1.0 + 1e-7)] {
        assert_eq!(b.do_step(5.0 * T, h), ERROR, "h = {h}");
        let m = lb.last().unwrap().message;
        assert!(
            m.contains(&format!(
                "communicationStepSize = {h} is not a whole multiple of sample_period = 0.003"
            )),
            "{m}"
        );
    }
    // Refused: nothing happened, the next whole step goes on.
    assert_eq!(b.get_real(&outputs), before);
    assert_eq!(
        b.do_step(5.0 * T, T * (1.0 + 1e-12)),
        OK,
        "rounding of a master's h"
    );
}

#[test]
fn fmu_state_and_serialization_continue_bit_identically() {
    let lib = Library::load_model(&BEAM_CONTROLLER);
    let (inst, _log) = initialized(&lib);
    run(&inst, 0, 100);
    let (_, state) = inst.get_state();
    let bytes = inst.serialize(state.ptr).unwrap();
    let continued = run(&inst, 100, 200);
    assert_eq!(inst.set_state(state.ptr), OK);
    assert_eq!(run(&inst, 100, 200), continued);
    let (fresh, log) = lib.instantiate("fresh");
    let (s, restored) = fresh.deserialize(&bytes);
    assert_eq!(s, OK, "{:?}", log.last());
    assert_eq!(fresh.set_state(restored.ptr), OK);
    assert_eq!(run(&fresh, 100, 200), continued);
}

#[test]
fn bad_parameters_are_refused_naming_the_value() {
    let lib = Library::load_model(&BEAM_CONTROLLER);
    for (vr, value, text) in [
        (Var::SamplePeriod.vr(), 0.0, "parameter sample_period = 0"),
        (
            Var::ObserverFactor.vr(),
            f64::NAN,
            "parameter observer_factor = NaN",
        ),
        (Var::TorqueLimit.vr(), -1.0, "parameter torque_limit = -1"),
        (Var::ZetaFlex.vr(), 0.0, "parameter zeta_flex = 0"),
        (Var::L.vr(), -5.0, "parameter L = -5"),
    ] {
        let (inst, log) = lib.instantiate("bad");
        assert_eq!(inst.set_real(&[vr], &[value]), OK);
        assert_eq!(inst.initialize(), ERROR);
        let m = log.last().unwrap().message;
        assert!(m.contains(text) && m.contains("allowed"), "{m}");
    }
}

#[test]
fn outputs_see_no_input_at_the_same_communication_point() {
    let lib = Library::load_model(&BEAM_CONTROLLER);
    let (inst, _log) = initialized(&lib);
    run(&inst, 0, 10);
    let outputs = [Var::Tau.vr(), Var::TipDeflectionEst.vr()];
    let inputs = [
        Var::Theta.vr(),
        Var::ThetaDot.vr(),
        Var::RootMoment.vr(),
        Var::R.vr(),
        Var::ThetaRef.vr(),
    ];
    let (s, d) = inst.directional_derivative(&outputs, &inputs, &[1.0; 5]);
    assert_eq!((s, d), (OK, vec![0.0, 0.0]));
    let before = inst.get_real(&outputs);
    assert_eq!(inst.set_real(&inputs, &[9.0; 5]), OK);
    assert_eq!(
        inst.get_real(&outputs),
        before,
        "a new input shows only after a step"
    );
}

#[test]
fn two_fmus_of_the_layer_refuse_each_others_instances() {
    let beam = Library::load_model(&FLEXIBLE_BEAM);
    let controller = Library::load_model(&BEAM_CONTROLLER);
    let (b, _lb) = beam.instantiate("beam");
    let (c, _lc) = controller.instantiate("controller");
    unsafe {
        // The controller's entry points with the beam's instance, and back.
        assert_eq!((controller.api.fmi2DoStep)(b.c, 0.0, T, 1), ERROR);
        assert_eq!((beam.api.fmi2Reset)(c.c), ERROR);
        let (mut state, mut n) = (std::ptr::null_mut(), 0usize);
        assert_eq!((controller.api.fmi2GetFMUstate)(b.c, &mut state), ERROR);
        assert!(state.is_null());
        assert_eq!(
            (beam.api.fmi2SerializedFMUstateSize)(c.c, std::ptr::null_mut(), &mut n),
            ERROR
        );
        // Freeing through the other library does nothing.
        (controller.api.fmi2FreeInstance)(b.c);
    }
    assert_eq!(b.initialize(), OK, "the beam instance is intact");
    assert_eq!(c.initialize(), OK);
}
