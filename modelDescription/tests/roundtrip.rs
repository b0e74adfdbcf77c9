//! The generated modelDescription.xml, read back, says what the variable table says.

use flexible_beam::variables::build_info;
use fmi2::ModelInfo;

fn info() -> &'static ModelInfo {
    static INFO: std::sync::OnceLock<ModelInfo> = std::sync::OnceLock::new();
    INFO.get_or_init(build_info)
}
use fmi2::{Causality, Initial, ScalarType, Value};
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

#[test]
fn every_variable_reads_back_as_in_the_table() {
    let md = from_xml(&generate(info()).unwrap()).unwrap();
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.model_name, "FlexibleBeam");
    assert_eq!(md.co_simulation.model_identifier, "FlexibleBeam");
    assert!(md.co_simulation.can_handle_variable_communication_step_size);
    let vars = &md.model_variables.variables;
    assert_eq!(vars.len(), info().variables.len());
    for (x, v) in vars.iter().zip(&info().variables) {
        assert_eq!(x.name, v.name);
        assert_eq!(x.value_reference, v.value_reference);
        let start = match (&x.value_type, v.scalar_type) {
            (TypeElement::Real(r), ScalarType::Real) => {
                assert_eq!(r.unit, v.unit, "{}", v.name);
                r.start.map(Value::Real)
            }
            (TypeElement::Integer(i), ScalarType::Integer) => i.start.map(Value::Integer),
            (TypeElement::Boolean(b), ScalarType::Boolean) => b.start.map(Value::Boolean),
            other => panic!("{}: type {other:?}", v.name),
        };
        assert_eq!(start, v.start, "{}", v.name);
        // FMI 2.0: inputs have a start and no initial; calculated values no start.
        if v.causality == Causality::Input {
            assert!(x.initial.is_none() && start.is_some());
        }
        if v.initial == Some(Initial::Calculated) {
            assert!(start.is_none());
        }
    }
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
}

#[test]
fn model_structure_lists_outputs_and_initial_unknowns_in_index_order() {
    let md = from_xml(&generate(info()).unwrap()).unwrap();
    let vars = &md.model_variables.variables;
    let index = |name: &str| vars.iter().position(|v| v.name == name).unwrap() + 1;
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
    ];
    assert_eq!(
        outputs.iter().map(|u| u.index).collect::<Vec<_>>(),
        names.map(index).to_vec()
    );
    for u in &outputs {
        // τ = tau_in − K x and the tip acceleration see the input directly.
        let expected = if u.index == index("tau") || u.index == index("tip_acceleration") {
            index("tau_in").to_string()
        } else {
            String::new()
        };
        assert_eq!(u.dependencies.as_deref(), Some(expected.as_str()));
    }
    let initial = md.model_structure.initial_unknowns.unwrap().unknowns;
    let mut expected: Vec<usize> = names.map(index).to_vec();
    expected.extend([index("omega[1]"), index("omega[2]")]);
    assert_eq!(
        initial.iter().map(|u| u.index).collect::<Vec<_>>(),
        expected
    );
    assert!(initial.windows(2).all(|w| w[0].index < w[1].index));
}

#[test]
fn an_inconsistent_table_is_refused() {
    let mut bad = info().clone();
    bad.variables[1].value_reference = bad.variables[0].value_reference;
    assert!(generate(&bad)
        .unwrap_err()
        .to_string()
        .contains("duplicate value reference"));
    let mut bad = info().clone();
    let i = bad.index_of("tau_in").unwrap();
    bad.variables[i].start = None;
    assert!(generate(&bad).is_err(), "an input needs a start value");
    let mut bad = info().clone();
    let i = bad.index_of("L").unwrap();
    bad.variables[i].variability = fmi2::Variability::Tunable;
    assert!(
        generate(&bad).is_err(),
        "tunable parameters are not served (yet)"
    );
    let mut bad = info().clone();
    let i = bad.index_of("n_modes").unwrap();
    bad.variables[i].variability = fmi2::Variability::Continuous;
    assert!(generate(&bad)
        .unwrap_err()
        .to_string()
        .contains("continuous"));
}
