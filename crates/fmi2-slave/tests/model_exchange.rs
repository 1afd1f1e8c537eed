//! The generic Model Exchange interface on a test model, a bouncing ball (height `h`, velocity
//! `v`, one event indicator `h`, restitution `e`), driven through the C API by a small host:
//! RK4 steps (exact for this motion up to rounding) and a bisection on the indicator. The
//! bounce times must be the closed form's; wrong calls, states and lengths are refused with the
//! instance unchanged; a model without Model Exchange refuses to be instantiated as one.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
#![cfg(all(target_arch = "x86_64", target_os = "linux"))]

use std::ffi::{c_char, c_void, CStr, CString};
use std::sync::Mutex;

use fmi2_slave::abi::*;
use fmi2_slave::exports::*;
use fmi_core::checks::{restore_model_state, save_model_state};
use fmi_core::variables::{ModelExchangeInfo, ModelInfo, Unit};
use fmi_core::{
    CoSimulation, DiscreteUpdate, Experiment, Interface, Log, Model, ModelExchange, StepReport,
    StepStop,
};
use serde::{Deserialize, Serialize};

fmi_core::variables! {
    impl Bouncy;
    h0: Float64(1.0) = 1, Parameter about("initial height") => field(h0);
    e: Float64(0.5) = 2, Parameter about("restitution") => field(e);
    g: Float64(9.81) = 3, Parameter about("gravity") => field(g);
    h: Float64 = 100, Output about("height") => get(|m| Ok(m.x[0]));
    v: Float64 = 101, Output about("velocity") => get(|m| Ok(m.x[1]));
    der_h: Float64 = 102, Local derivative(100) about("dh/dt") => get(|m| Ok(m.x[1]));
    der_v: Float64 = 103, Local derivative(101) about("dv/dt") => get(|m| Ok(-m.g));
    bounces: Int32 = 110, Output about("bounces so far") => get(|m| Ok(m.bounces));
}

static INFO: ModelInfo = ModelInfo {
    model_identifier: "Bouncy",
    description: "bouncing ball",
    version: "1",
    variables: VARIABLES,
    units: &[] as &[Unit],
    default_experiment: (0.0, 3.0, 0.01),
    max_output_derivative_order: 0,
    events_description: "bounces",
    generation_tool: "fmi2-slave tests",
    provides_directional_derivative: false,
    model_exchange: Some(ModelExchangeInfo {
        event_indicators: 1,
    }),
};

#[derive(Clone, Default, Serialize, Deserialize)]
struct Bouncy {
    h0: f64,
    e: f64,
    g: f64,
    t: f64,
    x: [f64; 2],
    bounces: i32,
}

impl Model for Bouncy {
    fn info() -> &'static ModelInfo {
        &INFO
    }
    fn new(_: Interface) -> Self {
        Self {
            h0: 1.0,
            e: 0.5,
            g: 9.81,
            ..Self::default()
        }
    }
    fmi_core::variable_methods!();
    fn initialize(&mut self, experiment: &Experiment, _: Log) -> Result<(), String> {
        self.t = experiment.start_time;
        self.x = [self.h0, 0.0];
        Ok(())
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn update_discrete_states(&mut self, _: Log) -> Result<DiscreteUpdate, String> {
        let mut u = DiscreteUpdate::default();
        if self.x[0] <= 0.0 && self.x[1] < 0.0 {
            self.x = [f64::MIN_POSITIVE, -self.e * self.x[1]];
            self.bounces += 1;
            u.states_changed = true;
        }
        Ok(u)
    }
    fn save(&self) -> Vec<u8> {
        save_model_state(1, self)
    }
    fn restore(bytes: &[u8]) -> Result<Self, String> {
        restore_model_state(1, bytes)
    }
}

impl ModelExchange for Bouncy {
    fn set_time(&mut self, time: f64) -> Result<(), String> {
        if !time.is_finite() {
            return Err("not finite".into());
        }
        self.t = time;
        Ok(())
    }
    fn continuous_states(&self, x: &mut [f64]) -> Result<(), String> {
        x.copy_from_slice(&self.x);
        Ok(())
    }
    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), String> {
        if x.iter().any(|v| !v.is_finite()) {
            return Err("a state is not finite".into());
        }
        self.x.copy_from_slice(x);
        Ok(())
    }
    fn nominals(&self, n: &mut [f64]) -> Result<(), String> {
        n.fill(1.0);
        Ok(())
    }
    fn derivatives(&self, dx: &mut [f64]) -> Result<(), String> {
        dx.copy_from_slice(&[self.x[1], -self.g]);
        Ok(())
    }
    fn event_indicators(&self, z: &mut [f64]) -> Result<(), String> {
        z[0] = self.x[0];
        Ok(())
    }
}

impl CoSimulation for Bouncy {
    fn do_step(&mut self, _: f64, _: StepStop, _: Log) -> Result<StepReport, String> {
        Err("integrated by the host in these tests".into())
    }
    fmi_core::input_derivative_method!();
    fn output_derivative(&self, _: u32, _: i32) -> Result<f64, String> {
        Err("none".into())
    }
}

/// Messages logged: (status, text).
static LOG: Mutex<Vec<(i32, String)>> = Mutex::new(Vec::new());

/// See tests/exports.rs: the FMU calls `logger(env, name, status, category, "%s", text)`.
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

fn logged(text: &str) -> bool {
    LOG.lock().unwrap().iter().any(|(_, t)| t.contains(text))
}

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERROR: fmi2Status = fmi2Status_fmi2Error;

fn instantiate(cb: &fmi2CallbackFunctions, kind: fmi2Type) -> fmi2Component {
    let guid = CString::new(fmi2_slave::model_description::guid(&INFO)).unwrap();
    let c = unsafe {
        fmi2Instantiate::<Bouncy>(
            c"ball".as_ptr(),
            kind,
            guid.as_ptr(),
            c"file:///".as_ptr(),
            cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    c
}

/// An ME instance in continuous-time mode at t = 0 (event iteration done).
fn started(cb: &fmi2CallbackFunctions) -> fmi2Component {
    let c = instantiate(cb, fmi2Type_fmi2ModelExchange);
    unsafe {
        assert_eq!(fmi2SetupExperiment::<Bouncy>(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode::<Bouncy>(c), OK);
        assert_eq!(fmi2ExitInitializationMode::<Bouncy>(c), OK);
        event_iteration(c);
        assert_eq!(fmi2EnterContinuousTimeMode::<Bouncy>(c), OK);
    }
    c
}

/// fmi2NewDiscreteStates until nothing more is needed; whether the states changed.
unsafe fn event_iteration(c: fmi2Component) -> bool {
    let mut changed = false;
    loop {
        let mut info: fmi2EventInfo = unsafe { std::mem::zeroed() };
        assert_eq!(unsafe { fmi2NewDiscreteStates::<Bouncy>(c, &mut info) }, OK);
        changed |= info.valuesOfContinuousStatesChanged != 0;
        if info.newDiscreteStatesNeeded == 0 {
            return changed;
        }
    }
}

unsafe fn states(c: fmi2Component) -> [f64; 2] {
    let mut x = [0.0; 2];
    assert_eq!(
        unsafe { fmi2GetContinuousStates::<Bouncy>(c, x.as_mut_ptr(), 2) },
        OK
    );
    x
}

/// One RK4 step of the FMU's derivatives from (t, x) over h.
unsafe fn rk4(c: fmi2Component, t: f64, x: [f64; 2], h: f64) -> [f64; 2] {
    let f = |t: f64, x: [f64; 2]| -> [f64; 2] {
        let mut dx = [0.0; 2];
        unsafe {
            assert_eq!(fmi2SetTime::<Bouncy>(c, t), OK);
            assert_eq!(fmi2SetContinuousStates::<Bouncy>(c, x.as_ptr(), 2), OK);
            assert_eq!(fmi2GetDerivatives::<Bouncy>(c, dx.as_mut_ptr(), 2), OK);
        }
        dx
    };
    let add = |x: [f64; 2], k: [f64; 2], s: f64| [x[0] + s * k[0], x[1] + s * k[1]];
    let k1 = f(t, x);
    let k2 = f(t + h / 2.0, add(x, k1, h / 2.0));
    let k3 = f(t + h / 2.0, add(x, k2, h / 2.0));
    let k4 = f(t + h, add(x, k3, h));
    [0, 1].map(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

unsafe fn indicator(c: fmi2Component, t: f64, x: [f64; 2]) -> f64 {
    let mut z = [0.0];
    unsafe {
        assert_eq!(fmi2SetTime::<Bouncy>(c, t), OK);
        assert_eq!(fmi2SetContinuousStates::<Bouncy>(c, x.as_ptr(), 2), OK);
        assert_eq!(fmi2GetEventIndicators::<Bouncy>(c, z.as_mut_ptr(), 1), OK);
    }
    z[0]
}

/// A host: RK4 steps of `h` to `t_end`, each event located by bisection and handled in event
/// mode. Returns the event times.
unsafe fn simulate(c: fmi2Component, t_end: f64, h: f64) -> Vec<f64> {
    let (mut t, mut x) = (0.0, unsafe { states(c) });
    let mut events = Vec::new();
    while t < t_end {
        let x1 = unsafe { rk4(c, t, x, h) };
        if unsafe { indicator(c, t + h, x1) } > 0.0 {
            (t, x) = (t + h, x1);
            let (mut enter, mut stop) = (0, 0);
            assert_eq!(
                unsafe { fmi2CompletedIntegratorStep::<Bouncy>(c, 1, &mut enter, &mut stop) },
                OK
            );
            assert_eq!((enter, stop), (0, 0));
            continue;
        }
        let (mut lo, mut hi) = (0.0, h);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if unsafe { indicator(c, t + mid, rk4(c, t, x, mid)) } > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let xe = unsafe { rk4(c, t, x, hi) };
        unsafe {
            assert_eq!(fmi2SetTime::<Bouncy>(c, t + hi), OK);
            assert_eq!(fmi2SetContinuousStates::<Bouncy>(c, xe.as_ptr(), 2), OK);
            assert_eq!(fmi2EnterEventMode::<Bouncy>(c), OK);
            assert!(event_iteration(c), "a bounce re-initializes the states");
            assert_eq!(fmi2EnterContinuousTimeMode::<Bouncy>(c), OK);
        }
        events.push(t + hi);
        (t, x) = (t + hi, unsafe { states(c) });
    }
    events
}

#[test]
fn a_host_integrating_the_model_finds_the_closed_form_bounce_times() {
    let cb = callbacks();
    let c = started(&cb);
    // Bounces accumulate at 3 sqrt(2 h0 / g) = 1.35 s (Zeno): stop well before.
    let events = unsafe { simulate(c, 1.3, 0.01) };
    // h0 = 1, e = 0.5, g = 9.81: t1 = sqrt(2 h0 / g), then flights of 2 e^k v1 / g.
    let g: f64 = 9.81;
    let v1 = (2.0 * g).sqrt();
    let mut expected = vec![(2.0 / g).sqrt()];
    for k in 1..events.len() {
        let last = expected[k - 1];
        expected.push(last + 2.0 * 0.5f64.powi(k as i32) * v1 / g);
    }
    assert!(events.len() >= 5, "{events:?}");
    for (got, want) in events.iter().zip(&expected) {
        assert!(
            (got - want).abs() < 1e-9,
            "bounce at {got}, closed form {want}"
        );
    }
    let mut n = [0];
    unsafe {
        assert_eq!(
            fmi2GetInteger::<Bouncy>(c, [110].as_ptr(), 1, n.as_mut_ptr()),
            OK
        );
        assert_eq!(n[0] as usize, events.len());
        assert_eq!(fmi2Terminate::<Bouncy>(c), OK);
        fmi2FreeInstance::<Bouncy>(c);
    }
}

#[test]
fn calls_of_the_other_interface_and_the_wrong_state_are_refused_with_a_message() {
    let cb = callbacks();
    let me = started(&cb);
    let mut x = [0.0; 2];
    unsafe {
        let before = states(me);
        assert_eq!(fmi2DoStep::<Bouncy>(me, 0.0, 0.1, 0), ERROR);
        assert!(logged(
            "fmi2DoStep is a Co-Simulation function; this instance is Model Exchange"
        ));
        // Continuous-time mode: no event iteration.
        let mut info: fmi2EventInfo = std::mem::zeroed();
        assert_eq!(fmi2NewDiscreteStates::<Bouncy>(me, &mut info), ERROR);
        // Lengths and pointers.
        assert_eq!(
            fmi2GetContinuousStates::<Bouncy>(me, x.as_mut_ptr(), 3),
            ERROR
        );
        assert!(logged("nx = 3, but the model has 2"));
        assert_eq!(
            fmi2GetDerivatives::<Bouncy>(me, std::ptr::null_mut(), 2),
            ERROR
        );
        assert_eq!(
            fmi2SetContinuousStates::<Bouncy>(me, [f64::NAN, 0.0].as_ptr(), 2),
            ERROR
        );
        assert_eq!(fmi2SetTime::<Bouncy>(me, f64::INFINITY), ERROR);
        assert_eq!(states(me), before, "refused calls change nothing");
        // Event mode: no continuous states set there.
        assert_eq!(fmi2EnterEventMode::<Bouncy>(me), OK);
        assert_eq!(fmi2SetContinuousStates::<Bouncy>(me, x.as_ptr(), 2), ERROR);
        fmi2FreeInstance::<Bouncy>(me);

        let cs = instantiate(&cb, fmi2Type_fmi2CoSimulation);
        assert_eq!(fmi2SetTime::<Bouncy>(cs, 0.0), ERROR);
        assert!(logged(
            "fmi2SetTime is a Model Exchange function; this instance is Co-Simulation"
        ));
        assert_eq!(
            fmi2GetNominalsOfContinuousStates::<Bouncy>(cs, x.as_mut_ptr(), 2),
            ERROR
        );
        fmi2FreeInstance::<Bouncy>(cs);
    }
}

#[test]
fn an_fmu_state_of_model_exchange_restores_states_and_discrete_states() {
    let cb = callbacks();
    let c = started(&cb);
    unsafe {
        let _ = simulate(c, 0.5, 0.01);
        let mut saved: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate::<Bouncy>(c, &mut saved), OK);
        let at_save = states(c);
        let _ = simulate(c, 0.7, 0.01);
        assert_ne!(states(c), at_save);
        assert_eq!(fmi2SetFMUstate::<Bouncy>(c, saved), OK);
        assert_eq!(states(c), at_save);
        let mut n = [0];
        assert_eq!(
            fmi2GetInteger::<Bouncy>(c, [110].as_ptr(), 1, n.as_mut_ptr()),
            OK
        );
        assert_eq!(n[0], 1, "the bounce before the save only");
        // A state of this Model Exchange instance does not go into a Co-Simulation one.
        let cs = instantiate(&cb, fmi2Type_fmi2CoSimulation);
        let mut size = 0;
        assert_eq!(
            fmi2SerializedFMUstateSize::<Bouncy>(c, saved, &mut size),
            OK
        );
        let mut bytes = vec![0 as fmi2Byte; size];
        assert_eq!(
            fmi2SerializeFMUstate::<Bouncy>(c, saved, bytes.as_mut_ptr(), size),
            OK
        );
        let mut foreign: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate::<Bouncy>(cs, bytes.as_ptr(), size, &mut foreign),
            OK
        );
        assert_eq!(fmi2SetFMUstate::<Bouncy>(cs, foreign), ERROR);
        assert!(logged(
            "the FMU state is one of a Model Exchange instance, this instance is Co-Simulation"
        ));
        assert_eq!(fmi2FreeFMUstate::<Bouncy>(c, &mut saved), OK);
        assert_eq!(fmi2FreeFMUstate::<Bouncy>(cs, &mut foreign), OK);
        fmi2FreeInstance::<Bouncy>(cs);
        fmi2FreeInstance::<Bouncy>(c);
    }
}

#[test]
fn the_model_description_declares_model_exchange_states_and_derivatives() {
    let xml = fmi2_slave::model_description::xml(&INFO);
    for text in [
        r#"numberOfEventIndicators="1""#,
        r#"<ModelExchange modelIdentifier="Bouncy""#,
        r#"<CoSimulation modelIdentifier="Bouncy""#,
        // der_h (index 6) is the derivative of h (index 4), der_v (7) of v (5).
        r#"<Real derivative="4"/>"#,
        r#"<Real derivative="5"/>"#,
        "<Derivatives>\n      <Unknown index=\"6\"/>\n      <Unknown index=\"7\"/>\n    </Derivatives>",
        r#"causality="local" variability="continuous""#,
    ] {
        assert!(xml.contains(text), "{text} not in {xml}");
    }
    let initial = &xml[xml.find("<InitialUnknowns>").unwrap()..];
    for i in 4..=8 {
        assert!(
            initial.contains(&format!(r#"<Unknown index="{i}"/>"#)),
            "{i}: {initial}"
        );
    }
}
