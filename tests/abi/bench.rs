//! One communication step through the C ABI (fmi2SetReal of the input,
//! fmi2DoStep, fmi2GetReal of the six outputs) against the model core's bare
//! step, measured in the same run, for n_modes 2 and 20, open and closed loop.
//! Target: through the ABI ≤ 1.5 × bare + 50 ns.
//!
//! Then the FMU-state calls of a master that rolls back (fmi2GetFMUstate
//! into an existing state, fmi2SetFMUstate, fmi2SerializeFMUstate with its
//! size, fmi2DeSerializeFMUstate into an existing state) beside a plain copy
//! of the same number of bytes as the serialized state, measured in the same
//! run.
//!
//! Then one Model Exchange right-hand side through the C ABI (fmi2SetTime,
//! fmi2SetContinuousStates of the 44 states, fmi2GetDerivatives) beside a
//! bare dense matrix-vector product of the configured model's size, measured
//! in the same run.
//!
//! Then the same communication step and right-hand side through the FMI 3.0
//! ABI (fmi3SetFloat64, fmi3DoStep, fmi3GetFloat64; fmi3SetTime,
//! fmi3SetContinuousStates and fmi3GetContinuousStateDerivatives of the
//! 2 n_modes + 4 states) beside the FMI 2.0 one, measured in the same run.
//! Run with `cargo bench -p fmu-tests`.

#[path = "../../beam/benches/timer.rs"]
mod timer;

use std::hint::black_box;

use beam::{BeamSystem, Parameters};
use flexible_beam::variables::*;
use fmu_tests::{Library, OK};

fn main() {
    let lib = Library::load();
    println!(
        "library: {}",
        fmu_tests::library_path(&fmu_tests::FLEXIBLE_BEAM).display()
    );
    println!(
        "{:>3} {:>7} {:>14} {:>12} {:>7} {:>16} {:>22}",
        "N",
        "loop",
        "bare step (ns)",
        "ABI (ns)",
        "ratio",
        "1.5 bare + 50",
        "set / step / get6 (ns)"
    );
    let outputs: Vec<u32> = (0..6).map(|i| Var::TipPosition.vr() + i).collect();
    for n in [2usize, 20] {
        for control in [false, true] {
            let p = Parameters {
                n_modes: n,
                control_enabled: control,
                ..beam::Parameters::RECOMMENDED
            };
            let sys = BeamSystem::new(&p).unwrap();
            let mut sim = sys.simulator();
            let h = 0.003;
            let bare = timer::time_per_call(|| sim.step(black_box(0.1), h).unwrap());

            let (inst, _log) = lib.instantiate("bench");
            assert_eq!(inst.set_integer(&[Var::NModes.vr()], &[n as i32]), OK);
            assert_eq!(
                inst.set_boolean(&[Var::ControlEnabled.vr()], &[i32::from(control)]),
                OK
            );
            assert_eq!(inst.initialize(), OK);
            let mut t = 0.0;
            let mut y = [0.0f64; 6];
            let api = inst.api();
            let abi = timer::time_per_call(|| unsafe {
                let u = [0.1];
                (api.fmi2SetReal)(inst.c, [Var::TauIn.vr()].as_ptr(), 1, u.as_ptr());
                (api.fmi2DoStep)(inst.c, t, h, 1);
                (api.fmi2GetReal)(inst.c, outputs.as_ptr(), 6, y.as_mut_ptr());
                t += h;
                black_box(&y);
            });
            // The same three calls timed one by one, to show where the time goes.
            let set = timer::time_per_call(|| unsafe {
                (api.fmi2SetReal)(inst.c, [Var::TauIn.vr()].as_ptr(), 1, [0.1].as_ptr());
            });
            let step = timer::time_per_call(|| unsafe {
                (api.fmi2DoStep)(inst.c, t, h, 1);
                t += h;
            });
            let get = timer::time_per_call(|| unsafe {
                (api.fmi2GetReal)(inst.c, outputs.as_ptr(), 6, y.as_mut_ptr());
            });
            let ns = |d: std::time::Duration| d.as_secs_f64() * 1e9;
            let (b, a) = (bare.as_secs_f64() * 1e9, abi.as_secs_f64() * 1e9);
            println!(
                "{n:>3} {:>7} {b:>14.1} {a:>12.1} {:>7.2} {:>16} {:>22}",
                if control { "closed" } else { "open" },
                a / b,
                if a <= 1.5 * b + 50.0 {
                    "within"
                } else {
                    "over"
                },
                format!("{:.0} / {:.0} / {:.0}", ns(set), ns(step), ns(get))
            );
        }
    }
    fmu_states(&lib);
    model_exchange(&lib);
    fmi3_against_fmi2(&lib);
}

/// The FMI 3.0 ABI beside the FMI 2.0 one, for the same model and work.
fn fmi3_against_fmi2(lib: &Library) {
    use fmu_tests::harness3::{Kind, Library3};
    let lib3 = Library3::load(&fmu_tests::FLEXIBLE_BEAM);
    let ns = |d: std::time::Duration| d.as_secs_f64() * 1e9;
    println!();
    println!(
        "FMI 3.0 against FMI 2.0, one communication step (set input, step, get the six outputs)"
    );
    println!(" and one Model Exchange right-hand side (set time, set states, get derivatives):");
    println!(
        "{:>3} {:>7} {:>12} {:>12} {:>7} {:>12} {:>12} {:>7}",
        "N", "loop", "CS 2.0 (ns)", "CS 3.0 (ns)", "ratio", "ME 2.0 (ns)", "ME 3.0 (ns)", "ratio"
    );
    let outputs2: Vec<u32> = (0..6).map(|i| Var::TipPosition.vr() + i).collect();
    let names = [
        "tip_position",
        "tip_deflection",
        "theta",
        "theta_dot",
        "tau",
        "rigid_tip_position",
    ];
    let outputs3: Vec<u32> = names.iter().map(|n| lib3.vr(n)).collect();
    let tau3 = [lib3.vr("tau_in")];
    const NX2: usize = 2 * beam::MAX_MODES + 4;
    let mut breakdown = Vec::new();
    for n in [2usize, 20] {
        for control in [false, true] {
            let h = 0.003;
            let (two, _log) = lib.instantiate("bench2");
            assert_eq!(two.set_integer(&[Var::NModes.vr()], &[n as i32]), OK);
            assert_eq!(
                two.set_boolean(&[Var::ControlEnabled.vr()], &[i32::from(control)]),
                OK
            );
            assert_eq!(two.initialize(), OK);
            let (three, _log3) = lib3.instantiate_with(Kind::CoSimulation, false);
            assert_eq!(three.configure_modes(n as u64), OK);
            assert_eq!(
                three.set_bool(&[lib3.vr("control_enabled")], &[control]),
                OK
            );
            assert_eq!(three.initialize(), OK);
            let (api2, api3) = (two.api(), three.api());
            let (mut t2, mut t3) = (0.0, 0.0);
            let mut y = [0.0f64; 6];
            let cs2 = timer::time_per_call(|| unsafe {
                (api2.fmi2SetReal)(two.c, [Var::TauIn.vr()].as_ptr(), 1, [0.1].as_ptr());
                (api2.fmi2DoStep)(two.c, t2, h, 1);
                (api2.fmi2GetReal)(two.c, outputs2.as_ptr(), 6, y.as_mut_ptr());
                t2 += h;
                black_box(&y);
            });
            let (mut a, mut b, mut c, mut last) = (0u8, 0u8, 0u8, 0.0);
            let cs3 = timer::time_per_call(|| unsafe {
                (api3.fmi3SetFloat64)(three.c, tau3.as_ptr(), 1, [0.1].as_ptr(), 1);
                (api3.fmi3DoStep)(three.c, t3, h, 1, &mut a, &mut b, &mut c, &mut last);
                (api3.fmi3GetFloat64)(three.c, outputs3.as_ptr(), 6, y.as_mut_ptr(), 6);
                t3 += h;
                black_box(&y);
            });

            let set3 = timer::time_per_call(|| unsafe {
                (api3.fmi3SetFloat64)(three.c, tau3.as_ptr(), 1, [0.1].as_ptr(), 1);
            });
            let step3 = timer::time_per_call(|| unsafe {
                (api3.fmi3DoStep)(three.c, t3, h, 1, &mut a, &mut b, &mut c, &mut last);
                t3 += h;
            });
            let get3 = timer::time_per_call(|| unsafe {
                (api3.fmi3GetFloat64)(three.c, outputs3.as_ptr(), 6, y.as_mut_ptr(), 6);
            });
            breakdown.push(format!(
                "{n:>3} {:>7} {:.0} / {:.0} / {:.0}",
                if control { "closed" } else { "open" },
                ns(set3),
                ns(step3),
                ns(get3)
            ));
            let (me2, _l) = lib.instantiate_me("bench-me2");
            assert_eq!(me2.set_integer(&[Var::NModes.vr()], &[n as i32]), OK);
            assert_eq!(
                me2.set_boolean(&[Var::ControlEnabled.vr()], &[i32::from(control)]),
                OK
            );
            assert_eq!(me2.initialize_me(), OK);
            let (me3, _l3) = lib3.instantiate_with(Kind::ModelExchange, false);
            assert_eq!(me3.configure_modes(n as u64), OK);
            assert_eq!(me3.set_bool(&[lib3.vr("control_enabled")], &[control]), OK);
            assert_eq!(me3.initialize(), OK);
            let nx3 = 2 * n + 4;
            unsafe { assert_eq!((me3.api().fmi3EnterContinuousTimeMode)(me3.c), OK) };
            let (x2, x3) = ([1e-3; NX2], vec![1e-3; nx3]);
            let (mut dx2, mut dx3) = ([0.0; NX2], vec![0.0; nx3]);
            let (mut s2, mut s3) = (0.0, 0.0);
            let (mapi2, mapi3) = (me2.api(), me3.api());
            let rhs2 = timer::time_per_call(|| unsafe {
                s2 += 1e-6;
                (mapi2.fmi2SetTime)(me2.c, s2);
                (mapi2.fmi2SetContinuousStates)(me2.c, x2.as_ptr(), NX2);
                (mapi2.fmi2GetDerivatives)(me2.c, dx2.as_mut_ptr(), NX2);
                black_box(&dx2);
            });
            let rhs3 = timer::time_per_call(|| unsafe {
                s3 += 1e-6;
                (mapi3.fmi3SetTime)(me3.c, s3);
                (mapi3.fmi3SetContinuousStates)(me3.c, x3.as_ptr(), nx3);
                (mapi3.fmi3GetContinuousStateDerivatives)(me3.c, dx3.as_mut_ptr(), nx3);
                black_box(&dx3);
            });
            println!(
                "{n:>3} {:>7} {:>12.1} {:>12.1} {:>7.2} {:>12.1} {:>12.1} {:>7.2}",
                if control { "closed" } else { "open" },
                ns(cs2),
                ns(cs3),
                ns(cs3) / ns(cs2),
                ns(rhs2),
                ns(rhs3),
                ns(rhs3) / ns(rhs2)
            );
        }
    }
    println!("FMI 3.0 set / step / get6 (ns), timed one by one:");
    for line in breakdown {
        println!("{line}");
    }
}

/// One right-hand side evaluation as an integrator makes it, at n_modes 2 and 20.
fn model_exchange(lib: &Library) {
    const NX: usize = 2 * beam::MAX_MODES + 4;
    println!();
    println!(
        "{:>3} {:>7} {:>16} {:>12} {:>7}",
        "N", "loop", "bare A x (ns)", "ABI (ns)", "ratio"
    );
    for n in [2usize, 20] {
        for control in [false, true] {
            let sys = BeamSystem::new(&Parameters {
                n_modes: n,
                control_enabled: control,
                ..beam::Parameters::RECOMMENDED
            })
            .unwrap();
            // The model's: the plant with the accelerometer's two states.
            let a = beam::plant::accelerometer::Accelerometer::default()
                .instrument(&sys.physical_system())
                .a;
            let z = nalgebra::DVector::from_element(a.nrows(), 1e-3);
            let mut dz = nalgebra::DVector::zeros(a.nrows());
            let bare = timer::time_per_call(|| {
                dz.gemv(1.0, &a, black_box(&z), 0.0);
                black_box(&dz);
            });
            let (inst, _log) = lib.instantiate_me("bench-me");
            assert_eq!(inst.set_integer(&[Var::NModes.vr()], &[n as i32]), OK);
            assert_eq!(
                inst.set_boolean(&[Var::ControlEnabled.vr()], &[i32::from(control)]),
                OK
            );
            assert_eq!(inst.initialize_me(), OK);
            let api = inst.api();
            let x = [1e-3; NX];
            let mut dx = [0.0; NX];
            let mut t = 0.0;
            let abi = timer::time_per_call(|| unsafe {
                t += 1e-6;
                (api.fmi2SetTime)(inst.c, t);
                (api.fmi2SetContinuousStates)(inst.c, x.as_ptr(), NX);
                (api.fmi2GetDerivatives)(inst.c, dx.as_mut_ptr(), NX);
                black_box(&dx);
            });
            let (b, m) = (bare.as_secs_f64() * 1e9, abi.as_secs_f64() * 1e9);
            println!(
                "{n:>3} {:>7} {b:>16.1} {m:>12.1} {:>7.2}",
                if control { "closed" } else { "open" },
                m / b
            );
        }
    }
}

/// The FMU-state calls through the C ABI, at n_modes 2 and 20.
fn fmu_states(lib: &Library) {
    println!();
    println!(
        "{:>3} {:>7} {:>10} {:>10} {:>10} {:>12} {:>14} {:>12}",
        "N", "loop", "bytes", "copy (ns)", "get (ns)", "set (ns)", "serialize (ns)", "deser. (ns)"
    );
    let ns = |d: std::time::Duration| d.as_secs_f64() * 1e9;
    for n in [2usize, 20] {
        for control in [false, true] {
            let (inst, _log) = lib.instantiate("bench-state");
            assert_eq!(inst.set_integer(&[Var::NModes.vr()], &[n as i32]), OK);
            assert_eq!(
                inst.set_boolean(&[Var::ControlEnabled.vr()], &[i32::from(control)]),
                OK
            );
            assert_eq!(inst.initialize(), OK);
            assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[0.1]), OK);
            for k in 0..10 {
                assert_eq!(inst.do_step_keeping_states(f64::from(k) * 0.003, 0.003), OK);
            }
            let api = inst.api();
            let (_, state) = inst.get_state();
            let bytes = inst.serialize(state.ptr).unwrap();
            let mut ptr = state.ptr;
            let get = timer::time_per_call(|| unsafe {
                assert_eq!((api.fmi2GetFMUstate)(inst.c, &mut ptr), OK);
            });
            let set = timer::time_per_call(|| unsafe {
                assert_eq!((api.fmi2SetFMUstate)(inst.c, state.ptr), OK);
            });
            let mut buffer = vec![0u8; bytes.len()];
            let serialize = timer::time_per_call(|| unsafe {
                let mut size = 0;
                (api.fmi2SerializedFMUstateSize)(inst.c, state.ptr, &mut size);
                (api.fmi2SerializeFMUstate)(inst.c, state.ptr, buffer.as_mut_ptr().cast(), size);
                black_box(&buffer);
            });
            let deserialize = timer::time_per_call(|| unsafe {
                (api.fmi2DeSerializeFMUstate)(inst.c, bytes.as_ptr().cast(), bytes.len(), &mut ptr);
            });
            let copy = timer::time_per_call(|| {
                buffer.copy_from_slice(black_box(&bytes));
                black_box(&buffer);
            });
            println!(
                "{n:>3} {:>7} {:>10} {:>10.0} {:>10.0} {:>12.0} {:>14.0} {:>12.0}",
                if control { "closed" } else { "open" },
                bytes.len(),
                ns(copy),
                ns(get),
                ns(set),
                ns(serialize),
                ns(deserialize)
            );
        }
    }
    println!("(deserialized into the instance that made it: its model is cloned; into an instance with other");
    println!(" parameters the model is rebuilt, as long as building one takes: see `cargo bench -p beam`)");
}
