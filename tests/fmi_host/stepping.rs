//! The built FMU through the `fmi` crate host (tests/common/fmi_host.rs): fmi2Discard at a contact
//! loss and the recovery, one long step against many short ones, debug logging changes
//! nothing; startTime and stopTime.

use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use fmi::traits::FmiStatus;

use crate::host::{assert_same_runs, is_error, ok, step_ok, tc, Host, FREQUENCY, H};

// ---------------------------------------------------------------------------------------
// Further host-level behavior
// ---------------------------------------------------------------------------------------

/// contact_loss_action = 1: fmi2Discard at the time a normal force reaches zero, with the
/// status functions of a discarded step, and recovery through fmi2SetFMUstate.
#[test]
fn discard_at_contact_loss_and_recovery() {
    let host = Host::load();
    let setup = |name: &str, action: i32| {
        let mut i = host.instantiate(name);
        ok(
            i.set_real(
                &[
                    host.vr("excitation_amplitude"),
                    host.vr("excitation_frequency"),
                ],
                &[0.05, FREQUENCY],
            ),
            "setReal",
        );
        ok(
            i.set_integer(&[host.vr("contact_loss_action")], &[action]),
            "setInteger",
        );
        Host::initialize(&mut i);
        i
    };
    let mut inst = setup("discard", 1);
    let start = inst.get_fmu_state().expect("fmi2GetFMUstate");
    let (ns, nb) = (
        host.vr("normal_force_wedge_side_frame"),
        host.vr("normal_force_wedge_bolster"),
    );
    let mut n = [0.0; 2];
    ok(inst.get_real(&[ns, nb], &mut n), "getReal");
    let scale = n[0].abs().max(n[1].abs());
    assert!(n[0] > 0.0 && n[1] > 0.0, "contact at the start: {n:?}");
    let mut discarded_at = None;
    for k in 0..200 {
        match inst.do_step(tc(k), H, true) {
            Ok(Fmi2Res::OK) => {}
            Err(Fmi2Error::Discard) => {
                discarded_at = Some(k);
                break;
            }
            other => panic!("doStep {k}: {other:?}"),
        }
    }
    let k = discarded_at.expect("a 50 mm excitation at 7 Hz must lose contact within 0.2 s");
    let lst = CoSimulation::last_successful_time(&mut inst).expect("lastSuccessfulTime");
    assert!(
        lst > tc(k) && lst < tc(k) + H,
        "lastSuccessfulTime {lst} not inside the discarded step ({}, {})",
        tc(k),
        tc(k) + H
    );
    assert_eq!(CoSimulation::terminated(&mut inst).ok(), Some(true));
    // The outputs are those at lastSuccessfulTime: one normal force is zero there (to
    // rounding relative to the force scale; its sign, hence contact_lost, is rounding).
    ok(inst.get_real(&[ns, nb], &mut n), "getReal after Discard");
    let smallest = n[0].min(n[1]);
    assert!(
        smallest.abs() <= 1e-9 * scale,
        "at the discard time min(N_s, N_b) = {smallest:e} should be 0 (scale {scale:e})"
    );
    is_error(inst.do_step(tc(k), H, true), "doStep after Discard");
    is_error(inst.do_step(lst, H, true), "doStep from lastSuccessfulTime");
    // Recovery: back to the start, and the same run again up to the discarded step.
    ok(
        inst.set_fmu_state(&start).ok(),
        "fmi2SetFMUstate after Discard",
    );
    let again = host.run(&mut inst, 0, k);
    let mut fresh = setup("fresh", 1);
    let reference = host.run(&mut fresh, 0, k);
    assert_same_runs(&reference, &again, "run after recovery");
    ok(Common::terminate(&mut inst), "fmi2Terminate");

    // contact_loss_action = 0: the same step completes with fmi2Warning.
    let cont = setup("continue", 0);
    for j in 0..k {
        step_ok(&cont, j);
    }
    match cont.do_step(tc(k), H, true) {
        Ok(Fmi2Res::Warning) => {}
        other => panic!("contact_loss_action = 0: expected fmi2Warning, got {other:?}"),
    }
}

/// canHandleVariableCommunicationStepSize: one 1 s step equals 1000 steps of 1 ms (the
/// solution is exact between events, so only rounding may differ).
#[test]
fn one_long_step_equals_many_short_steps() {
    let host = Host::load();
    let mut short = host.initialized("short");
    host.run(&mut short, 0, 1000);
    let mut long = host.initialized("long");
    ok(long.do_step(0.0, 1.0, true), "doStep(0, 1)");
    for name in [
        "bolster_displacement",
        "bolster_velocity",
        "excitation_displacement",
    ] {
        let (a, b) = (host.real(&mut short, name), host.real(&mut long, name));
        assert!(
            (a - b).abs() <= 1e-12,
            "{name}: 1000 x 1 ms {a:e} vs 1 x 1 s {b:e}"
        );
    }
    let ints = |i: &mut InstanceCS| {
        let mut v = [0; 2];
        ok(
            i.get_integer(
                &[host.vr("stick_count"), host.vr("completed_periods")],
                &mut v,
            ),
            "getInteger",
        );
        v
    };
    let (a, b) = (ints(&mut short), ints(&mut long));
    assert_eq!(a, b, "[stick_count, completed_periods]");
    assert_eq!(a[1], 7, "7 periods of 7 Hz in 1 s");
}

/// Debug logging (every event sent to the host's logger through the variadic callback)
/// changes nothing; an unknown category is refused.
#[test]
fn debug_logging_changes_nothing() {
    let host = Host::load();
    let reference = {
        let mut r = host.initialized("quiet");
        host.run(&mut r, 0, 500)
    };
    let mut inst = host
        .import
        .instantiate_cs("verbose", false, true)
        .expect("fmi2Instantiate");
    ok(
        Common::set_debug_logging(&mut inst, true, &["logAll"]),
        "fmi2SetDebugLogging",
    );
    is_error(
        Common::set_debug_logging(&mut inst, true, &["noSuchCategory"]),
        "fmi2SetDebugLogging unknown category",
    );
    Host::initialize(&mut inst);
    let run = host.run(&mut inst, 0, 500);
    assert_same_runs(&reference, &run, "with debug logging");
}

// ---------------------------------------------------------------------------------------
// startTime and stopTime
// ---------------------------------------------------------------------------------------

/// Instantiate, set up with `start`, initialize.
fn initialized_at(host: &Host, name: &str, start: f64) -> InstanceCS {
    let mut i = host.instantiate(name);
    ok(
        Common::setup_experiment(&mut i, None, start, None),
        "fmi2SetupExperiment",
    );
    ok(
        Common::enter_initialization_mode(&mut i),
        "fmi2EnterInitializationMode",
    );
    ok(
        Common::exit_initialization_mode(&mut i),
        "fmi2ExitInitializationMode",
    );
    i
}

/// startTime = 1 s is 7 whole periods of the 7 Hz excitation: with the same initial state
/// the system is time-invariant, so the run must be the run from 0 shifted by 1 s.
/// (Regression: at 0ed991e the first mode's closed form stayed rooted at t = 0.)
#[test]
fn nonzero_start_time_gives_the_shifted_run() {
    let host = Host::load();
    let n = 1000;
    let mut from0 = initialized_at(&host, "from 0", 0.0);
    let mut from1 = initialized_at(&host, "from 1", 1.0);
    let (yb, ys) = (
        host.vr("bolster_displacement"),
        host.vr("excitation_displacement"),
    );
    let mut worst = (0.0f64, 0usize);
    for k in 0..n {
        step_ok(&from0, k);
        match from1.do_step(1.0 + tc(k), H, true) {
            Ok(Fmi2Res::OK) => {}
            other => panic!("doStep({}) from startTime 1: {other:?}", 1.0 + tc(k)),
        }
        let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
        ok(from0.get_real(&[yb, ys], &mut a), "getReal");
        ok(from1.get_real(&[yb, ys], &mut b), "getReal");
        assert!(
            (a[1] - b[1]).abs() <= 1e-12,
            "excitation at local time {}: {} vs {}",
            tc(k) + H,
            a[1],
            b[1]
        );
        let d = (a[0] - b[0]).abs();
        if d > worst.0 {
            worst = (d, k);
        }
    }
    assert!(
        worst.0 <= 1e-10,
        "bolster_displacement from startTime 1 differs from the run from 0 by up to {:e} m \
         (after step {})",
        worst.0,
        worst.1
    );
    let stick = host.vr("stick_count");
    let (mut a, mut b) = ([0], [0]);
    ok(from0.get_integer(&[stick], &mut a), "getInteger");
    ok(from1.get_integer(&[stick], &mut b), "getInteger");
    assert_eq!(a, b, "stick_count after 1 s");
}

/// completed_periods counts "excitation periods completed since the start".
/// (Regression: before c6f4d4d the period boundaries were measured from t = 0, so with
/// startTime >= 1/f no period was ever completed.)
#[test]
fn completed_periods_count_from_a_nonzero_start_time() {
    let host = Host::load();
    let mut inst = initialized_at(&host, "periods", 1.0);
    for k in 0..1000 {
        match inst.do_step(1.0 + tc(k), H, true) {
            Ok(Fmi2Res::OK) => {}
            other => panic!("doStep: {other:?}"),
        }
    }
    let mut p = [0];
    ok(
        inst.get_integer(&[host.vr("completed_periods")], &mut p),
        "getInteger",
    );
    assert_eq!(
        p[0], 7,
        "periods of 7 Hz completed in the 1 s after startTime"
    );
    let rate = host.real(&mut inst, "isolation_rate");
    assert!(
        rate.is_finite() && rate != 0.0,
        "isolation_rate after 7 periods: {rate}"
    );
}

/// FMI 2.0, fmi2SetupExperiment: "if the environment tries to compute past stopTime the
/// FMU has to return fmi2Error".
#[test]
fn steps_past_stop_time_are_errors() {
    let host = Host::load();
    let mut inst = host.instantiate("stop");
    ok(
        Common::setup_experiment(&mut inst, None, 0.0, Some(10.5 * H)),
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
    for k in 0..10 {
        step_ok(&inst, k); // ends at 10 ms, before stopTime = 10.5 ms
    }
    // [10 ms, 11 ms] reaches past stopTime (no rounding question: 0.5 ms past).
    is_error(inst.do_step(tc(10), H, true), "doStep past stopTime");
    // The refused step changed nothing: a step that stays inside is still fine.
    ok(
        inst.do_step(tc(10), 0.25 * H, true),
        "doStep inside stopTime",
    );
}
