//! The generated modelDescription.xml, read back, says what the variable table says.

use flexible_beam::variables::build_info;
use fmi_core::ModelInfo;

fn info() -> &'static ModelInfo {
    static INFO: std::sync::OnceLock<ModelInfo> = std::sync::OnceLock::new();
    INFO.get_or_init(build_info)
}
use fmi_core::{Causality, Initial, ScalarType, Value};
use model_description::schema::TypeElement;
use model_description::{from_xml, generate};

#[test]
fn generation_is_deterministic_and_the_guid_follows_the_content() {
    let a = generate(info()).unwrap();
    let b = generate(info()).unwrap();
    assert_eq!(a, b);
    let md = from_xml(&a).unwrap();
    assert_eq!(md.guid, info().guid());
    assert!(md.guid.starts_with('{') && md.guid.ends_with('}') && md.guid.len() == 38);
    // A changed interface gives another GUID.
    let mut changed = info().clone();
    changed.variables[0].description.push('!');
    assert_ne!(changed.guid(), info().guid());
}

/// Every scalar of the table, in order: (name, row, element).
fn scalars() -> Vec<(String, &'static fmi_core::Variable, usize)> {
    info()
        .variables
        .iter()
        .flat_map(|v| (0..v.size()).map(move |k| (v.element_name(k), v, k)))
        .collect()
}

#[test]
fn every_variable_reads_back_as_in_the_table() {
    let md = from_xml(&generate(info()).unwrap()).unwrap();
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.model_name, "FlexibleBeam");
    assert_eq!(md.co_simulation.model_identifier, "FlexibleBeam");
    assert!(md.co_simulation.can_handle_variable_communication_step_size);
    let me = md.model_exchange.as_ref().expect("a ModelExchange element");
    assert_eq!(me.model_identifier, "FlexibleBeam");
    assert!(me.provides_directional_derivative && me.can_get_and_set_fmu_state);
    assert!(me.can_serialize_fmu_state && me.completed_integrator_step_not_needed);
    // stick_slip, the hub friction's.
    assert_eq!(md.number_of_event_indicators, Some(1));
    let vars = &md.model_variables.variables;
    let scalars = scalars();
    // Arrays of the largest model: 20 frequencies, 20 amplitudes, rates and accelerations.
    assert_eq!(
        vars.len(),
        info().variables.len() + 4 * (beam::MAX_MODES - 1)
    );
    assert_eq!(vars.len(), scalars.len());
    let index_of = |name: &str| vars.iter().position(|v| v.name == name).map(|i| i + 1);
    for (x, (name, v, k)) in vars.iter().zip(&scalars) {
        assert_eq!(&x.name, name);
        // ModelVariables index = value reference + 1: references are dense.
        assert_eq!(x.value_reference, v.value_reference + *k as u32);
        let start = match (&x.value_type, v.scalar_type) {
            (TypeElement::Real(r), ScalarType::Float64) => {
                assert_eq!(r.unit, v.unit, "{name}");
                let nominal = match v.nominal.len() {
                    0 => None,
                    1 => Some(v.nominal[0]),
                    _ => Some(v.nominal[*k]),
                };
                assert_eq!(r.nominal, nominal, "{name}");
                r.start.map(Value::Float64)
            }
            (TypeElement::Integer(i), ScalarType::Int32) => {
                assert!(v.declared_type.is_none(), "{name}");
                i.start.map(Value::Int32)
            }
            (TypeElement::Enumeration(e), ScalarType::Int32) => {
                // An Enumeration names its declared type, whose items hold the start.
                assert_eq!(Some(&e.declared_type), v.declared_type.as_ref(), "{name}");
                let types = &md.type_definitions.as_ref().unwrap().types;
                let t = types.iter().find(|t| t.name == e.declared_type).unwrap();
                assert!(t.enumeration.items.iter().any(|i| Some(i.value) == e.start));
                e.start.map(Value::Int32)
            }
            (TypeElement::Boolean(b), ScalarType::Boolean) => b.start.map(Value::Boolean),
            other => panic!("{name}: type {other:?}"),
        };
        assert_eq!(start, v.start, "{name}");
        // FMI 2.0: inputs have a start and no initial; calculated values no start.
        if v.causality == Causality::Input {
            assert!(x.initial.is_none() && start.is_some());
        }
        if v.initial == Some(Initial::Calculated) {
            assert!(start.is_none());
        }
    }
    // The derivative attributes name the states, element by element.
    let derivative = |name: &str| match &vars[index_of(name).unwrap() - 1].value_type {
        TypeElement::Real(r) => r.derivative,
        _ => None,
    };
    assert_eq!(derivative("theta_dot"), index_of("theta"));
    assert_eq!(derivative("der(theta_dot)"), index_of("theta_dot"));
    for k in 1..=beam::MAX_MODES {
        assert_eq!(
            derivative(&format!("q_dot[{k}]")),
            index_of(&format!("q[{k}]"))
        );
        assert_eq!(
            derivative(&format!("der(q_dot[{k}])")),
            index_of(&format!("q_dot[{k}]"))
        );
    }
    // Nominal values scale the amplitudes: positive, decreasing with the mode.
    let nominal = |name: &str| match &vars[index_of(name).unwrap() - 1].value_type {
        TypeElement::Real(r) => r.nominal.unwrap(),
        _ => unreachable!(),
    };
    assert!(nominal("q[1]") > nominal("q[2]") && nominal("q[20]") > 0.0);
    let units = &md.unit_definitions.as_ref().unwrap().units;
    let nm = units
        .iter()
        .find(|u| u.name == "N.m")
        .unwrap()
        .base_unit
        .clone()
        .unwrap();
    assert_eq!((nm.kg, nm.m, nm.s), (Some(1), Some(2), Some(-2)));
    let exp = md.default_experiment.unwrap();
    assert!((exp.stop_time.unwrap() - 2.756).abs() < 1e-3 && exp.step_size == Some(0.003));
    // The basis's type: its items in order, the default the payload basis;
    // then the drive's.
    let types = md.type_definitions.unwrap().types;
    assert_eq!(types.len(), 2);
    let items: Vec<(&str, i32)> = types[0]
        .enumeration
        .items
        .iter()
        .map(|i| (i.name.as_str(), i.value))
        .collect();
    assert_eq!(
        items,
        [("clamped_free", 1), ("clamped_payload", 2), ("system", 3)]
    );
    let drive: Vec<(&str, i32)> = types[1]
        .enumeration
        .items
        .iter()
        .map(|i| (i.name.as_str(), i.value))
        .collect();
    assert_eq!(drive, [("torque", 1), ("motion", 2)]);
}

#[test]
fn model_structure_lists_outputs_derivatives_and_initial_unknowns_in_index_order() {
    let md = from_xml(&generate(info()).unwrap()).unwrap();
    let vars = &md.model_variables.variables;
    let index = |name: &str| {
        vars.iter()
            .position(|v| v.name == name)
            .unwrap_or_else(|| panic!("{name}"))
            + 1
    };
    let elements = |name: &str| -> Vec<usize> {
        (1..=beam::MAX_MODES)
            .map(|k| index(&format!("{name}[{k}]")))
            .collect()
    };
    let text = |mut idx: Vec<usize>| {
        idx.sort_unstable();
        idx.iter()
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    let (theta, theta_dot, tau_in) = (index("theta"), index("theta_dot"), index("tau_in"));
    let theta_ddot_in = index("theta_ddot_in");
    let q = elements("q");
    let q_dot = elements("q_dot");
    let mut states = vec![theta, theta_dot];
    states.extend(&q);
    states.extend(&q_dot);
    // The inputs: the torque, and the hub's acceleration of the motion drive.
    let mut everything = states.clone();
    everything.extend([tau_in, theta_ddot_in]);
    // The accelerometer's states, downstream of the plant: its reading and
    // the reading's rate.
    let (reading, reading_rate) = (index("tip_acceleration"), index("der(tip_acceleration)"));
    let measured = with_more(&everything, &[reading, reading_rate]);

    let outputs = md.model_structure.outputs.unwrap().unknowns;
    let names = [
        "tip_position",
        "tip_deflection",
        "theta",
        "theta_dot",
        "tau",
        "rigid_tip_position",
        "root_moment",
        "tip_acceleration",
        "gauge_moment",
        "beam_rate",
        "envelope",
    ];
    assert_eq!(
        outputs.iter().map(|u| u.index).collect::<Vec<_>>(),
        names.map(index).to_vec()
    );
    // What each output is a function of (section 2.2.8: the knowns are the
    // inputs and the continuous states).
    let with = |v: Vec<usize>, more: &[usize]| with_more(&v, more);
    let expected = [
        with(q.clone(), &[theta]),
        q.clone(),
        vec![theta],
        vec![theta_dot],
        everything.clone(),
        with(q.clone(), &[theta]),
        // The moments are the inertial loads: the accelerations, everything;
        // the accelerometer's reading is its filter's state.
        everything.clone(),
        vec![reading],
        everything.clone(),
        with(q_dot.clone(), &[theta_dot]),
        // The envelope: the tip's deflection and the beam's rate.
        with(with(q.clone(), &q_dot), &[theta_dot]),
    ];
    for (u, e) in outputs.iter().zip(expected) {
        assert_eq!(
            u.dependencies.as_deref(),
            Some(text(e).as_str()),
            "{}",
            u.index
        );
    }

    // Derivatives in the order of the state vector, θ, q, q̇, θ̇.
    let derivatives = md.model_structure.derivatives.unwrap().unknowns;
    let der_q_dot: Vec<usize> = (1..=beam::MAX_MODES)
        .map(|k| index(&format!("der(q_dot[{k}])")))
        .collect();
    let mut order = vec![theta_dot];
    order.extend(&q_dot);
    order.extend(&der_q_dot);
    order.push(index("der(theta_dot)"));
    order.extend([reading_rate, index("der(tip_acceleration,2)")]);
    assert_eq!(
        derivatives.iter().map(|u| u.index).collect::<Vec<_>>(),
        order
    );
    for u in &derivatives {
        let e = if u.index == theta_dot {
            vec![theta_dot]
        } else if u.index == reading_rate {
            vec![reading_rate]
        } else if u.index == index("der(tip_acceleration,2)") {
            // ä_m = ω² (a − a_m) − 2ζω ȧ_m: the acceleration and the filter.
            measured.clone()
        } else if let Some(k) = q_dot.iter().position(|&i| i == u.index) {
            // der(q[k]) = q_dot[k].
            vec![q_dot[k]]
        } else {
            everything.clone()
        };
        assert_eq!(
            u.dependencies.as_deref(),
            Some(text(e).as_str()),
            "{}",
            u.index
        );
    }

    // Initial unknowns (section 2.2.8): outputs, calculated parameters,
    // states and derivatives with initial calculated, in index order.
    let initial = md.model_structure.initial_unknowns.unwrap().unknowns;
    let mut expected: Vec<usize> = names.map(index).to_vec();
    expected.extend(["rate_limit", "deflection_limit"].map(index));
    expected.extend(elements("omega"));
    expected.extend(&q);
    expected.extend(&q_dot);
    expected.extend(&der_q_dot);
    expected.push(index("der(theta_dot)"));
    expected.extend([reading_rate, index("der(tip_acceleration,2)")]);
    expected.sort_unstable();
    assert_eq!(
        initial.iter().map(|u| u.index).collect::<Vec<_>>(),
        expected
    );
    // At rest, the values that move depend on the drive, its input and
    // the inertia.
    let inertial: Vec<usize> = ["L", "rho", "tip_mass", "hub_inertia", "n_modes", "basis"]
        .map(index)
        .to_vec();
    let driven = with(inertial.clone(), &[tau_in, theta_ddot_in, index("drive")]);
    let structural = with(inertial.clone(), &[index("EI")]);
    for u in &initial {
        let e = if u.index == index("tau")
            || u.index == index("root_moment")
            || der_q_dot.contains(&u.index)
            || u.index == index("der(theta_dot)")
        {
            driven.clone()
        } else if u.index == index("gauge_moment") {
            with(driven.clone(), &[index("gauge_position")])
        } else if u.index == index("der(tip_acceleration,2)") {
            // At rest ω² a: the acceleration's and the cut-off.
            with(driven.clone(), &[index("accelerometer_bandwidth")])
        } else if elements("omega").contains(&u.index) {
            structural.clone()
        } else if u.index == index("rate_limit") {
            ["L", "EI", "rho", "tip_mass"].map(index).to_vec()
        } else if u.index == index("deflection_limit") {
            ["L", "rho", "tip_mass"].map(index).to_vec()
        } else {
            vec![]
        };
        assert_eq!(
            u.dependencies.as_deref(),
            Some(text(e).as_str()),
            "{}",
            u.index
        );
    }
}

#[test]
fn an_inconsistent_table_is_refused() {
    let mut bad = info().clone();
    bad.variables[1].value_reference = bad.variables[0].value_reference;
    assert!(generate(&bad)
        .unwrap_err()
        .to_string()
        .contains("value reference out of order"));
    let mut bad = info().clone();
    let i = bad.index_of("tau_in").unwrap();
    bad.variables[i].start = None;
    assert!(generate(&bad).is_err(), "an input needs a start value");
    let mut bad = info().clone();
    let i = bad.index_of("tip_position").unwrap();
    bad.variables[i].variability = fmi_core::Variability::Tunable;
    assert!(generate(&bad).is_err(), "an output cannot be tunable");
    let mut bad = info().clone();
    let i = bad.index_of("tau_in").unwrap();
    bad.variables[i].scalar_type = fmi_core::ScalarType::Int32;
    bad.variables[i].start = Some(fmi_core::Value::Int32(0));
    assert!(generate(&bad).is_err(), "an Int32 cannot be continuous");
    // Arrays, states and derivatives: what the table says must fit.
    let refused = |bad: &ModelInfo, why: &str| {
        let e = generate(bad).unwrap_err().to_string();
        assert!(e.contains(why), "{e} should say {why}");
    };
    let row = |name: &str| info().index_of(name).unwrap();
    let vr = |name: &str| info().variables[row(name)].value_reference;
    let mut bad = info().clone();
    bad.variables[row("der(theta_dot)")].derivative = Some(vr("L"));
    refused(
        &bad,
        "not a continuous output or local of its type and size",
    );
    let mut bad = info().clone();
    bad.variables[row("der(q_dot)")].derivative = Some(vr("theta"));
    refused(
        &bad,
        "not a continuous output or local of its type and size",
    );
    let mut bad = info().clone();
    bad.variables[row("q")].dimension.as_mut().unwrap().length = vr("L");
    refused(&bad, "is not an Integer parameter");
    let mut bad = info().clone();
    bad.variables[row("q")].nominal.pop();
    refused(&bad, "nominals: one, or one per element");
    let mut bad = info().clone();
    bad.variables[row("q")].nominal[3] = -1.0;
    refused(&bad, "not finite and > 0");
    let mut bad = info().clone();
    bad.variables[row("theta_dot")].dependencies = vec![fmi_core::Dependency::Element(vr("q"))];
    refused(&bad, "element by element on q, of another size");
    let mut bad = info().clone();
    bad.variables[row("tau")].dependencies = fmi_core::on(&[12345]);
    refused(&bad, "depends on unknown value reference 12345");
    let mut bad = info().clone();
    let i = bad.index_of("n_modes").unwrap();
    bad.variables[i].variability = fmi_core::Variability::Continuous;
    assert!(generate(&bad)
        .unwrap_err()
        .to_string()
        .contains("continuous"));
}

/// A model without units writes no `<UnitDefinitions>`: both schemas ask
/// for at least one `<Unit>` in it (fmpy's validation refuses an empty one).
#[test]
fn a_model_without_units_has_no_unit_definitions() {
    let mut unitless = info().clone();
    unitless.units.clear();
    for v in &mut unitless.variables {
        v.unit = None;
    }
    let v2 = generate(&unitless).unwrap();
    assert!(!v2.contains("UnitDefinitions"), "{v2}");
    let table = fmi_core::ModelTable::new(unitless);
    let v3 = model_description::v3::generate(&table).unwrap();
    assert!(!v3.contains("UnitDefinitions"), "{v3}");
    // With units, both declare them.
    assert!(generate(info()).unwrap().contains("<UnitDefinitions>"));
}

/// `v` followed by `more`.
fn with_more(v: &[usize], more: &[usize]) -> Vec<usize> {
    let mut v = v.to_vec();
    v.extend(more);
    v
}
