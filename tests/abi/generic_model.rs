//! The layer serves any model: a toy integrator y = ∫ gain·u dt, driven through
//! the generic C-ABI functions of the layer (linked into this test, not a
//! cdylib). Its `explode` input makes the model panic in a step, which the
//! boundary must turn into fmi2Error with a message: the instance is then in
//! the error state, reached from a running model, and fmi2SetFMUstate with a
//! state taken before (FMI 2.0 section 2.1.3) or fmi2Reset lead on. The
//! step in which y first passes 10 is taken with a warning the model
//! reports: fmi2Warning, logged, and the run goes on.

use std::ffi::c_int;

use fmi2::ffi::{self, CallbackFunctions, FmuState};
use fmi_core::{
    Capabilities, Causality, Context, Element, Initial, Model, ModelInfo, ScalarType, StepError,
    StepOutcome, TableCell, Value, ValueReference, Values, Variability, Variable,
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
    /// Whether y has passed 10 (reported once).
    warned: bool,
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
        nominal: vec![],
        structural: false,
        dimension: None,
        derivative: None,
        dependencies: vec![],
        initial_dependencies: vec![],
        declared_type: None,
        aliases: vec![],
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
            enumerations: vec![],
            event_indicators: vec![],
            fixed_internal_step: None,
            variables: vec![
                var(
                    "gain",
                    GAIN,
                    Causality::Parameter,
                    Variability::Fixed,
                    Some(Initial::Exact),
                    ScalarType::Float64,
                    Some(Value::Float64(2.0)),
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
                    ScalarType::Float64,
                    Some(Value::Float64(0.0)),
                ),
                var(
                    "y",
                    Y,
                    Causality::Output,
                    Variability::Continuous,
                    Some(Initial::Calculated),
                    ScalarType::Float64,
                    None,
                ),
            ],
        }
    }

    fn build(values: &Values, context: &Context) -> Result<Self, String> {
        let start_time = context.start_time;
        if values.real(GAIN) < 0.0 {
            return Err(format!(
                "parameter gain = {} is out of range: allowed >= 0",
                values.real(GAIN)
            ));
        }
        Ok(Integrator {
            y: 0.0,
            time: start_time,
            warned: false,
        })
    }

    fn compute(&self, _variable: Element, _values: &Values) -> Result<Value, String> {
        Ok(Value::Float64(self.y))
    }

    fn do_step(&mut self, values: &mut Values, h: f64) -> Result<StepOutcome, StepError> {
        if values.boolean(EXPLODE) {
            panic!("the integrator exploded");
        }
        self.y += values.real(GAIN) * values.real(U) * h;
        self.time += h;
        if self.y.abs() > 10.0 && !self.warned {
            self.warned = true;
            return Ok(StepOutcome::warning(format!("y = {} passed 10", self.y)));
        }
        Ok(StepOutcome::OK)
    }

    fn export_state(&self) -> Vec<f64> {
        vec![self.time, self.y, f64::from(u8::from(self.warned))]
    }

    fn import_state(&mut self, state: &[f64]) -> Result<(), String> {
        match state {
            [t, y, w] => {
                (self.time, self.y, self.warned) = (*t, *y, *w == 1.0);
                Ok(())
            }
            _ => Err("three entries expected".into()),
        }
    }

    fn partial_derivative(
        &self,
        _unknown: Element,
        _known: Element,
        _values: &Values,
    ) -> Result<f64, String> {
        Ok(0.0)
    }
}

/// The importer's callbacks, logging into `log`.
fn callbacks(log: &LogStore) -> CallbackFunctions {
    CallbackFunctions {
        logger: Some(fmu_tests::logger()),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: log as *const LogStore as *mut std::ffi::c_void,
    }
}

/// fmi2Instantiate of model `M` with its own GUID, without logging calls.
unsafe fn instantiate<M: Model>(
    name: &std::ffi::CStr,
    fmu_type: c_int,
    callbacks: &CallbackFunctions,
) -> ffi::Component {
    let guid = std::ffi::CString::new(M::table().guid()).unwrap();
    ffi::instantiate::<M>(
        name.as_ptr(),
        fmu_type,
        guid.as_ptr(),
        std::ptr::null(),
        callbacks,
        0,
        0,
    )
}

fn last_message(log: &LogStore) -> String {
    log.last().map(|r| r.message).unwrap_or_default()
}

#[test]
fn a_second_model_is_served_and_its_panic_is_contained() {
    let log = Box::<LogStore>::default();
    let callbacks = callbacks(&log);
    let ok = fmi_core::Status::Ok as c_int;
    let err = fmi_core::Status::Error as c_int;
    let y = |c| {
        let mut y = [f64::NAN];
        let s = unsafe { ffi::get_real::<Integrator>(c, [Y].as_ptr(), 1, y.as_mut_ptr()) };
        assert_eq!(s, ok);
        y[0]
    };
    unsafe {
        let c = instantiate::<Integrator>(c"toy", 1, &callbacks);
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

#[test]
fn a_step_the_model_reports_on_returns_a_warning_and_the_run_goes_on() {
    let log = Box::<LogStore>::default();
    let callbacks = callbacks(&log);
    let ok = fmi_core::Status::Ok as c_int;
    let warning = fmi_core::Status::Warning as c_int;
    unsafe {
        let c = instantiate::<Integrator>(c"toy", 1, &callbacks);
        assert_eq!(
            ffi::set_real::<Integrator>(c, [U].as_ptr(), 1, [3.0].as_ptr()),
            ok
        );
        assert_eq!(ffi::enter_initialization_mode::<Integrator>(c), ok);
        assert_eq!(ffi::exit_initialization_mode::<Integrator>(c), ok);
        // y = 6 t: it passes 10 in the step from 1.5 to 2.
        let mut saved: FmuState = std::ptr::null_mut();
        for k in 0..3 {
            assert_eq!(
                ffi::do_step::<Integrator>(c, 0.5 * f64::from(k), 0.5, 0),
                ok
            );
        }
        assert_eq!(ffi::get_fmu_state::<Integrator>(c, &mut saved), ok);
        assert_eq!(ffi::do_step::<Integrator>(c, 1.5, 0.5, 0), warning);
        let record = log.last().unwrap();
        assert_eq!(record.status, warning);
        assert_eq!(record.category, "logStatusWarning");
        assert!(
            record.message.contains("fmi2DoStep") && record.message.contains("y = 12 passed 10"),
            "{}",
            record.message
        );
        // The step was taken (stepComplete): the run goes on, and the model
        // reports once.
        // fmi2LastSuccessfulTime (kind 2): the step's end.
        let mut last = f64::NAN;
        assert_eq!(ffi::get_real_status::<Integrator>(c, 2, &mut last), ok);
        assert_eq!(last, 2.0);
        assert_eq!(ffi::do_step::<Integrator>(c, 2.0, 0.5, 0), ok);
        // A state taken before the step restores the report.
        assert_eq!(ffi::set_fmu_state::<Integrator>(c, saved), ok);
        assert_eq!(ffi::do_step::<Integrator>(c, 1.5, 0.5, 0), warning);
        ffi::free_instance::<Integrator>(c);
    }
}

/// A second model, served for Model Exchange too: x' = −k x + u, y = x, with
/// the state, its derivative, a nominal and the dependencies declared in the
/// table; nothing of it is FlexibleBeam's.
#[derive(Clone)]
struct Decay {
    k: f64,
    x: f64,
}

static DECAY_TABLE: TableCell = TableCell::new();

fmi_core::variables! {
    enum D {
        K => Variable::parameter("k", 2.0, "Rate"),
        U => Variable::input("u", 0.0, "Input"),
        X => Variable::local("x", "State").nominal(vec![0.5]),
        DerX => Variable::local("der(x)", "Its derivative").derivative_of(D::X.vr())
            .depends_on(fmi_core::on(&[D::X.vr(), D::U.vr()])).initially(fmi_core::on(&[D::U.vr()])),
        Y => Variable::output("y", "Output").depends_on(fmi_core::on(&[D::X.vr()])),
    }
}

impl Model for Decay {
    fn cell() -> &'static TableCell {
        &DECAY_TABLE
    }

    fn build_info() -> ModelInfo {
        ModelInfo {
            model_name: "Decay".into(),
            model_identifier: "Decay".into(),
            description: "x' = -k x + u".into(),
            version: "1".into(),
            generation_tool: "test".into(),
            units: vec![],
            default_experiment: None,
            capabilities: Capabilities {
                model_exchange: true,
                directional_derivative: true,
                ..Capabilities::default()
            },
            enumerations: vec![],
            event_indicators: vec![],
            fixed_internal_step: None,
            variables: D::rows(),
        }
    }

    fn build(values: &Values, _context: &Context) -> Result<Self, String> {
        Ok(Decay {
            k: values.real(D::K.vr()),
            x: 0.0,
        })
    }

    fn compute(&self, (vr, _): Element, values: &Values) -> Result<Value, String> {
        match D::from_vr(vr) {
            Some(D::X | D::Y) => Ok(Value::Float64(self.x)),
            Some(D::DerX) => Ok(Value::Float64(-self.k * self.x + values.real(D::U.vr()))),
            _ => Err(format!("{vr} is not computed")),
        }
    }

    fn do_step(&mut self, values: &mut Values, h: f64) -> Result<StepOutcome, StepError> {
        let u = values.real(D::U.vr());
        let e = (-self.k * h).exp();
        self.x = e * self.x + (1.0 - e) * u / self.k;
        Ok(StepOutcome::OK)
    }

    fn export_state(&self) -> Vec<f64> {
        vec![self.x]
    }

    fn import_state(&mut self, state: &[f64]) -> Result<(), String> {
        self.x = *state.first().ok_or("one entry expected")?;
        Ok(())
    }

    fn partial_derivative(
        &self,
        (unknown, _): Element,
        (known, _): Element,
        _values: &Values,
    ) -> Result<f64, String> {
        match (D::from_vr(unknown), D::from_vr(known)) {
            (Some(D::DerX), Some(D::X)) => Ok(-self.k),
            (Some(D::DerX), Some(D::U)) | (Some(D::Y), Some(D::X)) => Ok(1.0),
            (Some(D::Y), Some(D::U)) => Ok(0.0),
            _ => Err("not a pair of this model".into()),
        }
    }

    fn continuous_states(&self, _values: &Values, x: &mut [f64]) {
        x[0] = self.x;
    }

    fn set_continuous_states(&mut self, _values: &mut Values, x: &[f64]) {
        self.x = x[0];
    }

    fn derivatives(&self, values: &Values, dx: &mut [f64]) {
        dx[0] = -self.k * self.x + values.real(D::U.vr());
    }
}

#[test]
fn the_layer_serves_model_exchange_for_any_model_that_declares_states() {
    let log = Box::<LogStore>::default();
    let callbacks = callbacks(&log);
    let ok = fmi_core::Status::Ok as c_int;
    let err = fmi_core::Status::Error as c_int;
    unsafe {
        // A model without Model Exchange refuses an fmi2ModelExchange instance.
        let none = instantiate::<Integrator>(c"me", 0, &callbacks);
        assert!(none.is_null());
        assert!(
            last_message(&log).contains("is a Co-Simulation FMU"),
            "{}",
            last_message(&log)
        );

        let table = Decay::table();
        assert_eq!((table.state_count(), table.states()[0].offset), (1, 0));
        let c = instantiate::<Decay>(c"decay", 0, &callbacks);
        assert!(!c.is_null());
        let mut nominal = [0.0];
        assert_eq!(
            ffi::get_nominals_of_continuous_states::<Decay>(c, nominal.as_mut_ptr(), 1),
            ok
        );
        assert_eq!(nominal, [0.5], "from the table before the model is built");
        assert_eq!(
            ffi::set_real::<Decay>(c, [D::U.vr()].as_ptr(), 1, [1.0].as_ptr()),
            ok
        );
        assert_eq!(ffi::enter_initialization_mode::<Decay>(c), ok);
        assert_eq!(ffi::exit_initialization_mode::<Decay>(c), ok);
        // Co-Simulation's functions are not a Model Exchange instance's.
        assert_eq!(ffi::do_step::<Decay>(c, 0.0, 0.1, 0), err);
        assert!(
            last_message(&log).contains("a Co-Simulation function"),
            "{}",
            last_message(&log)
        );
        let mut info = ffi::CEventInfo::default();
        assert_eq!(ffi::new_discrete_states::<Decay>(c, &mut info), ok);
        assert_eq!(ffi::enter_continuous_time_mode::<Decay>(c), ok);
        // Forward Euler by hand: x_{n+1} = x_n + h (−k x_n + u).
        let (h, mut expected) = (0.01, 0.0);
        for n in 0..10 {
            let mut x = [f64::NAN];
            let mut dx = [f64::NAN];
            assert_eq!(
                ffi::get_continuous_states::<Decay>(c, x.as_mut_ptr(), 1),
                ok
            );
            assert_eq!(ffi::get_derivatives::<Decay>(c, dx.as_mut_ptr(), 1), ok);
            assert_eq!(x[0], expected);
            expected += h * (-2.0 * expected + 1.0);
            assert_eq!(ffi::set_time::<Decay>(c, (n + 1) as f64 * h), ok);
            let next = [x[0] + h * dx[0]];
            assert_eq!(ffi::set_continuous_states::<Decay>(c, next.as_ptr(), 1), ok);
        }
        let mut y = [f64::NAN];
        assert_eq!(
            ffi::get_real::<Decay>(c, [D::Y.vr()].as_ptr(), 1, y.as_mut_ptr()),
            ok
        );
        assert_eq!(y[0], expected);
        // The Jacobian: ∂der(x)/∂x = −k, ∂der(x)/∂u = 1.
        let mut j = [f64::NAN; 2];
        assert_eq!(
            ffi::get_directional_derivative::<Decay>(
                c,
                [D::DerX.vr(), D::Y.vr()].as_ptr(),
                2,
                [D::X.vr()].as_ptr(),
                1,
                [1.0].as_ptr(),
                j.as_mut_ptr()
            ),
            ok
        );
        assert_eq!(j, [-2.0, 1.0]);
        // A state set by value reference in continuous-time mode.
        assert_eq!(
            ffi::set_real::<Decay>(c, [D::X.vr()].as_ptr(), 1, [0.25].as_ptr()),
            ok
        );
        assert_eq!(
            ffi::get_real::<Decay>(c, [D::Y.vr()].as_ptr(), 1, y.as_mut_ptr()),
            ok
        );
        assert_eq!(y[0], 0.25);
        // The number of states is the table's.
        let mut two = [0.0; 2];
        assert_eq!(
            ffi::get_continuous_states::<Decay>(c, two.as_mut_ptr(), 2),
            err
        );
        assert!(last_message(&log).contains("nx = 2: the model has 1 continuous states"));
        ffi::free_instance::<Decay>(c);
    }
    // Its model description: the state, the derivative, the dependencies.
    let md =
        model_description::from_xml(&model_description::generate(Decay::table().info()).unwrap())
            .unwrap();
    let derivatives = md.model_structure.derivatives.unwrap().unknowns;
    assert_eq!(derivatives.len(), 1);
    assert_eq!(
        (derivatives[0].index, derivatives[0].dependencies.as_deref()),
        (4, Some("2 3"))
    );
}
