//! FlexibleBeam's validity envelope through the C ABI (`shared/spec/system.md`,
//! "Validity of the linear model"): the step during which the beam first
//! leaves the linear model's range returns a warning and logs what, its
//! value and the limit, once per run; inside a long step too; in Model
//! Exchange at the completed integrator step; through FMI 3.0 as well. The
//! thesis experiment never warns.

use beam::{BeamSystem, Envelope, Parameters};
use flexible_beam::variables::Var;
use fmu_tests::harness3::{Kind, Library3};
use fmu_tests::{Instance, Library, OK, WARNING};

const H: f64 = 0.003;

/// An initialized instance with these Real values, n_modes and feedback.
fn configured<'a>(
    lib: &'a Library,
    reals: &[(u32, f64)],
    n_modes: i32,
    control: bool,
) -> (Instance<'a>, Box<fmu_tests::LogStore>) {
    let (inst, log) = lib.instantiate("envelope");
    for &(vr, v) in reals {
        assert_eq!(inst.set_real(&[vr], &[v]), OK);
    }
    assert_eq!(inst.set_integer(&[Var::NModes.vr()], &[n_modes]), OK);
    assert_eq!(
        inst.set_boolean(&[Var::ControlEnabled.vr()], &[i32::from(control)]),
        OK
    );
    assert_eq!(inst.initialize(), OK, "{:?}", inst.last_log());
    (inst, log)
}

#[test]
fn the_thesis_experiment_never_leaves_the_envelope() {
    // 0.1 N.m for two periods of the first mode, open and closed loop, at
    // every resolution and with a payload: θ̇_r ≤ 0.025 rad/s, u(L) ≤ 0.03 m.
    let lib = Library::load();
    for n_modes in [2, 8, 20] {
        for control in [false, true] {
            for tip_mass in [0.0, 0.5] {
                let reals = [(Var::TipMass.vr(), tip_mass), (Var::TauIn.vr(), 0.1)];
                let (inst, _log) = configured(&lib, &reals, n_modes, control);
                for k in 0..919 {
                    assert_eq!(
                        inst.do_step(f64::from(k) * H, H),
                        OK,
                        "{:?}",
                        inst.last_log()
                    );
                }
            }
        }
    }
}

#[test]
fn the_step_that_crosses_the_rate_limit_warns_once_naming_the_rate_and_the_limit() {
    // Open loop under 0.25 N.m the beam's angular momentum is τ t exactly,
    // so θ̇_r = τ t / J crosses ω_c1 / 4 at t* = J ω_c1 / (4 τ) = 11.7 s:
    // the step containing t* warns, the others do not. (The tip deflects by
    // 0.465 m per N.m quasi-statically, twice that at most in the
    // transient: 0.23 m, inside the 0.30 m limit; 0.4 N.m would pass it
    // first.)
    let tau = 0.25;
    let lib = Library::load();
    let (inst, log) = configured(&lib, &[(Var::TauIn.vr(), tau)], 2, false);
    let p = Parameters::RECOMMENDED;
    let envelope = Envelope::new(&p);
    let crossing = envelope.rate_limit * p.rigid_inertia() / tau;
    let mut warned = Vec::new();
    let mut saved = None;
    for k in 0..4500 {
        let t = f64::from(k) * H;
        if saved.is_none() && t + H > crossing - 0.1 {
            saved = Some(inst.get_state().1);
        }
        let s = inst.do_step(t, H);
        if s == WARNING {
            warned.push(t);
            let r = log.last().unwrap();
            assert_eq!(r.category, "logStatusWarning");
            assert!(
                r.message.contains("fmi2DoStep: the beam's rate")
                    && r.message
                        .contains(&format!("{:.6} rad/s", envelope.rate_limit))
                    && r.message.contains("once per run"),
                "{}",
                r.message
            );
        } else {
            assert_eq!(s, OK, "{:?}", log.last());
        }
    }
    assert_eq!(warned.len(), 1, "{warned:?}");
    assert!(
        warned[0] < crossing && crossing <= warned[0] + H,
        "{warned:?} {crossing}"
    );
    // An FMU state taken before the crossing restores the check: a master
    // that rolls back is told again.
    let state = saved.unwrap();
    assert_eq!(inst.set_state(state.ptr), OK);
    let mut again = 0;
    let mut t = (crossing / H - 0.1 / H).floor() * H;
    while t < crossing + 1.0 {
        if inst.do_step(t, H) == WARNING {
            again += 1;
        }
        t += H;
    }
    assert_eq!(again, 1);
}

#[test]
fn a_long_step_is_watched_inside() {
    // The closed loop under a reference r with a slow rigid pair (omega_r =
    // 0.1 rad/s): the beam's rate rises and falls back over a minute, gently
    // enough for the tip (a faster turn would bend this soft beam past the
    // limit first). One step of 80 s from rest ends with the rate far inside
    // the envelope, but it passed outside on the way: the step warns. The
    // beam core's run in steps of 10 ms gives the peak and the end.
    let p = Parameters {
        control_enabled: true,
        omega_r: 0.1,
        ..Parameters::RECOMMENDED
    };
    let core = BeamSystem::new(&p).unwrap();
    let envelope = Envelope::new(&p);
    let mut sim = core.simulator();
    let (mut peak, mut deflection) = (0.0f64, 0.0f64);
    let r = 0.01;
    for _ in 0..8000 {
        sim.step(r, 1e-2).unwrap();
        peak = peak.max(sim.output(beam::Output::BeamRate, r).abs());
        deflection = deflection.max(sim.output(beam::Output::TipDeflection, r).abs());
    }
    // r sized for a peak rate of 0.28 rad/s (the limit is 0.26; the
    // deflection then peaks at 0.28 m, inside its 0.30 m).
    let scale = 0.28 / peak;
    let end = (sim.output(beam::Output::BeamRate, r) * scale).abs();
    assert!(end < 0.1 * envelope.rate_limit, "{end}");
    assert!(
        deflection * scale < envelope.deflection_limit,
        "{}",
        deflection * scale
    );
    let lib = Library::load();
    let reals = [(Var::TauIn.vr(), r * scale), (Var::OmegaR.vr(), 0.1)];
    let (inst, log) = configured(&lib, &reals, 2, true);
    assert_eq!(inst.do_step(0.0, 80.0), WARNING, "{:?}", log.last());
    assert!(log.last().unwrap().message.contains("the beam's rate"));
    // The same run in steps of 3 ms warns once.
    let (inst, log) = configured(&lib, &reals, 2, true);
    let warned = (0..26667)
        .filter(|&k| inst.do_step(f64::from(k) * H, H) == WARNING)
        .count();
    assert_eq!(warned, 1, "{:?}", log.last());
}

#[test]
fn the_tip_deflection_limit_warns_too() {
    // A hub held by a large inertia, shaken at the hub-locked frequency
    // with a small torque: the rate stays tiny, the deflection grows at
    // resonance (Q = 1 / (2 zeta) = 50) past its limit.
    let lib = Library::load();
    let p = Parameters {
        hub_inertia: 1000.0,
        ..Parameters::RECOMMENDED
    };
    let envelope = Envelope::new(&p);
    let (inst, log) = configured(&lib, &[(Var::HubInertia.vr(), 1000.0)], 2, false);
    let mut warned = None;
    for k in 0..40000 {
        let t = f64::from(k) * H;
        let tau = 3.0 * (envelope.hub_locked_frequency * t).sin();
        assert_eq!(inst.set_real(&[Var::TauIn.vr()], &[tau]), OK);
        let s = inst.do_step(t, H);
        let (_, u) = inst.get_real(&[Var::TipDeflection.vr()]);
        if s == WARNING {
            warned = Some((t, u[0]));
            break;
        }
        assert_eq!(s, OK);
        assert!(u[0].abs() <= envelope.deflection_limit, "{t}: {}", u[0]);
    }
    let (t, u) = warned.expect("the deflection passed the limit");
    assert!(u.abs() > envelope.deflection_limit, "{t}: {u}");
    let m = log.last().unwrap().message;
    assert!(
        m.contains("the tip deflection u(L) = ")
            && m.contains(&format!("<= {:.6} m", envelope.deflection_limit)),
        "{m}"
    );
}

#[test]
fn model_exchange_warns_at_the_completed_integrator_step() {
    let lib = Library::load();
    let (inst, log) = lib.instantiate_me("me");
    assert_eq!(inst.initialize_me(), OK);
    let nx = 2 * beam::MAX_MODES + 4;
    let (_, mut x) = inst.continuous_states(nx);
    assert_eq!(inst.completed_integrator_step(), (OK, 0, 0));
    // The hub and beam turning together at 0.3 rad/s: θ̇_r = θ̇ = 0.3.
    x[1 + 2 * beam::MAX_MODES] = 0.3;
    assert_eq!(inst.set_continuous_states(&x), OK);
    assert_eq!(inst.completed_integrator_step(), (WARNING, 0, 0));
    let m = log.last().unwrap().message;
    assert!(
        m.contains("fmi2CompletedIntegratorStep: the beam's rate") && m.contains("0.300000"),
        "{m}"
    );
    // Once per run.
    assert_eq!(inst.completed_integrator_step(), (OK, 0, 0));
}

#[test]
fn fmi3_returns_fmi3_warning() {
    let lib = Library3::load(&fmu_tests::FLEXIBLE_BEAM);
    let (inst, log) = lib.instantiate(Kind::CoSimulation);
    assert_eq!(inst.initialize(), OK);
    assert_eq!(inst.set_f64(&[lib.vr("tau_in")], &[0.25]), OK);
    let mut statuses = Vec::new();
    for k in 0..4200 {
        statuses.push(inst.do_step(f64::from(k) * H, H).0);
    }
    assert_eq!(statuses.iter().filter(|&&s| s == WARNING).count(), 1);
    assert!(statuses.iter().all(|&s| s == OK || s == WARNING));
    assert!(log.contains("fmi3DoStep: the beam's rate"));
}
