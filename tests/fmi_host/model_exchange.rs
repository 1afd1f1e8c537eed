//! The built FMU as Model Exchange through the `fmi` crate's ME import (`InstanceME`): a host
//! of its own integrates the five continuous states with a fixed-step classical RK4, locates
//! state events by bisection on the event indicators (a crossing to ≤ 0), runs the event
//! iteration (`fmi2NewDiscreteStates` until no new one is needed, the states read again when
//! `valuesOfContinuousStatesChanged`), stops at the time events (`nextEventTime`), and is
//! compared with the Co-Simulation run of the same FMU through the same crate (its events are
//! exact to 1e-14 s): the default case, Table 1 at 15 mm / 7 Hz, over 0.5 s.
//!
//! Tolerance. The difference to the exact Co-Simulation run is RK4's truncation error, which
//! goes like h⁴ (the events are located to 1e-13 s by the bisection, which moves Y_b by less
//! than 1e-13 m; a velocity zero sets Ẏ_b := 0 exactly, a stick holds Y_b, so the event
//! iteration adds nothing of its own). Measured at h = 4e-4 s: 2.4e-10 m, at h = 2e-4 s:
//! 1.9e-11 m (ratio 13, near the 16 of h⁴). The test asserts max |ΔY_b| ≤ 1e-10 m at
//! h = 2e-4 s (the h⁴ prediction from the coarse run, 1.5e-11 m, with a margin of about 6 for
//! the platform's rounding), a ratio ≥ 8 between the two runs (the difference is RK4's, not
//! a mismatch of the models: a wrong derivative or a misplaced event would not shrink like
//! h⁴) and the same stick_count. A modelling error would show far above the bound: a stick
//! exit 1e-9 s late alone moves Y_b by ~1e-10 m at the sliding velocities (~0.1 m/s).

use fmi::fmi2::instance::{CoSimulation, Common, InstanceME, ModelExchange};
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use fmi::traits::FmiStatus;
use fmi::EventFlags;

use crate::host::{ok, Host, H};

/// The end of the compared run [s].
const STOP: f64 = 0.5;
/// Grid points of the comparison (every H).
const POINTS: usize = 500;
/// RK4 step of the main run [s] (the order check also runs at twice it).
const RK4_STEP: f64 = 2e-4;
/// Bound on max |ΔY_b| against Co-Simulation at RK4_STEP [m] (measured 1.9e-11 m).
const TOLERANCE: f64 = 1e-10;
/// Bisection width of the event location [s].
const EVENT_WIDTH: f64 = 1e-13;

const NX: usize = 5;
const NI: usize = 10;

fn accepted(r: Result<Fmi2Res, Fmi2Error>, what: &str) {
    match r {
        Ok(Fmi2Res::OK) | Ok(Fmi2Res::Warning) => {}
        other => panic!("{what} returned {other:?}"),
    }
}

/// The derivatives at (t, x).
fn f(inst: &mut InstanceME, t: f64, x: &[f64; NX]) -> [f64; NX] {
    ok(ModelExchange::set_time(inst, t), "fmi2SetTime");
    ok(
        ModelExchange::set_continuous_states(inst, x),
        "fmi2SetContinuousStates",
    );
    let mut dx = [0.0; NX];
    ok(
        ModelExchange::get_derivatives(inst, &mut dx),
        "fmi2GetDerivatives",
    );
    dx
}

fn axpy(x: &[f64; NX], h: f64, k: &[f64; NX]) -> [f64; NX] {
    std::array::from_fn(|i| x[i] + h * k[i])
}

/// One classical RK4 step of size h from (t, x); the FMU is left at (t + h, result) with its
/// indicators returned.
fn rk4(inst: &mut InstanceME, t: f64, x: &[f64; NX], h: f64) -> ([f64; NX], [f64; NI]) {
    let k1 = f(inst, t, x);
    let k2 = f(inst, t + h / 2.0, &axpy(x, h / 2.0, &k1));
    let k3 = f(inst, t + h / 2.0, &axpy(x, h / 2.0, &k2));
    let k4 = f(inst, t + h, &axpy(x, h, &k3));
    let y: [f64; NX] =
        std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    ok(ModelExchange::set_time(inst, t + h), "fmi2SetTime");
    ok(
        ModelExchange::set_continuous_states(inst, &y),
        "fmi2SetContinuousStates",
    );
    let mut z = [0.0; NI];
    assert!(
        ModelExchange::get_event_indicators(inst, &mut z).expect("fmi2GetEventIndicators"),
        "fmi2GetEventIndicators discarded"
    );
    (y, z)
}

fn crossed(before: &[f64; NI], after: &[f64; NI]) -> bool {
    before.iter().zip(after).any(|(b, a)| *b > 0.0 && *a <= 0.0)
}

/// What one Model Exchange run gives: Y_b at the grid points, the events and the stick count.
struct MeRun {
    yb: Vec<f64>,
    state_events: usize,
    time_events: usize,
    stick_count: i32,
}

/// The event iteration; returns the next time event.
fn event_iteration(inst: &mut InstanceME, x: &mut [f64; NX]) -> Option<f64> {
    let mut flags = EventFlags::default();
    for _ in 0..100 {
        accepted(
            ModelExchange::new_discrete_states(inst, &mut flags),
            "fmi2NewDiscreteStates",
        );
        assert!(
            !flags.terminate_simulation,
            "terminateSimulation in the default case"
        );
        if flags.values_of_continuous_states_changed {
            ok(
                ModelExchange::get_continuous_states(inst, x),
                "fmi2GetContinuousStates",
            );
        }
        if !flags.discrete_states_need_update {
            return flags.next_event_time;
        }
    }
    panic!("the event iteration did not converge in 100 calls")
}

/// The host's side of an ME run: time, states, indicators, the next time event and the
/// events met so far.
#[derive(Clone, Copy, PartialEq, Debug)]
struct Integrator {
    t: f64,
    x: [f64; NX],
    z: [f64; NI],
    next: Option<f64>,
    state_events: usize,
    time_events: usize,
}

impl Integrator {
    /// Instantiates, initializes and runs the first event iteration: continuous-time mode at
    /// t = 0.
    fn start(host: &Host, name: &str) -> (InstanceME, Self) {
        let mut inst = host
            .import
            .instantiate_me(name, false, false)
            .unwrap_or_else(|e| panic!("fmi2Instantiate(fmi2ModelExchange) failed: {e}"));
        ok(
            Common::setup_experiment(&mut inst, None, 0.0, Some(STOP)),
            "fmi2SetupExperiment",
        );
        ok(
            Common::enter_initialization_mode(&mut inst),
            "fmi2EnterInitializationMode",
        );
        ok(
            Common::exit_initialization_mode(&mut inst),
            "fmi2ExitInitializationMode",
        );
        let mut x = [0.0; NX];
        ok(
            ModelExchange::get_continuous_states(&mut inst, &mut x),
            "fmi2GetContinuousStates",
        );
        let next = event_iteration(&mut inst, &mut x);
        ok(
            ModelExchange::enter_continuous_time_mode(&mut inst),
            "fmi2EnterContinuousTimeMode",
        );
        let mut z = [0.0; NI];
        assert!(ModelExchange::get_event_indicators(&mut inst, &mut z).expect("indicators"));
        let me = Self {
            t: 0.0,
            x,
            z,
            next,
            state_events: 0,
            time_events: 0,
        };
        (inst, me)
    }

    /// Integrates to `target` with RK4 steps of at most `h`, stopping at every state event
    /// (bisection) and time event for the event iteration.
    fn advance_to(&mut self, inst: &mut InstanceME, target: f64, h: f64) {
        while self.t < target {
            let t = self.t;
            let mut end = (t + h).min(target);
            let timed = self.next.is_some_and(|te| te <= end);
            if let Some(te) = self.next.filter(|_| timed) {
                end = te.max(t);
            }
            let (mut x1, mut z1) = rk4(inst, t, &self.x, end - t);
            let state_event = crossed(&self.z, &z1);
            if state_event {
                // Bisection on the step size: the first crossing lies in (lo, hi].
                let (mut lo, mut hi) = (0.0, end - t);
                while hi - lo > EVENT_WIDTH {
                    let mid = 0.5 * (lo + hi);
                    let m = rk4(inst, t, &self.x, mid);
                    if crossed(&self.z, &m.1) {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                end = t + hi;
                // The FMU is left at the last bisection point: set the located one.
                (x1, z1) = rk4(inst, t, &self.x, hi);
            }
            let (mut enter, mut terminate) = (false, false);
            ok(
                ModelExchange::completed_integrator_step(inst, true, &mut enter, &mut terminate),
                "fmi2CompletedIntegratorStep",
            );
            assert!(!terminate, "terminateSimulation at t = {end}");
            (self.t, self.x, self.z) = (end, x1, z1);
            let time_event = !state_event && timed;
            if state_event || time_event || enter {
                self.state_events += usize::from(state_event);
                self.time_events += usize::from(time_event);
                ok(ModelExchange::enter_event_mode(inst), "fmi2EnterEventMode");
                self.next = event_iteration(inst, &mut self.x);
                ok(
                    ModelExchange::enter_continuous_time_mode(inst),
                    "fmi2EnterContinuousTimeMode",
                );
                assert!(ModelExchange::get_event_indicators(inst, &mut self.z).expect("indicators"));
                assert!(
                    self.z.iter().all(|v| *v != 0.0),
                    "an indicator is 0 after the event iteration at t = {end}: {:?}",
                    self.z
                );
            }
        }
    }
}

fn stick_count(host: &Host, inst: &mut InstanceME) -> i32 {
    let mut sc = [0];
    ok(
        inst.get_integer(&[host.vr("stick_count")], &mut sc),
        "fmi2GetInteger",
    );
    sc[0]
}

fn run_me(host: &Host, h: f64) -> MeRun {
    let (mut inst, mut me) = Integrator::start(host, "me");
    let mut yb = Vec::with_capacity(POINTS);
    for k in 1..=POINTS {
        me.advance_to(&mut inst, k as f64 * H, h);
        yb.push(me.x[0]);
    }
    let stick_count = stick_count(host, &mut inst);
    ok(Common::terminate(&mut inst), "fmi2Terminate");
    MeRun {
        yb,
        state_events: me.state_events,
        time_events: me.time_events,
        stick_count,
    }
}

/// The Co-Simulation run of the same FMU: Y_b after every H step, and the stick count.
fn run_cs(host: &Host) -> (Vec<f64>, i32) {
    let mut inst = host.instantiate("cs");
    ok(
        Common::setup_experiment(&mut inst, None, 0.0, Some(STOP)),
        "fmi2SetupExperiment",
    );
    ok(
        Common::enter_initialization_mode(&mut inst),
        "fmi2EnterInitializationMode",
    );
    ok(
        Common::exit_initialization_mode(&mut inst),
        "fmi2ExitInitializationMode",
    );
    let yb_vr = host.vr("bolster_displacement");
    let mut yb = Vec::with_capacity(POINTS);
    for k in 0..POINTS {
        ok(
            CoSimulation::do_step(&inst, k as f64 * H, H, true),
            "fmi2DoStep",
        );
        let mut v = [0.0];
        ok(inst.get_real(&[yb_vr], &mut v), "fmi2GetReal");
        yb.push(v[0]);
    }
    let mut sc = [0];
    ok(
        inst.get_integer(&[host.vr("stick_count")], &mut sc),
        "fmi2GetInteger",
    );
    (yb, sc[0])
}

fn max_error(a: &[f64], b: &[f64]) -> (f64, usize) {
    a.iter()
        .zip(b)
        .enumerate()
        .map(|(k, (x, y))| ((x - y).abs(), k))
        .fold((0.0, 0), |m, e| if e.0 > m.0 { e } else { m })
}

#[test]
fn model_exchange_rk4_host_matches_co_simulation() {
    let host = Host::load();
    let (cs, cs_sticks) = run_cs(&host);
    let fine = run_me(&host, RK4_STEP);
    let coarse = run_me(&host, 2.0 * RK4_STEP);
    let (e_fine, k_fine) = max_error(&fine.yb, &cs);
    let (e_coarse, _) = max_error(&coarse.yb, &cs);
    eprintln!(
        "ME (fmi crate, RK4 h = {RK4_STEP:e} s + bisection) vs CS over {STOP} s: max |ΔY_b| = \
         {e_fine:.3e} m at t = {:.3} s ({} state events, {} time events, stick_count {} vs CS \
         {cs_sticks}); at h = {:e} s: {e_coarse:.3e} m (ratio {:.1})",
        (k_fine + 1) as f64 * H,
        fine.state_events,
        fine.time_events,
        fine.stick_count,
        2.0 * RK4_STEP,
        e_coarse / e_fine
    );
    assert!(
        cs_sticks >= 2,
        "the default case sticks in 0.5 s (CS stick_count {cs_sticks})"
    );
    assert_eq!(fine.stick_count, cs_sticks, "stick_count ME vs CS");
    assert_eq!(coarse.stick_count, cs_sticks, "stick_count ME (2h) vs CS");
    assert!(
        fine.time_events >= 3,
        "the period boundaries at k/7 s are time events ({})",
        fine.time_events
    );
    assert!(
        e_fine <= TOLERANCE,
        "max |ΔY_b| = {e_fine:e} m > {TOLERANCE:e} m at t = {:.3} s",
        (k_fine + 1) as f64 * H
    );
    assert!(
        e_coarse / e_fine >= 8.0,
        "halving the RK4 step divided the error by {:.1} only ({e_coarse:e} -> {e_fine:e}): \
         not RK4's h^4 truncation error",
        e_coarse / e_fine
    );
}

/// Y_b every H from the integrator's time to `until`, and the stick count there.
fn trajectory(
    host: &Host,
    inst: &mut InstanceME,
    me: &mut Integrator,
    until: f64,
) -> (Vec<f64>, i32) {
    let mut yb = Vec::new();
    let mut k = (me.t / H).round() as usize;
    while (k as f64) * H < until - 0.5 * H {
        k += 1;
        me.advance_to(inst, k as f64 * H, RK4_STEP);
        yb.push(me.x[0]);
    }
    (yb, stick_count(host, inst))
}

/// FMU states in Model Exchange through the crate: a state saved in continuous-time mode
/// mid-run (after stick-slip events) and set again gives the same rest of the run to the
/// bit; serialized, deserialized into a second ME instance and set there, the same again;
/// its continuous states are the saved ones. A Co-Simulation instance refuses it.
#[test]
fn model_exchange_fmu_state_rolls_back_to_the_bit() {
    let host = Host::load();
    let (mut inst, mut me) = Integrator::start(&host, "me-state");
    me.advance_to(&mut inst, 0.2, RK4_STEP);
    assert!(
        me.state_events >= 2,
        "events before the save ({})",
        me.state_events
    );
    let saved_host = me;
    let state = inst
        .get_fmu_state()
        .expect("fmi2GetFMUstate in continuous-time mode");
    let bytes = inst
        .serialize_fmu_state(&state)
        .expect("fmi2SerializeFMUstate");
    let first = trajectory(&host, &mut inst, &mut me, 0.3);
    assert!(
        me.state_events > saved_host.state_events,
        "events after the save"
    );
    ok(inst.set_fmu_state(&state).ok(), "fmi2SetFMUstate");
    let mut x = [0.0; NX];
    ok(
        ModelExchange::get_continuous_states(&mut inst, &mut x),
        "fmi2GetContinuousStates",
    );
    assert_eq!(
        x.map(f64::to_bits),
        saved_host.x.map(f64::to_bits),
        "states after fmi2SetFMUstate"
    );
    let mut me = saved_host;
    let again = trajectory(&host, &mut inst, &mut me, 0.3);
    assert_eq!(first.1, again.1, "stick_count after the rollback");
    let bits = |v: &[f64]| v.iter().map(|y| y.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&first.0), bits(&again.0), "Y_b after the rollback");

    let (mut other, _) = Integrator::start(&host, "me-other");
    let foreign = other
        .deserialize_fmu_state(&bytes)
        .expect("fmi2DeSerializeFMUstate");
    ok(
        other.set_fmu_state(&foreign).ok(),
        "fmi2SetFMUstate (deserialized)",
    );
    let mut me = saved_host;
    let third = trajectory(&host, &mut other, &mut me, 0.3);
    assert_eq!(bits(&first.0), bits(&third.0), "Y_b in the second instance");
    assert_eq!(first.1, third.1, "stick_count in the second instance");
    eprintln!(
        "ME FMU state: saved at t = 0.2 s after {} state events, {} Y_b points to 0.3 s \
         identical after the rollback and in a second instance ({} bytes)",
        saved_host.state_events,
        first.0.len(),
        bytes.len()
    );

    let mut cs = host.instantiate("cs-state");
    let foreign = cs.deserialize_fmu_state(&bytes);
    let refused = match foreign {
        Err(_) => true,
        Ok(st) => cs.set_fmu_state(&st).is_error(),
    };
    assert!(
        refused,
        "a Co-Simulation instance took a Model Exchange state"
    );
}
