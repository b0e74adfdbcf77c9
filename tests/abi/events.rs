//! Events through the C ABI, on models written with fmi-export (the
//! Reference-FMUs' BouncingBall and Stair), as the standards define them:
//! FMI 2.0 section 3.2 (fmi2GetEventIndicators, fmi2NewDiscreteStates and
//! its fmi2EventInfo) and 4.2.3 (fmi2DoStep's fmi2Discard with
//! fmi2Terminated when the slave wants to end), FMI 3.0 sections 3.2
//! (fmi3UpdateDiscreteStates) and 4.2.1 (fmi3DoStep's terminateSimulation);
//! tunable parameters in Event Mode and between steps (FMI 2.0 table
//! conditions 3 and 4, FMI 3.0 section 2.3.5 and 4.2.1), fixed ones refused
//! there; FMU state across an event, bit for bit.

use std::ffi::c_int;

use fmu_tests::harness3::{Kind, Library3};
use fmu_tests::{Library, BOUNCING_BALL, DISCARD, ERROR, OK, STAIR};

/// fmi2Terminated, an fmi2StatusKind.
const TERMINATED: c_int = 3;
/// fmi2LastSuccessfulTime.
const LAST_SUCCESSFUL_TIME: c_int = 2;

/// Forward Euler from the current state until the event indicator changes
/// sign (the importer's job in Model Exchange); the time of the step
/// that crossed.
fn integrate_to_event(inst: &fmu_tests::Instance<'_>, h: f64) -> f64 {
    let mut z = [0.0];
    // SAFETY: a live instance, arrays of their sizes.
    unsafe {
        assert_eq!(
            (inst.api().fmi2GetEventIndicators)(inst.c, z.as_mut_ptr(), 1),
            OK
        );
        let before = z[0];
        assert!(before > 0.0, "the ball starts above the floor");
        for k in 1..100_000 {
            let (s, x) = inst.continuous_states(2);
            assert_eq!(s, OK);
            let (s, dx) = inst.derivatives(2);
            assert_eq!(s, OK);
            let t = k as f64 * h;
            assert_eq!(inst.set_time(t), OK);
            let next = [x[0] + h * dx[0], x[1] + h * dx[1]];
            assert_eq!(inst.set_continuous_states(&next), OK);
            assert_eq!(
                (inst.api().fmi2GetEventIndicators)(inst.c, z.as_mut_ptr(), 1),
                OK
            );
            if z[0] <= 0.0 {
                return t;
            }
        }
    }
    panic!("no event")
}

#[test]
fn fmi2_model_exchange_state_event_and_its_discrete_update() {
    let lib = Library::load_model(&BOUNCING_BALL);
    let (inst, log) = lib.instantiate_me("bounce");
    let (h, v, e, g) = (lib.vr("h"), lib.vr("v"), lib.vr("e"), lib.vr("g"));
    assert_eq!(inst.initialize(), OK);
    // The initial event iteration: nothing happens at h = 1, no time event.
    let (s, info) = inst.new_discrete_states();
    assert_eq!(s, OK);
    assert_eq!(
        (
            info.new_discrete_states_needed,
            info.terminate_simulation,
            info.values_changed
        ),
        (0, 0, 0)
    );
    assert_eq!(info.next_event_time_defined, 0);
    // SAFETY: a live instance, arrays of their sizes.
    unsafe {
        // ni must be numberOfEventIndicators (1).
        let mut z = [0.0; 2];
        assert_eq!(
            (inst.api().fmi2GetEventIndicators)(inst.c, z.as_mut_ptr(), 2),
            ERROR
        );
        assert!(log.last().unwrap().message.contains("1 event indicators"));
        assert_eq!((inst.api().fmi2EnterContinuousTimeMode)(inst.c), OK);
    }
    let t = integrate_to_event(&inst, 1e-3);
    // Falling from 1 m: the floor after sqrt(2/9.81) = 0.4515 s.
    assert!((t - (2.0f64 / 9.81).sqrt()).abs() < 2e-3, "event at {t}");
    let (_, before) = inst.get_real(&[v]);
    // SAFETY: a live instance.
    assert_eq!(unsafe { (inst.api().fmi2EnterEventMode)(inst.c) }, OK);
    // A tunable parameter may be set in Event Mode (condition 4); a fixed one not.
    assert_eq!(inst.set_real(&[e], &[0.5]), OK);
    assert_eq!(inst.set_real(&[g], &[-1.0]), ERROR);
    assert!(log
        .last()
        .unwrap()
        .message
        .contains("cannot be set in state eventMode"));
    let (s, info) = inst.new_discrete_states();
    assert_eq!(s, OK);
    // The bounce reinitialises the states: valuesOfContinuousStatesChanged.
    assert_eq!(
        (
            info.new_discrete_states_needed,
            info.values_changed,
            info.terminate_simulation
        ),
        (0, 1, 0)
    );
    let (_, after) = inst.get_real(&[h, v]);
    assert_eq!(after[0], f64::MIN_POSITIVE);
    assert_eq!(after[1], -0.5 * before[0], "v := -e v with the e just set");
    let (s, x) = inst.continuous_states(2);
    assert_eq!((s, x), (OK, after));
    // The same instant again: no second bounce (the ball is above the floor, rising).
    let (_, info) = inst.new_discrete_states();
    assert_eq!(info.values_changed, 0);
}

#[test]
fn fmi2_co_simulation_bounces_inside_the_step_and_tunes_between_steps() {
    let lib = Library::load_model(&BOUNCING_BALL);
    let (inst, log) = lib.instantiate("bounce");
    let (h, v, e, g) = (lib.vr("h"), lib.vr("v"), lib.vr("e"), lib.vr("g"));
    assert_eq!(inst.initialize(), OK);
    let mut t = 0.0;
    let mut lowest = f64::MAX;
    let mut bounced = None;
    while t < 1.0 {
        let (_, before) = inst.get_real(&[v]);
        assert_eq!(inst.do_step(t, 0.01), OK);
        t += 0.01;
        let (_, x) = inst.get_real(&[h, v]);
        lowest = lowest.min(x[0]);
        if bounced.is_none() && x[1] > 0.0 && before[0] < 0.0 {
            bounced = Some((t, before[0], x[1]));
        }
    }
    let (at, falling, rising) = bounced.expect("a bounce in the first second");
    assert!(
        (at - 0.452).abs() < 0.011,
        "bounced in the step ending at {at}"
    );
    // v := -0.7 v at the internal step that reached the floor, then a few
    // internal steps of gravity: within 10 ms of g of the falling speed.
    assert!(
        (rising + 0.7 * falling).abs() < 0.01 * 9.81 * 1.7,
        "{falling} -> {rising}"
    );
    assert!(
        lowest >= 0.0,
        "never below the floor at a communication point: {lowest}"
    );
    // A step of more internal steps than the default step takes (1e8) is
    // refused before anything is computed.
    assert_eq!(inst.do_step(t, 1e12), ERROR);
    assert!(log
        .last()
        .unwrap()
        .message
        .contains("internal steps of 0.001 s"));
    assert_eq!(inst.do_step(t, 0.01), OK, "the instance goes on");
    t += 0.01;
    let _ = t;
    // Between steps a tunable parameter may be set (condition 3), a fixed one not.
    assert_eq!(inst.set_real(&[e], &[0.9]), OK);
    assert_eq!(inst.set_real(&[g], &[-1.0]), ERROR);
    assert!(log
        .last()
        .unwrap()
        .message
        .contains("cannot be set in state stepComplete"));
}

#[test]
fn fmi2_co_simulation_ends_where_the_model_asks_with_discard_and_terminated() {
    let lib = Library::load_model(&STAIR);
    let (inst, log) = lib.instantiate("stair");
    let counter = lib.vr("counter");
    assert_eq!(inst.initialize(), OK);
    let mut t = 0.0;
    let mut seen = Vec::new();
    let status = loop {
        let s = inst.do_step(t, 0.2);
        if s != OK {
            break s;
        }
        t += 0.2;
        seen.push((t, inst.get_integer(&[counter]).1[0]));
    };
    // The counter steps at each whole second, met exactly by the time events.
    for &(t, c) in &seen {
        assert_eq!(c, 1 + (t + 1e-9).floor() as c_int, "counter at {t}");
    }
    // At t = 9 the counter reaches 10 and the model asks to end: FMI 2.0
    // section 4.2.3, fmi2Discard and fmi2Terminated.
    assert_eq!(status, DISCARD);
    assert!(log
        .last()
        .unwrap()
        .message
        .contains("asked to terminate the simulation at t = 9"));
    let (mut terminated, mut last) = (0, 0.0);
    // SAFETY: a live instance.
    unsafe {
        assert_eq!(
            (inst.api().fmi2GetBooleanStatus)(inst.c, TERMINATED, &mut terminated),
            OK
        );
        assert_eq!(
            (inst.api().fmi2GetRealStatus)(inst.c, LAST_SUCCESSFUL_TIME, &mut last),
            OK
        );
    }
    assert_eq!((terminated, last), (1, 9.0));
    assert_eq!(inst.get_integer(&[counter]), (OK, vec![10]));
    // stepFailed: no further step (section 4.2.4's table), terminate leads on.
    assert_eq!(inst.do_step(9.0, 0.2), ERROR);
    // SAFETY: a live instance.
    assert_eq!(unsafe { (inst.api().fmi2Terminate)(inst.c) }, OK);
}

#[test]
fn fmi2_model_exchange_time_events_are_announced_and_terminate() {
    let lib = Library::load_model(&STAIR);
    let (inst, _log) = lib.instantiate_me("stair");
    let counter = lib.vr("counter");
    assert_eq!(inst.initialize(), OK);
    let (s, info) = inst.new_discrete_states();
    assert_eq!(s, OK);
    assert_eq!(
        (info.next_event_time_defined, info.next_event_time),
        (1, 1.0)
    );
    for second in 1..=9 {
        // The importer integrates to the announced time, then updates.
        // SAFETY: a live instance.
        unsafe {
            assert_eq!((inst.api().fmi2EnterContinuousTimeMode)(inst.c), OK);
            assert_eq!(inst.set_time(f64::from(second)), OK);
            assert_eq!((inst.api().fmi2EnterEventMode)(inst.c), OK);
        }
        let (s, info) = inst.new_discrete_states();
        assert_eq!(s, OK);
        assert_eq!(inst.get_integer(&[counter]), (OK, vec![second + 1]));
        assert_eq!(info.next_event_time, f64::from(second + 1));
        assert_eq!(
            info.terminate_simulation,
            c_int::from(second == 9),
            "at {second}"
        );
    }
}

#[test]
fn an_fmu_state_taken_before_an_event_continues_bit_for_bit() {
    let lib = Library::load_model(&BOUNCING_BALL);
    let (a, _la) = lib.instantiate("a");
    let (h, v) = (lib.vr("h"), lib.vr("v"));
    assert_eq!(a.initialize(), OK);
    let mut t = 0.0;
    for _ in 0..40 {
        assert_eq!(a.do_step(t, 0.01), OK);
        t += 0.01;
    }
    let (_, state) = a.get_state();
    let bytes = a.serialize(state.ptr).unwrap();
    let run = |inst: &fmu_tests::Instance<'_>, mut t: f64| {
        let mut out = Vec::new();
        for _ in 0..200 {
            assert_eq!(inst.do_step(t, 0.01), OK);
            t += 0.01;
            out.push(inst.get_real(&[h, v]).1);
        }
        out
    };
    let continued = run(&a, t);
    assert!(
        continued.iter().any(|x| x[1] > 0.0),
        "the bounces are in the run"
    );
    let (b, _lb) = lib.instantiate("b");
    let (s, restored) = b.deserialize(&bytes);
    assert_eq!(s, OK);
    assert_eq!(b.set_state(restored.ptr), OK);
    assert_eq!(run(&b, 0.4), continued);
}

#[test]
fn fmi3_update_discrete_states_and_terminate_simulation() {
    let lib = Library3::load(&STAIR);
    // Co-Simulation: terminateSimulation at t = 9, lastSuccessfulTime 9,
    // then fmi3DoStep is refused.
    let (inst, log) = lib.instantiate(Kind::CoSimulation);
    assert_eq!(inst.initialize(), OK);
    let (mut event, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
    let mut t = 0.0;
    // SAFETY: a live instance, writable outputs.
    unsafe {
        while terminate == 0 {
            let s = (inst.api().fmi3DoStep)(
                inst.c,
                t,
                0.2,
                1,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            );
            assert_eq!(s, OK);
            assert_eq!((event, early), (0, 0));
            t += 0.2;
        }
        assert_eq!(last, 9.0);
        let s = (inst.api().fmi3DoStep)(
            inst.c,
            9.0,
            0.2,
            1,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        );
        assert_eq!(s, ERROR);
        assert!(log.contains("asked to terminate"), "{:?}", log.records());
    }
    // Model Exchange: the flags of fmi3UpdateDiscreteStates.
    let (inst, _log) = lib.instantiate(Kind::ModelExchange);
    assert_eq!(inst.initialize(), OK);
    let (mut update, mut stop, mut nominals, mut values, mut defined, mut next) =
        (7u8, 7u8, 7u8, 7u8, 7u8, 0.0);
    // SAFETY: a live instance, writable outputs.
    unsafe {
        let mut n = 7usize;
        assert_eq!(
            (inst.api().fmi3GetNumberOfEventIndicators)(inst.c, &mut n),
            OK
        );
        assert_eq!(n, 0, "time events need no indicator");
        let s = (inst.api().fmi3UpdateDiscreteStates)(
            inst.c,
            &mut update,
            &mut stop,
            &mut nominals,
            &mut values,
            &mut defined,
            &mut next,
        );
        assert_eq!(s, OK);
    }
    assert_eq!(
        (update, stop, nominals, values, defined, next),
        (0, 0, 0, 0, 1, 1.0)
    );
    let lib = Library3::load(&BOUNCING_BALL);
    let (inst, _log) = lib.instantiate(Kind::ModelExchange);
    assert_eq!(inst.initialize(), OK);
    let mut n = 0usize;
    let mut z = [0.0];
    // SAFETY: a live instance, arrays of their sizes.
    unsafe {
        assert_eq!(
            (inst.api().fmi3GetNumberOfEventIndicators)(inst.c, &mut n),
            OK
        );
        assert_eq!(n, 1);
        assert_eq!(
            (inst.api().fmi3GetEventIndicators)(inst.c, z.as_mut_ptr(), 1),
            OK
        );
    }
    assert_eq!(z[0], 1.0, "the indicator is h");
}
