//! The layer serves any model: a toy integrator y = ∫ gain·u dt, driven through
//! the generic C-ABI functions of the layer (linked into this test, not a
//! cdylib). Its `explode` input makes the model panic in a step, which the
//! boundary must turn into fmi2Error with a message: the instance is then in
//! the error state, reached from a running model, and fmi2SetFMUstate with a
//! state taken before (FMI 2.0 section 2.1.3) or fmi2Reset lead on.

use std::ffi::c_int;

use fmi2::ffi::{self, CallbackFunctions, FmuState};
use fmi2::{
    Capabilities, Causality, Initial, Model, ModelInfo, ScalarType, StepError, TableCell, Value,
    ValueReference, Values, Variability, Variable,
};
use fmu_tests::LogStore;

const GAIN: ValueReference = 0;
const EXPLODE: ValueReference = 1;
const U: ValueReference = 2;
const Y: ValueReference = 3;

#[derive(Clone)]
struct Integrator {
    y: f64,
    time: f64,
}

static TABLE: TableCell = TableCell::new();

fn var(
    name: &str,
    vr: ValueReference,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    scalar_type: ScalarType,
    start: Option<Value>,
) -> Variable {
    Variable {
        name: name.into(),
        value_reference: vr,
        description: String::new(),
        causality,
        variability,
        initial,
        scalar_type,
        start,
        unit: None,
        min: None,
        max: None,
        output_dependencies: vec![],
        initial_dependencies: vec![],
    }
}

impl Model for Integrator {
    fn cell() -> &'static TableCell {
        &TABLE
    }

    fn build_info() -> ModelInfo {
        ModelInfo {
            model_name: "Integrator".into(),
            model_identifier: "Integrator".into(),
            description: "y' = gain u".into(),
            version: "1".into(),
            generation_tool: "test".into(),
            units: vec![],
            default_experiment: None,
            capabilities: Capabilities::default(),
            variables: vec![
                var(
                    "gain",
                    GAIN,
                    Causality::Parameter,
                    Variability::Fixed,
                    Some(Initial::Exact),
                    ScalarType::Real,
                    Some(Value::Real(2.0)),
                ),
                var(
                    "explode",
                    EXPLODE,
                    Causality::Input,
                    Variability::Discrete,
                    None,
                    ScalarType::Boolean,
                    Some(Value::Boolean(false)),
                ),
                var(
                    "u",
                    U,
                    Causality::Input,
                    Variability::Continuous,
                    None,
                    ScalarType::Real,
                    Some(Value::Real(0.0)),
                ),
                var(
                    "y",
                    Y,
                    Causality::Output,
                    Variability::Continuous,
                    Some(Initial::Calculated),
                    ScalarType::Real,
                    None,
                ),
            ],
        }
    }

    fn build(values: &Values, start_time: f64) -> Result<Self, String> {
        if values.real(GAIN) < 0.0 {
            return Err(format!(
                "parameter gain = {} is out of range: allowed >= 0",
                values.real(GAIN)
            ));
        }
        Ok(Integrator {
            y: 0.0,
            time: start_time,
        })
    }

    fn compute(&self, _vr: ValueReference, _values: &Values) -> Result<Value, String> {
        Ok(Value::Real(self.y))
    }

    fn do_step(&mut self, values: &Values, h: f64) -> Result<(), StepError> {
        if values.boolean(EXPLODE) {
            panic!("the integrator exploded");
        }
        self.y += values.real(GAIN) * values.real(U) * h;
        self.time += h;
        Ok(())
    }

    fn export_state(&self) -> Vec<f64> {
        vec![self.time, self.y]
    }

    fn import_state(&mut self, state: &[f64]) -> Result<(), String> {
        match state {
            [t, y] => {
                (self.time, self.y) = (*t, *y);
                Ok(())
            }
            _ => Err("two entries expected".into()),
        }
    }

    fn partial_derivative(
        &self,
        _unknown: ValueReference,
        _known: ValueReference,
    ) -> Result<f64, String> {
        Ok(0.0)
    }
}

fn last_message(log: &LogStore) -> String {
    log.last().map(|r| r.message).unwrap_or_default()
}

#[test]
fn a_second_model_is_served_and_its_panic_is_contained() {
    let log = Box::<LogStore>::default();
    let callbacks = CallbackFunctions {
        logger: Some(fmu_tests::logger()),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: &*log as *const LogStore as *mut std::ffi::c_void,
    };
    let guid = std::ffi::CString::new(Integrator::table().guid()).unwrap();
    let ok = fmi2::Status::Ok as c_int;
    let err = fmi2::Status::Error as c_int;
    let y = |c| {
        let mut y = [f64::NAN];
        let s = unsafe { ffi::get_real::<Integrator>(c, [Y].as_ptr(), 1, y.as_mut_ptr()) };
        assert_eq!(s, ok);
        y[0]
    };
    unsafe {
        let c = ffi::instantiate::<Integrator>(
            c"toy".as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(
            ffi::set_real::<Integrator>(c, [U].as_ptr(), 1, [3.0].as_ptr()),
            ok
        );
        assert_eq!(ffi::enter_initialization_mode::<Integrator>(c), ok);
        assert_eq!(ffi::exit_initialization_mode::<Integrator>(c), ok);
        assert_eq!(ffi::do_step::<Integrator>(c, 0.0, 0.5, 0), ok);
        assert_eq!(y(c), 3.0, "2 · 3 · 0.5");
        let mut saved: FmuState = std::ptr::null_mut();
        assert_eq!(ffi::get_fmu_state::<Integrator>(c, &mut saved), ok);
        assert_eq!(ffi::do_step::<Integrator>(c, 0.5, 0.5, 0), ok);
        let continued = y(c);

        // A panic inside the running model is caught at the boundary.
        assert_eq!(
            ffi::set_boolean::<Integrator>(c, [EXPLODE].as_ptr(), 1, [1].as_ptr()),
            ok
        );
        let hook = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {})); // keep the test output quiet
        let status = ffi::do_step::<Integrator>(c, 1.0, 0.5, 0);
        std::panic::set_hook(hook);
        assert_eq!(status, err);
        assert!(
            last_message(&log)
                .contains("fmi2DoStep: internal error (panic): the integrator exploded"),
            "{}",
            last_message(&log)
        );
        // The instance is in the error state: no more steps ...
        assert_eq!(ffi::do_step::<Integrator>(c, 1.0, 0.5, 0), err);
        assert!(
            last_message(&log).contains("state error"),
            "{}",
            last_message(&log)
        );
        // ... but values can be read for debugging, and a state taken before
        // restarts the run (section 2.1.3), bit-identically.
        assert_eq!(y(c), continued);
        assert_eq!(ffi::set_fmu_state::<Integrator>(c, saved), ok);
        assert_eq!(ffi::do_step::<Integrator>(c, 0.5, 0.5, 0), ok);
        assert_eq!(y(c), continued);
        // fmi2Reset leads on as well.
        assert_eq!(ffi::reset::<Integrator>(c), ok);
        assert_eq!(ffi::enter_initialization_mode::<Integrator>(c), ok);
        assert_eq!(ffi::exit_initialization_mode::<Integrator>(c), ok);
        assert_eq!(ffi::do_step::<Integrator>(c, 0.0, 0.5, 0), ok);
        // The outstanding state is freed with the instance (valgrind checks it).
        ffi::free_instance::<Integrator>(c);
    }
}
