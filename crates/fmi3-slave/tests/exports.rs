//! The generic FMI 3.0 C API on a tiny test model: a panic inside a model call becomes
//! fmi3Fatal with its message logged (then only fmi3FreeInstance is accepted), a freed
//! instance pointer is refused without being dereferenced, and an FMU state of an instance is
//! refused by another one. The model panics on purpose when its parameter `panic_on_step` is
//! 1; nothing of this is in a product FMU.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::ffi::{c_char, c_void, CStr, CString};
use std::sync::Mutex;

use fmi3_slave::abi::*;
use fmi3_slave::exports::*;
use fmi_core::variables::{ModelInfo, Unit};
use fmi_core::{
    CoSimulation, Experiment, Interface, Log, Model, ModelExchange, StepReport, StepStop,
};

fmi_core::variables! {
    impl Panicky;
    panic_on_step: Float64(0.0) = 1, Parameter about("1: fmi3DoStep panics")
        => field(panic_on_step);
    y: Float64 = 100, Output about("time") => get(|m| Ok(m.t));
}

static UNITS: [Unit; 0] = [];
static INFO: ModelInfo = ModelInfo {
    model_identifier: "Panicky",
    description: "test model",
    version: "0",
    variables: VARIABLES,
    units: &UNITS,
    default_experiment: (0.0, 1.0, 0.1),
    max_output_derivative_order: 0,
    events_description: "none",
    generation_tool: "fmi3-slave tests",
    provides_directional_derivative: false,
    model_exchange: None,
};

#[derive(Clone, Default)]
struct Panicky {
    panic_on_step: f64,
    t: f64,
}

impl Model for Panicky {
    fn info() -> &'static ModelInfo {
        &INFO
    }
    fn new(_: Interface) -> Self {
        Self::default()
    }
    fmi_core::variable_methods!();
    fn initialize(&mut self, experiment: &Experiment, _: Log) -> Result<(), String> {
        self.t = experiment.start_time;
        Ok(())
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn save(&self) -> Vec<u8> {
        fmi_core::checks::save_model_state(1, &(self.panic_on_step, self.t))
    }
    fn restore(bytes: &[u8]) -> Result<Self, String> {
        let (panic_on_step, t) = fmi_core::checks::restore_model_state(1, bytes)?;
        Ok(Self { panic_on_step, t })
    }
}

impl ModelExchange for Panicky {}

impl CoSimulation for Panicky {
    fn do_step(&mut self, h: f64, _: StepStop, _: Log) -> Result<StepReport, String> {
        if self.panic_on_step == 1.0 {
            panic!("deliberate test panic at t = {}", self.t);
        }
        self.t += h;
        Ok(StepReport::REACHED)
    }
    fn set_input_derivative(&mut self, _: u32, _: i32, _: f64) -> Result<(), String> {
        Err("no inputs".into())
    }
    fn output_derivative(&self, _: u32, _: i32) -> Result<f64, String> {
        Err("none".into())
    }
}

/// Messages logged: (status, text).
static LOG: Mutex<Vec<(fmi3Status, String)>> = Mutex::new(Vec::new());

unsafe extern "C" fn record(
    _env: *mut c_void,
    status: fmi3Status,
    _category: *const c_char,
    text: *const c_char,
) {
    let text = unsafe { CStr::from_ptr(text) }
        .to_string_lossy()
        .into_owned();
    LOG.lock().unwrap().push((status, text));
}

fn logged(status: fmi3Status, text: &str) -> bool {
    LOG.lock()
        .unwrap()
        .iter()
        .any(|(s, t)| *s == status && t.contains(text))
}

fn instantiate(name: &str, panic_on_step: f64) -> fmi3Instance {
    let token = CString::new(fmi3_slave::model_description::instantiation_token(&INFO)).unwrap();
    let name = CString::new(name).unwrap();
    let c = unsafe {
        fmi3InstantiateCoSimulation::<Panicky>(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            Some(record),
            None,
        )
    };
    assert!(!c.is_null());
    unsafe {
        let ok = fmi3Status_fmi3OK;
        assert_eq!(
            fmi3EnterInitializationMode::<Panicky>(c, false, 0.0, 0.0, false, 0.0),
            ok
        );
        let vr = [1u32];
        let v = [panic_on_step];
        assert_eq!(
            fmi3SetFloat64::<Panicky>(c, vr.as_ptr(), 1, v.as_ptr(), 1),
            ok
        );
        assert_eq!(fmi3ExitInitializationMode::<Panicky>(c), ok);
    }
    c
}

unsafe fn step(c: fmi3Instance, t: f64) -> fmi3Status {
    let (mut a, mut b, mut e, mut last) = (false, false, false, 0.0);
    unsafe { fmi3DoStep::<Panicky>(c, t, 0.1, false, &mut a, &mut b, &mut e, &mut last) }
}

#[test]
fn a_panic_becomes_fmi3fatal_with_its_message_and_only_free_is_allowed_after() {
    let c = instantiate("panicky", 1.0);
    unsafe {
        assert_eq!(step(c, 0.0), fmi3Status_fmi3Fatal);
        assert!(logged(
            fmi3Status_fmi3Error,
            "deliberate test panic at t = 0"
        ));
        assert!(logged(fmi3Status_fmi3Error, "the instance is now Fatal"));
        assert_eq!(fmi3Terminate::<Panicky>(c), fmi3Status_fmi3Fatal);
        assert_eq!(fmi3Reset::<Panicky>(c), fmi3Status_fmi3Fatal);
        fmi3FreeInstance::<Panicky>(c);
    }
}

#[test]
fn a_freed_instance_is_refused_and_a_foreign_state_too() {
    let c = instantiate("a", 0.0);
    let d = instantiate("b", 0.0);
    unsafe {
        assert_eq!(step(c, 0.0), fmi3Status_fmi3OK);
        let mut state: fmi3FMUState = std::ptr::null_mut();
        assert_eq!(fmi3GetFMUState::<Panicky>(c, &mut state), fmi3Status_fmi3OK);
        assert_eq!(fmi3SetFMUState::<Panicky>(d, state), fmi3Status_fmi3Error);
        assert!(logged(fmi3Status_fmi3Error, "not a state of this instance"));
        fmi3FreeInstance::<Panicky>(c);
        assert_eq!(step(c, 0.1), fmi3Status_fmi3Error);
        assert_eq!(fmi3Terminate::<Panicky>(c), fmi3Status_fmi3Error);
        fmi3FreeInstance::<Panicky>(c);
        assert_eq!(step(d, 0.0), fmi3Status_fmi3OK);
        fmi3FreeInstance::<Panicky>(d);
        assert_eq!(step(std::ptr::null_mut(), 0.0), fmi3Status_fmi3Error);
    }
}

#[test]
fn a_wrong_token_or_event_mode_gives_null_with_a_message() {
    let bad = [(c"x", c"{wrong}", false), (c"y", c"", true)];
    for (name, token, event_mode) in bad {
        let token = if event_mode {
            CString::new(fmi3_slave::model_description::instantiation_token(&INFO)).unwrap()
        } else {
            token.to_owned()
        };
        let c = unsafe {
            fmi3InstantiateCoSimulation::<Panicky>(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                false,
                event_mode,
                false,
                std::ptr::null(),
                0,
                std::ptr::null_mut(),
                Some(record),
                None,
            )
        };
        assert!(c.is_null());
    }
    assert!(logged(fmi3Status_fmi3Error, "does not match this FMU's"));
    assert!(logged(
        fmi3Status_fmi3Error,
        "eventModeUsed = true is not supported"
    ));
}
