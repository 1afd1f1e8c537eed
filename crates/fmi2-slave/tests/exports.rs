//! The generic C API on a tiny test model: a panic inside a model call becomes fmi2Fatal with
//! its message logged (and only fmi2FreeInstance is then accepted), and freed or foreign
//! instance and FMU-state pointers are refused without being dereferenced. The model panics
//! on purpose when its parameter `panic_on_step` is 1; nothing of this is in a product FMU.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
#![cfg(all(target_arch = "x86_64", target_os = "linux"))]

use std::ffi::{c_char, c_void, CStr};
use std::sync::Mutex;

use fmi2_slave::exports::*;
use fmi_core::variables::{ModelInfo, Unit};
use fmi_core::{CoSimulation, Experiment, Interface, Log, Model, StepReport, StepStop};
use fmi_sys::fmi2::*;

fmi_core::variables! {
    impl Panicky;
    panic_on_step: Float64(0.0) = 1, Parameter about("1: fmi2DoStep panics")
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
    generation_tool: "fmi2-slave tests",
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
        [self.panic_on_step, self.t]
            .iter()
            .flat_map(|x| x.to_le_bytes())
            .collect()
    }
    fn restore(bytes: &[u8]) -> Result<Self, String> {
        let x = |k: usize| f64::from_le_bytes(bytes[8 * k..8 * k + 8].try_into().unwrap());
        if bytes.len() != 16 {
            return Err("bad".into());
        }
        Ok(Self {
            panic_on_step: x(0),
            t: x(1),
        })
    }
}

impl CoSimulation for Panicky {
    fn do_step(&mut self, h: f64, _: StepStop, _: Log) -> Result<StepReport, String> {
        if self.panic_on_step == 1.0 {
            panic!("deliberate test panic at t = {}", self.t);
        }
        fmi_core::transactional_step(self, |m| {
            m.t += h;
            Ok(StepReport::REACHED)
        })
    }
    fmi_core::input_derivative_method!();
    fn output_derivative(&self, _: u32, _: i32) -> Result<f64, String> {
        Err("none".into())
    }
}

/// Messages logged: (status, text).
static LOG: Mutex<Vec<(i32, String)>> = Mutex::new(Vec::new());

/// The FMUs always call `logger(env, name, status, category, "%s", text)`: on x86-64 SysV a
/// variadic callee receives its first six arguments in the same registers as this one.
unsafe extern "C" fn record(
    _env: *mut c_void,
    _name: *const c_char,
    status: i32,
    _category: *const c_char,
    _format: *const c_char,
    text: *const c_char,
) {
    let text = unsafe { CStr::from_ptr(text) }
        .to_string_lossy()
        .into_owned();
    if let Ok(mut l) = LOG.lock() {
        l.push((status, text));
    }
}

fn callbacks() -> fmi2CallbackFunctions {
    type Recorder = unsafe extern "C" fn(
        *mut c_void,
        *const c_char,
        i32,
        *const c_char,
        *const c_char,
        *const c_char,
    );
    fmi2CallbackFunctions {
        // SAFETY: see `record`.
        logger: unsafe {
            std::mem::transmute::<Option<Recorder>, fmi2CallbackLogger>(Some(record))
        },
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    }
}

fn instantiate(cb: &fmi2CallbackFunctions) -> fmi2Component {
    let guid = std::ffi::CString::new(fmi2_slave::model_description::guid(&INFO)).unwrap();
    let c = unsafe {
        fmi2Instantiate::<Panicky>(
            c"panicky".as_ptr(),
            fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            c"file:///".as_ptr(),
            cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    unsafe {
        assert_eq!(
            fmi2SetupExperiment::<Panicky>(c, 0, 0.0, 0.0, 0, 0.0),
            fmi2Status_fmi2OK
        );
        assert_eq!(fmi2EnterInitializationMode::<Panicky>(c), fmi2Status_fmi2OK);
        assert_eq!(fmi2ExitInitializationMode::<Panicky>(c), fmi2Status_fmi2OK);
    }
    c
}

fn messages_with(status: i32, text: &str) -> usize {
    LOG.lock()
        .unwrap()
        .iter()
        .filter(|(s, t)| *s == status && t.contains(text))
        .count()
}

#[test]
fn a_panic_becomes_fmi2fatal_with_its_message_and_only_free_is_allowed_after() {
    let cb = callbacks();
    let c = instantiate(&cb);
    let vr = [1u32];
    unsafe {
        assert_eq!(fmi2DoStep::<Panicky>(c, 0.0, 0.1, 0), fmi2Status_fmi2OK);
        assert_eq!(
            fmi2SetReal::<Panicky>(c, vr.as_ptr(), 1, [1.0].as_ptr()),
            fmi2Status_fmi2Error
        );
    }
    // Parameters are fixed after initialization: a fresh instance with the switch set.
    let d = {
        let guid = std::ffi::CString::new(fmi2_slave::model_description::guid(&INFO)).unwrap();
        let d = unsafe {
            fmi2Instantiate::<Panicky>(
                c"panicky2".as_ptr(),
                fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                c"file:///".as_ptr(),
                &cb,
                0,
                0,
            )
        };
        unsafe {
            assert_eq!(
                fmi2SetReal::<Panicky>(d, vr.as_ptr(), 1, [1.0].as_ptr()),
                fmi2Status_fmi2OK
            );
            assert_eq!(
                fmi2SetupExperiment::<Panicky>(d, 0, 0.0, 0.0, 0, 0.0),
                fmi2Status_fmi2OK
            );
            assert_eq!(fmi2EnterInitializationMode::<Panicky>(d), fmi2Status_fmi2OK);
            assert_eq!(fmi2ExitInitializationMode::<Panicky>(d), fmi2Status_fmi2OK);
        }
        d
    };
    unsafe {
        assert_eq!(fmi2DoStep::<Panicky>(d, 0.0, 0.1, 0), fmi2Status_fmi2Fatal);
    }
    assert_eq!(
        messages_with(
            fmi2Status_fmi2Error as i32,
            "deliberate test panic at t = 0"
        ),
        1
    );
    assert_eq!(
        messages_with(fmi2Status_fmi2Error as i32, "the instance is now Fatal"),
        1
    );
    let mut y = [f64::NAN];
    unsafe {
        assert_eq!(
            fmi2GetReal::<Panicky>(d, [100u32].as_ptr(), 1, y.as_mut_ptr()),
            fmi2Status_fmi2Fatal
        );
        assert_eq!(fmi2Reset::<Panicky>(d), fmi2Status_fmi2Fatal);
        assert_eq!(fmi2DoStep::<Panicky>(d, 0.0, 0.1, 0), fmi2Status_fmi2Fatal);
        fmi2FreeInstance::<Panicky>(d);
        // The other instance is untouched by its neighbour's panic.
        assert_eq!(fmi2DoStep::<Panicky>(c, 0.1, 0.1, 0), fmi2Status_fmi2OK);
        assert_eq!(
            fmi2GetReal::<Panicky>(c, [100u32].as_ptr(), 1, y.as_mut_ptr()),
            fmi2Status_fmi2OK
        );
        fmi2FreeInstance::<Panicky>(c);
    }
    assert!((y[0] - 0.2).abs() < 1e-15);
}

#[test]
fn freed_and_foreign_pointers_are_refused_without_being_dereferenced() {
    let cb = callbacks();
    let c = instantiate(&cb);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    unsafe {
        assert_eq!(fmi2GetFMUstate::<Panicky>(c, &mut state), fmi2Status_fmi2OK);
        // A state pointer this instance never handed out (here: the instance pointer itself).
        assert_eq!(
            fmi2SetFMUstate::<Panicky>(c, c as fmi2FMUstate),
            fmi2Status_fmi2Error
        );
        let mut foreign = c as fmi2FMUstate;
        assert_eq!(
            fmi2FreeFMUstate::<Panicky>(c, &mut foreign),
            fmi2Status_fmi2Error
        );
        assert_eq!(
            fmi2FreeFMUstate::<Panicky>(c, &mut state),
            fmi2Status_fmi2OK
        );
        assert!(state.is_null());
    }
    let mut freed_state: fmi2FMUstate = std::ptr::null_mut();
    let mut junk = [0u8; 64];
    unsafe {
        assert_eq!(
            fmi2GetFMUstate::<Panicky>(c, &mut freed_state),
            fmi2Status_fmi2OK
        );
        let copy = freed_state;
        assert_eq!(
            fmi2FreeFMUstate::<Panicky>(c, &mut freed_state),
            fmi2Status_fmi2OK
        );
        assert_eq!(fmi2SetFMUstate::<Panicky>(c, copy), fmi2Status_fmi2Error);
        fmi2FreeInstance::<Panicky>(c);
        // The freed instance and a pointer that was never an instance.
        assert_eq!(fmi2DoStep::<Panicky>(c, 0.0, 0.1, 0), fmi2Status_fmi2Error);
        assert_eq!(fmi2Terminate::<Panicky>(c), fmi2Status_fmi2Error);
        let fake = junk.as_mut_ptr() as fmi2Component;
        assert_eq!(
            fmi2DoStep::<Panicky>(fake, 0.0, 0.1, 0),
            fmi2Status_fmi2Error
        );
        fmi2FreeInstance::<Panicky>(fake); // ignored
        assert_eq!(
            fmi2DoStep::<Panicky>(std::ptr::null_mut(), 0.0, 0.1, 0),
            fmi2Status_fmi2Error
        );
    }
    assert!(
        junk.iter().all(|b| *b == 0),
        "a foreign pointer was written through"
    );
}

/// The layer knows no model: the `logEvents` description and the model part of `generationTool` come from the
/// model's `ModelInfo`, and nothing of the friction-wedge model leaks into another model's XML
/// or state.
#[test]
fn model_description_and_state_name_only_the_model() {
    let xml = fmi2_slave::model_description::xml(&INFO);
    assert!(
        xml.contains(r#"generationTool="fmi2-slave tests (fmi2-slave, fmu-build)""#),
        "{xml}"
    );
    assert!(
        xml.contains(r#"<Category name="logEvents" description="none"/>"#),
        "{xml}"
    );
    let blob = fmi_core::state_blob::encode("Panicky", 1, &0u8);
    for text in [
        xml.to_lowercase(),
        String::from_utf8_lossy(&blob).to_lowercase(),
    ] {
        for word in ["stick", "friction", "wedge", "fwfmu"] {
            assert!(!text.contains(word), "'{word}' in {text}");
        }
    }
}

#[test]
fn the_declared_table_and_dispatch_agree() {
    fmi_core::variables::check_declarations::<Panicky>().unwrap();
    assert_eq!((vr::panic_on_step, vr::y), (1, 100));
    assert_eq!(var::y.name, "y");
    let mut m = Panicky::new(Interface::CoSimulation);
    m.set_float64(vr::panic_on_step, 2.0).unwrap();
    assert_eq!(m.get_float64(vr::panic_on_step).unwrap(), 2.0);
    assert_eq!(
        m.set_float64(vr::y, 1.0).unwrap_err(),
        "value reference 100 cannot be set"
    );
    assert_eq!(
        m.get_float64(7).unwrap_err(),
        "no Float64 variable with value reference 7"
    );
    assert_eq!(
        m.set_input_derivative(vr::panic_on_step, 1, 0.0)
            .unwrap_err(),
        "value reference 1 is not an input"
    );
}
