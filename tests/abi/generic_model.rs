//! The layer serves any model: a toy integrator y = ∫ gain·u dt, driven through
//! the generic C-ABI functions. Its `explode` parameter makes the model panic,
//! which the boundary must turn into fmi2Error with a message, leaving an
//! instance that can be reset.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::sync::Mutex;

use fmi2::ffi::{self, CallbackFunctions};
use fmi2::{
    Capabilities, Causality, InfoCell, Initial, Model, ModelInfo, ScalarType, Value,
    ValueReference, Values, Variability, Variable,
};

const GAIN: ValueReference = 0;
const EXPLODE: ValueReference = 1;
const U: ValueReference = 2;
const Y: ValueReference = 3;

#[derive(Clone)]
struct Integrator {
    y: f64,
    time: f64,
}

static INFO: InfoCell = InfoCell::new();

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
    fn info_cell() -> &'static InfoCell {
        &INFO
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
                    Causality::Parameter,
                    Variability::Fixed,
                    Some(Initial::Exact),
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

    fn do_step(&mut self, values: &Values, h: f64) -> Result<(), String> {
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

static MESSAGES: Mutex<Vec<String>> = Mutex::new(Vec::new());

/// Receives the "%s" message as its sixth argument (see tests/abi/harness.rs).
unsafe extern "C" fn logger(
    _env: *mut c_void,
    _name: *const c_char,
    _status: c_int,
    _cat: *const c_char,
    _fmt: *const c_char,
    msg: *const c_char,
) {
    MESSAGES
        .lock()
        .unwrap()
        .push(CStr::from_ptr(msg).to_string_lossy().into_owned());
}

fn last_message() -> String {
    MESSAGES.lock().unwrap().last().cloned().unwrap_or_default()
}

#[test]
fn a_second_model_is_served_and_its_panic_is_contained() {
    type Logger = unsafe extern "C" fn(
        *mut c_void,
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const c_char,
    );
    let callbacks = CallbackFunctions {
        // SAFETY: the layer calls the logger with exactly six arguments ("%s" and the message).
        logger: Some(unsafe { std::mem::transmute::<Logger, ffi::CallbackLogger>(logger) }),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    let guid = std::ffi::CString::new(Integrator::info().guid()).unwrap();
    let ok = fmi2::Status::Ok as c_int;
    let err = fmi2::Status::Error as c_int;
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
        let mut y = [0.0];
        assert_eq!(
            ffi::get_real::<Integrator>(c, [Y].as_ptr(), 1, y.as_mut_ptr()),
            ok
        );
        assert_eq!(y[0], 3.0, "2 · 3 · 0.5");

        // A panic inside the model is caught at the boundary.
        assert_eq!(ffi::reset::<Integrator>(c), ok);
        assert_eq!(
            ffi::set_boolean::<Integrator>(c, [EXPLODE].as_ptr(), 1, [1].as_ptr()),
            ok
        );
        assert_eq!(ffi::enter_initialization_mode::<Integrator>(c), ok);
        assert_eq!(ffi::exit_initialization_mode::<Integrator>(c), ok);
        let hook = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {})); // keep the test output quiet
        let status = ffi::do_step::<Integrator>(c, 0.0, 0.5, 0);
        std::panic::set_hook(hook);
        assert_eq!(status, err);
        assert!(
            last_message().contains("fmi2DoStep: internal error (panic): the integrator exploded"),
            "{}",
            last_message()
        );
        // The instance is in the error state: no more steps, but reset works.
        assert_eq!(ffi::do_step::<Integrator>(c, 0.0, 0.5, 0), err);
        assert!(last_message().contains("state error"));
        assert_eq!(ffi::reset::<Integrator>(c), ok);
        assert_eq!(ffi::enter_initialization_mode::<Integrator>(c), ok);
        assert_eq!(ffi::exit_initialization_mode::<Integrator>(c), ok);
        assert_eq!(ffi::do_step::<Integrator>(c, 0.0, 0.5, 0), ok);
        ffi::free_instance::<Integrator>(c);
    }
}
