//! BeamController's library through its C ABI: the lifecycle against the
//! controller design of the `beam` crate for both laws, any communication
//! step, FMU state, refused parameters, and the tags that keep two FMUs of
//! the layer apart.

use beam::{ControllerDesign, ControllerParameters, DesignMethod, Inputs};
use beam_controller::variables::Var;
use fmu_tests::{Library, BEAM_CONTROLLER, ERROR, FLEXIBLE_BEAM, OK};

const T: f64 = 0.003;

/// The controller's sensor inputs.
const SENSORS: [u32; 3] = [Var::Theta.vr(), Var::ThetaDot.vr(), Var::GaugeMoment.vr()];

/// Sensor values at sample k: a slow swing with a moment that rings.
fn sensors(k: u32) -> [f64; 3] {
    let t = f64::from(k) * T;
    [
        0.3 * (1.0 - (-t).exp()),
        0.3 * (-t).exp(),
        0.05 * (7.0 * t).sin(),
    ]
}

fn initialized(
    lib: &Library,
    design: DesignMethod,
) -> (fmu_tests::Instance<'_>, Box<fmu_tests::LogStore>) {
    let (inst, log) = lib.instantiate("controller");
    assert_eq!(inst.set_real(&[Var::ThetaRef.vr()], &[0.5]), OK);
    assert_eq!(inst.set_integer(&[Var::Design.vr()], &[design.value()]), OK);
    assert_eq!(inst.initialize(), OK, "{:?}", inst.last_log());
    (inst, log)
}

/// Steps k0..k1, one sample each, returning (tau, estimate) after each.
fn run(inst: &fmu_tests::Instance, k0: u32, k1: u32) -> Vec<f64> {
    let outputs = [Var::Tau.vr(), Var::TipDeflectionEst.vr()];
    let mut out = Vec::new();
    for k in k0..k1 {
        assert_eq!(inst.set_real(&SENSORS, &sensors(k)), OK);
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

fn design(method: DesignMethod) -> ControllerDesign {
    ControllerDesign::new(&ControllerParameters {
        method,
        ..ControllerParameters::DEFAULT
    })
    .unwrap()
}

#[test]
fn the_library_runs_the_designed_controller_sample_by_sample() {
    let lib = Library::load_model(&BEAM_CONTROLLER);
    for method in DesignMethod::ALL {
        let (inst, _log) = initialized(&lib, method);
        // Before any sample: no command, no estimate.
        let outputs = [Var::Tau.vr(), Var::TipDeflectionEst.vr()];
        assert_eq!(inst.get_real(&outputs), (OK, vec![0.0, 0.0]));
        let got = run(&inst, 0, 400);
        let design = design(method);
        let mut state = design.rest();
        for k in 0..400u32 {
            let [theta, theta_dot, gauge_moment] = sensors(k);
            let inputs = Inputs {
                theta,
                theta_dot,
                gauge_moment,
                r: 0.0,
                theta_ref: 0.5,
            };
            design.advance(&mut state, &inputs, f64::from(k + 1) * T);
            let i = 2 * k as usize;
            assert_eq!(got[i], state.commands[1], "{method:?}: tau at sample {k}");
            assert_eq!(
                got[i + 1],
                state.estimates[1],
                "{method:?}: estimate at sample {k}"
            );
        }
        let calculated = [
            Var::SetPointGain.vr(),
            Var::Kp.vr(),
            Var::Kd.vr(),
            Var::RateFilter.vr(),
            Var::Omega1.vr(),
            Var::Zeta1.vr(),
        ];
        let gains = design.collocated().map(|c| c.gains);
        let structured = design.structured().map(|l| *l.tuning());
        let (kp, kd, rate_filter) = match (gains, structured) {
            (Some(g), _) => (g.kp, g.kd, g.rate_filter.unwrap_or(0.0)),
            (None, Some(l)) => (l.kp, l.kd, l.rate_corner),
            (None, None) => (0.0, 0.0, 0.0),
        };
        let want = vec![
            design.set_point_gain(),
            kp,
            kd,
            rate_filter,
            design.first_mode().omega,
            design.first_mode().zeta,
        ];
        assert_eq!(inst.get_real(&calculated), (OK, want), "{method:?}");
    }
}

#[test]
fn any_communication_step_is_taken_and_gives_the_commands_at_the_sample_points() {
    // A step of five periods runs five samples with the inputs held, as
    // five steps of one period with the same inputs do; steps of a third of
    // a period, or ending between samples, give the same commands at the
    // sample points (a sample at t_k is taken in the step that starts at or
    // before t_k and ends after it).
    let lib = Library::load_model(&BEAM_CONTROLLER);
    let outputs = [Var::Tau.vr(), Var::TipDeflectionEst.vr()];
    let (a, _la) = initialized(&lib, DesignMethod::Collocated);
    let (b, _lb) = initialized(&lib, DesignMethod::Collocated);
    assert_eq!(a.set_real(&SENSORS, &sensors(0)), OK);
    assert_eq!(b.set_real(&SENSORS, &sensors(0)), OK);
    assert_eq!(a.do_step(0.0, 5.0 * T), OK);
    for k in 0..5 {
        assert_eq!(b.do_step(f64::from(k) * T, T), OK);
    }
    assert_eq!(a.get_real(&outputs), b.get_real(&outputs));
    // A third of a period at a time, the sensors set at every point: only
    // those at the sample points are read.
    let (c, _lc) = initialized(&lib, DesignMethod::Collocated);
    let reference = run(&b, 5, 50);
    assert_eq!(c.set_real(&SENSORS, &sensors(0)), OK);
    assert_eq!(c.do_step(0.0, 5.0 * T), OK);
    let mut got = Vec::new();
    for k in 5..50u32 {
        for j in 0..3 {
            let t = f64::from(k) * T + f64::from(j) * T / 3.0;
            let values = if j == 0 { sensors(k) } else { [9.0, -9.0, 9.0] };
            assert_eq!(c.set_real(&SENSORS, &values), OK);
            assert_eq!(c.do_step(t, T / 3.0), OK, "{:?}", c.last_log());
        }
        got.extend(c.get_real(&outputs).1);
    }
    assert_eq!(got, reference);
    // fmpy's last step of a run that is not a whole number of periods.
    assert_eq!(c.do_step(50.0 * T, 0.4 * T), OK);
    // Steps the layer refuses: not finite, not positive.
    for h in [0.0, -T, f64::NAN] {
        assert_eq!(c.do_step(50.4 * T, h), ERROR, "h = {h}");
    }
}

#[test]
fn fmu_state_and_serialization_continue_bit_identically() {
    let lib = Library::load_model(&BEAM_CONTROLLER);
    let (inst, _log) = initialized(&lib, DesignMethod::Collocated);
    // A set-point change mid-run: its profile is part of the state.
    run(&inst, 0, 50);
    assert_eq!(inst.set_real(&[Var::ThetaRef.vr()], &[0.2]), OK);
    run(&inst, 50, 100);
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
        (Var::SlewTime.vr(), -1.0, "parameter slew_time = -1"),
        (Var::GaugePosition.vr(), 6.0, "parameter gauge_position = 6"),
    ] {
        let (inst, log) = lib.instantiate("bad");
        assert_eq!(inst.set_real(&[vr], &[value]), OK);
        assert_eq!(inst.initialize(), ERROR);
        let m = log.last().unwrap().message;
        assert!(m.contains(text) && m.contains("allowed"), "{m}");
    }
    // An enumeration value that is not an item is refused when it is set.
    for (vr, value) in [(Var::Design.vr(), 4), (Var::Shaper.vr(), 0)] {
        let (inst, log) = lib.instantiate("bad");
        assert_eq!(inst.set_integer(&[vr], &[value]), ERROR);
        let m = log.last().unwrap().message;
        assert!(
            m.contains(&value.to_string()) && (m.contains("zv") || m.contains("collocated")),
            "{m}"
        );
    }
}

#[test]
fn outputs_see_no_input_at_the_same_communication_point() {
    let lib = Library::load_model(&BEAM_CONTROLLER);
    let (inst, _log) = initialized(&lib, DesignMethod::PolePlacement);
    run(&inst, 0, 10);
    let outputs = [
        Var::Tau.vr(),
        Var::TipDeflectionEst.vr(),
        Var::ThetaSet.vr(),
    ];
    let inputs = [
        Var::Theta.vr(),
        Var::ThetaDot.vr(),
        Var::GaugeMoment.vr(),
        Var::R.vr(),
        Var::ThetaRef.vr(),
    ];
    let (s, d) = inst.directional_derivative(&outputs, &inputs, &[1.0; 5]);
    assert_eq!((s, d), (OK, vec![0.0, 0.0, 0.0]));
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

#[test]
fn a_state_whose_flags_are_not_flags_is_refused_naming_them() {
    // The controller's state ends (no set-point change under way) with the
    // identification's 23 numbers (its active flag first), the estimate in
    // use (tip mass, friction, identified flag) and the set-point's history
    // (started flag, origin, last value); the serialized bytes end with it
    // and the CRC-32 (fmi-core's snapshot format). Each flag set to 0.5,
    // the bytes resealed: refused, naming the flag.
    let lib = Library::load_model(&BEAM_CONTROLLER);
    let (inst, log) = lib.instantiate("controller");
    assert_eq!(inst.initialize(), OK, "{:?}", inst.last_log());
    run(&inst, 0, 10);
    let (_, state) = inst.get_state();
    let bytes = inst.serialize(state.ptr).unwrap();
    let body = bytes.len() - 4;
    // The model state's length: the u32 count just before its entries.
    let n = (1..400)
        .find(|&n| {
            let at = body - 8 * n - 4;
            u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize == n
        })
        .expect("the model state's count");
    let entry = |i: usize| body - 8 * (n - i);
    for (index, what) in [
        (n - 29, "identification flag"),
        (n - 4, "identified flag"),
        (n - 3, "started flag"),
    ] {
        let mut b = bytes.clone();
        b[entry(index)..entry(index) + 8].copy_from_slice(&0.5f64.to_le_bytes());
        let crc = crc32fast::hash(&b[..body]);
        b[body..].copy_from_slice(&crc.to_le_bytes());
        let (s, st) = inst.deserialize(&b);
        assert_eq!(s, ERROR, "{what}");
        assert!(st.ptr.is_null());
        let m = log.last().unwrap().message;
        assert!(m.contains(what), "{what}: {m}");
    }
}
