//! The built FMU through the `fmi` crate host (tests/common/fmi_host.rs): wrong call sequences and
//! arguments (calls before initialization, parameters set after it, unknown value references,
//! wrong communication points) return fmi2Error, do not crash, and leave the instance unharmed.

use fmi::fmi2::instance::{CoSimulation, Common};

use crate::host::{assert_same_runs, is_error, ok, tc, Host, Outs, AMPLITUDE, FREQUENCY, H};

/// The first outputs of an untouched default run, for "the instance is unharmed" checks.
fn reference_first_steps(host: &Host, n: usize) -> Vec<Outs> {
    let mut r = host.initialized("reference");
    host.run(&mut r, 0, n)
}

#[test]
fn do_step_before_initialization_is_an_error() {
    let host = Host::load();
    let reference = reference_first_steps(&host, 10);
    let mut inst = host.instantiate("early");
    is_error(inst.do_step(0.0, H, true), "doStep in Instantiated");
    let mut v = [0.0];
    is_error(
        inst.get_real(&[host.vr("bolster_displacement")], &mut v),
        "getReal of an output in Instantiated",
    );
    is_error(Common::terminate(&mut inst), "terminate in Instantiated");
    is_error(
        Common::exit_initialization_mode(&mut inst),
        "exitInitializationMode without enter",
    );
    ok(
        Common::setup_experiment(&mut inst, None, 0.0, Some(2.0)),
        "fmi2SetupExperiment",
    );
    ok(
        Common::enter_initialization_mode(&mut inst),
        "fmi2EnterInitializationMode",
    );
    is_error(inst.do_step(0.0, H, true), "doStep in InitializationMode");
    is_error(
        Common::enter_initialization_mode(&mut inst),
        "enterInitializationMode twice",
    );
    ok(
        Common::exit_initialization_mode(&mut inst),
        "fmi2ExitInitializationMode",
    );
    is_error(
        Common::setup_experiment(&mut inst, None, 0.0, None),
        "setupExperiment after initialization",
    );
    is_error(
        Common::exit_initialization_mode(&mut inst),
        "exitInitializationMode twice",
    );
    // None of it changed the model.
    let run = host.run(&mut inst, 0, 10);
    assert_same_runs(&reference, &run, "after the refused calls");
    ok(Common::terminate(&mut inst), "fmi2Terminate");
    is_error(inst.do_step(tc(10), H, true), "doStep after Terminate");
}

#[test]
fn set_parameter_after_initialization_is_an_error() {
    let host = Host::load();
    let reference = reference_first_steps(&host, 10);
    let (amp, mass, src) = (
        host.vr("excitation_amplitude"),
        host.vr("bolster_mass"),
        host.vr("excitation_source"),
    );

    // Before initialization a parameter is settable and takes effect.
    let mut changed = host.instantiate("changed");
    ok(changed.set_real(&[amp], &[0.01]), "setReal amplitude");
    Host::initialize(&mut changed);
    ok(changed.do_step(0.0, H, true), "doStep");
    let ys = host.real(&mut changed, "excitation_displacement");
    let want = 0.01 * (2.0 * std::f64::consts::PI * FREQUENCY * H).cos();
    assert!((ys - want).abs() <= 1e-12, "{ys} vs {want}");

    // After initialization: refused, for Real and Integer parameters.
    let mut inst = host.initialized("late");
    is_error(
        inst.set_real(&[amp], &[0.01]),
        "setReal parameter in StepComplete",
    );
    is_error(
        inst.set_real(&[mass], &[2.0]),
        "setReal parameter in StepComplete",
    );
    is_error(
        inst.set_integer(&[src], &[1]),
        "setInteger parameter in StepComplete",
    );
    // A mixed call (input + parameter) is refused whole.
    let input = host.vr("bolster_external_force");
    is_error(
        inst.set_real(&[input, amp], &[5.0, 0.01]),
        "setReal input + parameter",
    );
    assert_eq!(host.real(&mut inst, "excitation_amplitude"), AMPLITUDE);
    assert_eq!(host.real(&mut inst, "bolster_mass"), 0.7);
    assert_eq!(host.real(&mut inst, "bolster_external_force"), 0.0);
    // Outputs and calculated parameters are never settable.
    is_error(
        inst.set_real(&[host.vr("bolster_displacement")], &[1.0]),
        "setReal of an output",
    );
    is_error(
        inst.set_real(&[host.vr("natural_frequency")], &[1.0]),
        "setReal of a calculated parameter",
    );
    let run = host.run(&mut inst, 0, 10);
    assert_same_runs(&reference, &run, "after refused setReal");
    // After a step, still refused.
    is_error(
        inst.set_real(&[amp], &[0.01]),
        "setReal parameter after steps",
    );
    ok(Common::terminate(&mut inst), "fmi2Terminate");
    is_error(
        inst.set_real(&[input], &[1.0]),
        "setReal input in Terminated",
    );
}

#[test]
fn unknown_value_references_are_errors() {
    let host = Host::load();
    let reference = reference_first_steps(&host, 10);
    let known: Vec<u32> = host.vrs.values().copied().collect();
    let unknown = (0..1000u32).find(|v| !known.contains(v) && *v > 0).unwrap();
    assert!(!known.contains(&999_999));

    // Before initialization, a partly unknown setReal is refused whole (atomic).
    let mut inst = host.instantiate("unknown");
    let amp = host.vr("excitation_amplitude");
    is_error(
        inst.set_real(&[amp, 999_999], &[0.02, 1.0]),
        "setReal [known, unknown]",
    );
    is_error(inst.set_real(&[unknown], &[1.0]), "setReal unknown");
    is_error(inst.set_integer(&[999_999], &[1]), "setInteger unknown");
    is_error(inst.set_boolean(&[999_999], &[1]), "setBoolean unknown");
    Host::initialize(&mut inst);
    assert_eq!(
        host.real(&mut inst, "excitation_amplitude"),
        AMPLITUDE,
        "a refused setReal changed a value"
    );

    let mut r = [0.0; 2];
    is_error(inst.get_real(&[unknown], &mut r[..1]), "getReal unknown");
    is_error(
        inst.get_real(&[host.vr("bolster_displacement"), 999_999], &mut r),
        "getReal [known, unknown]",
    );
    let mut i = [0; 1];
    is_error(inst.get_integer(&[999_999], &mut i), "getInteger unknown");
    is_error(inst.get_boolean(&[999_999], &mut i), "getBoolean unknown");
    // A known reference of the wrong type is as unknown to that function.
    is_error(
        inst.get_integer(&[host.vr("bolster_displacement")], &mut i),
        "getInteger of a Real",
    );
    is_error(
        inst.get_real(&[host.vr("stick_count")], &mut r[..1]),
        "getReal of an Integer",
    );
    is_error(
        inst.get_boolean(&[host.vr("stick_count")], &mut i),
        "getBoolean of an Integer",
    );
    // The model has no String variables.
    let mut s = [std::ffi::CString::default()];
    is_error(inst.get_string(&[1], &mut s), "getString");
    let run = host.run(&mut inst, 0, 10);
    assert_same_runs(&reference, &run, "after unknown references");
}

#[test]
fn do_step_at_a_wrong_communication_point_is_an_error() {
    let host = Host::load();
    let reference = reference_first_steps(&host, 20);
    let inst = &mut host.initialized("tc");
    is_error(inst.do_step(0.5, H, true), "doStep tc = 0.5 at t = 0");
    is_error(inst.do_step(1e-6, H, true), "doStep tc = 1e-6 at t = 0");
    is_error(inst.do_step(-H, H, true), "doStep tc = -h at t = 0");
    is_error(inst.do_step(f64::NAN, H, true), "doStep tc = NaN");
    is_error(inst.do_step(f64::INFINITY, H, true), "doStep tc = inf");
    is_error(inst.do_step(0.0, 0.0, true), "doStep h = 0");
    is_error(inst.do_step(0.0, -H, true), "doStep h < 0");
    is_error(inst.do_step(0.0, f64::NAN, true), "doStep h = NaN");
    let mut run = host.run(inst, 0, 10);
    // Mid-run: replaying the last point, skipping one, going back to 0.
    is_error(inst.do_step(tc(9), H, true), "doStep at the previous point");
    is_error(inst.do_step(tc(11), H, true), "doStep one step ahead");
    is_error(inst.do_step(0.0, H, true), "doStep back at 0");
    run.extend(host.run(inst, 10, 20));
    assert_same_runs(&reference, &run, "after refused doSteps");
}
