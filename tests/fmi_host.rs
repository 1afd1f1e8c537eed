//! The BUILT FMU (target/fmu/FrictionWedge.fmu) loaded and driven through a real FMI 2.0
//! importer, the `fmi` crate: the archive is unpacked, modelDescription.xml parsed, the
//! shared library dlopen'ed and called through its C symbols, exactly as a co-simulation
//! master would. Nothing here links the FMU's FFI layer directly.
//!
//! Build the FMU first: `scripts/build-fmu --skip-windows`, then
//! `cargo test --release --test fmi_host`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::schema::{Causality, ScalarVariableElement};
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use fmi::traits::{FmiImport, FmiStatus};

use friction_wedge::model::Parameters;
use friction_wedge::solver::{Excitation, Simulator, SolverOptions};

/// The C host of the fuzzer; here only for the target directory.
#[path = "fuzz/ffi.rs"]
#[allow(dead_code)]
mod ffi;

/// Communication step of every run [s].
const H: f64 = 1e-3;
/// Steps of the 2 s default experiment.
const STEPS: usize = 2000;
/// Defaults that the references below are written against (the brief, not the FMU).
const AMPLITUDE: f64 = 0.015;
const FREQUENCY: f64 = 7.0;

/// The communication point before step `k` as a typical master computes it.
fn tc(k: usize) -> f64 {
    k as f64 * H
}

// ---------------------------------------------------------------------------------------
// Locating and loading the FMU
// ---------------------------------------------------------------------------------------

fn fmu_path() -> PathBuf {
    let p = ffi::target_dir().join("fmu").join("FrictionWedge.fmu");
    if !p.is_file() {
        panic!(
            "the built FMU is missing: {} does not exist.\n\
             Build it first with `scripts/build-fmu --skip-windows` (from {}), then run \
             `cargo test --release --test fmi_host` again.",
            p.display(),
            env!("CARGO_MANIFEST_DIR")
        );
    }
    p
}

/// A hint appended to comparison failures when a source file is newer than the FMU (a
/// stale FMU compared against a freshly compiled library is not an FFI bug).
fn stale_hint() -> String {
    fn newest(dir: &Path, acc: &mut Option<std::time::SystemTime>) {
        let Ok(rd) = std::fs::read_dir(dir) else {
            return;
        };
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                newest(&p, acc);
            } else if let Ok(m) = e.metadata().and_then(|m| m.modified()) {
                if acc.is_none_or(|a| m > a) {
                    *acc = Some(m);
                }
            }
        }
    }
    let fmu = std::fs::metadata(fmu_path())
        .and_then(|m| m.modified())
        .ok();
    let mut src = None;
    newest(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"), &mut src);
    match (fmu, src) {
        (Some(f), Some(s)) if s > f => " [NOTE: a file in src/ is newer than the FMU; \
             rebuild it with scripts/build-fmu before trusting this failure]"
            .to_string(),
        _ => String::new(),
    }
}

/// One loaded copy of the FMU: each `Host::load` unpacks the archive into its own
/// temporary directory, so two hosts dlopen two distinct files (two copies of the
/// library's statics).
struct Host {
    import: Fmi2Import,
    vrs: HashMap<String, u32>,
    real_outputs: Vec<u32>,
    integer_outputs: Vec<u32>,
    boolean_outputs: Vec<u32>,
}

/// Every output of one communication point, Reals as bit patterns.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Outs {
    reals: Vec<u64>,
    integers: Vec<i32>,
    booleans: Vec<i32>,
}

impl Host {
    fn load() -> Self {
        let path = fmu_path();
        let import: Fmi2Import = fmi::import::from_path(&path)
            .unwrap_or_else(|e| panic!("the fmi crate cannot import {}: {e}", path.display()));
        let md = import.model_description();
        assert_eq!(md.fmi_version, "2.0");
        assert!(
            md.co_simulation.is_some(),
            "modelDescription.xml declares no <CoSimulation>"
        );
        let mut vrs = HashMap::new();
        let (mut real_outputs, mut integer_outputs, mut boolean_outputs) = (vec![], vec![], vec![]);
        for v in md.get_model_variables() {
            assert!(
                vrs.insert(v.name.clone(), v.value_reference).is_none(),
                "variable name {} appears twice",
                v.name
            );
            if v.causality == Causality::Output {
                match v.elem {
                    ScalarVariableElement::Real(_) => real_outputs.push(v.value_reference),
                    ScalarVariableElement::Integer(_) => integer_outputs.push(v.value_reference),
                    ScalarVariableElement::Boolean(_) => boolean_outputs.push(v.value_reference),
                    _ => {}
                }
            }
        }
        assert!(!real_outputs.is_empty() && !integer_outputs.is_empty());
        Self {
            import,
            vrs,
            real_outputs,
            integer_outputs,
            boolean_outputs,
        }
    }

    fn vr(&self, name: &str) -> u32 {
        *self
            .vrs
            .get(name)
            .unwrap_or_else(|| panic!("modelDescription.xml has no variable '{name}'"))
    }

    fn instantiate(&self, name: &str) -> InstanceCS {
        self.import
            .instantiate_cs(name, false, false)
            .unwrap_or_else(|e| panic!("fmi2Instantiate({name}) failed: {e}"))
    }

    /// setupExperiment(0, 2) + enter + exit initialization, each must return fmi2OK.
    fn initialize(inst: &mut InstanceCS) {
        ok(
            Common::setup_experiment(inst, None, 0.0, Some(2.0)),
            "fmi2SetupExperiment",
        );
        ok(
            Common::enter_initialization_mode(inst),
            "fmi2EnterInitializationMode",
        );
        ok(
            Common::exit_initialization_mode(inst),
            "fmi2ExitInitializationMode",
        );
    }

    fn initialized(&self, name: &str) -> InstanceCS {
        let mut inst = self.instantiate(name);
        Self::initialize(&mut inst);
        inst
    }

    fn real(&self, inst: &mut InstanceCS, name: &str) -> f64 {
        let mut v = [f64::NAN];
        ok(inst.get_real(&[self.vr(name)], &mut v), "fmi2GetReal");
        v[0]
    }

    fn outs(&self, inst: &mut InstanceCS) -> Outs {
        let mut reals = vec![0.0; self.real_outputs.len()];
        let mut integers = vec![0; self.integer_outputs.len()];
        let mut booleans = vec![0; self.boolean_outputs.len()];
        ok(inst.get_real(&self.real_outputs, &mut reals), "fmi2GetReal");
        ok(
            inst.get_integer(&self.integer_outputs, &mut integers),
            "fmi2GetInteger",
        );
        ok(
            inst.get_boolean(&self.boolean_outputs, &mut booleans),
            "fmi2GetBoolean",
        );
        Outs {
            reals: reals.iter().map(|x| x.to_bits()).collect(),
            integers,
            booleans,
        }
    }

    /// Steps `from..to` (communication points tc(k)), returning the outputs after each.
    fn run(&self, inst: &mut InstanceCS, from: usize, to: usize) -> Vec<Outs> {
        (from..to)
            .map(|k| {
                step_ok(inst, k);
                self.outs(inst)
            })
            .collect()
    }
}

fn ok(r: Result<Fmi2Res, Fmi2Error>, what: &str) {
    match r {
        Ok(Fmi2Res::OK) => {}
        other => panic!("{what} returned {other:?}, expected fmi2OK"),
    }
}

fn step_ok(inst: &InstanceCS, k: usize) {
    match inst.do_step(tc(k), H, true) {
        Ok(Fmi2Res::OK) => {}
        other => panic!("fmi2DoStep({}, {H}) returned {other:?}", tc(k)),
    }
}

fn is_error<T>(r: Result<T, Fmi2Error>, what: &str) {
    match r {
        Err(Fmi2Error::Error) => {}
        Err(e) => panic!("{what}: expected fmi2Error, got {e:?}"),
        Ok(_) => panic!("{what}: expected fmi2Error, got success"),
    }
}

/// First index at which two output sequences differ, with both values.
fn assert_same_runs(a: &[Outs], b: &[Outs], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths differ");
    if let Some(k) = (0..a.len()).find(|&k| a[k] != b[k]) {
        panic!(
            "{what}: first difference after step {k}:\n  {:?}\nvs\n  {:?}",
            a[k], b[k]
        );
    }
}

// ---------------------------------------------------------------------------------------
// 1. Default experiment through the host; the excitation against its closed form
// ---------------------------------------------------------------------------------------

#[test]
fn default_run_through_host_excitation_is_the_cosine() {
    let host = Host::load();
    let mut inst = host.initialized("default");
    let (yb, ys, vs, as_) = (
        host.vr("bolster_displacement"),
        host.vr("excitation_displacement"),
        host.vr("excitation_velocity"),
        host.vr("excitation_acceleration"),
    );
    let w = 2.0 * std::f64::consts::PI * FREQUENCY;
    let check = |t: f64, v: [f64; 4]| {
        let (s, c) = (w * t).sin_cos();
        let (y, dy, ddy) = (AMPLITUDE * c, -AMPLITUDE * w * s, -AMPLITUDE * w * w * c);
        assert!(
            (v[1] - y).abs() <= 1e-12,
            "t = {t}: excitation_displacement = {:e}, A cos(2π f t) = {y:e} (diff {:e})",
            v[1],
            v[1] - y
        );
        // Same relative accuracy for the derivatives (scaled by ω, ω²).
        assert!(
            (v[2] - dy).abs() <= 1e-12 * w,
            "t = {t}: excitation_velocity {} vs {dy}",
            v[2]
        );
        assert!(
            (v[3] - ddy).abs() <= 1e-12 * w * w,
            "t = {t}: excitation_acceleration {} vs {ddy}",
            v[3]
        );
        assert!(v[0].is_finite(), "t = {t}: bolster_displacement = {}", v[0]);
    };
    let mut v = [0.0; 4];
    ok(inst.get_real(&[yb, ys, vs, as_], &mut v), "fmi2GetReal");
    check(0.0, v);
    let mut yb_min = f64::INFINITY;
    let mut yb_max = f64::NEG_INFINITY;
    for k in 0..STEPS {
        step_ok(&inst, k);
        ok(inst.get_real(&[yb, ys, vs, as_], &mut v), "fmi2GetReal");
        check(tc(k) + H, v);
        yb_min = yb_min.min(v[0]);
        yb_max = yb_max.max(v[0]);
    }
    // The bolster must actually move (not a frozen or zero output): the excitation is
    // 15 mm, so relative motion of well above 0.1 mm is expected.
    assert!(
        yb_max - yb_min > 1e-4,
        "bolster_displacement barely moves: range [{yb_min:e}, {yb_max:e}]"
    );
    let t = CoSimulation::last_successful_time(&mut inst).expect("fmi2GetRealStatus");
    assert!(
        (t - 2.0).abs() < 1e-12,
        "lastSuccessfulTime = {t} after 2000 steps of 1 ms"
    );
    ok(Common::terminate(&mut inst), "fmi2Terminate");
    // Outputs stay readable after fmi2Terminate.
    ok(
        inst.get_real(&[ys], &mut v[..1]),
        "fmi2GetReal after Terminate",
    );
}

/// The start values the host reads from modelDescription.xml are the values the binary
/// holds before initialization (a host that trusts the XML gets the same model).
#[test]
fn xml_start_values_match_the_binary() {
    let host = Host::load();
    let mut inst = host.instantiate("starts");
    ok(
        Common::setup_experiment(&mut inst, None, 0.0, None),
        "fmi2SetupExperiment",
    );
    ok(
        Common::enter_initialization_mode(&mut inst),
        "fmi2EnterInitializationMode",
    );
    let mut n = 0;
    for v in host.import.model_description().get_model_variables() {
        if !matches!(v.causality, Causality::Parameter | Causality::Input) {
            continue;
        }
        match &v.elem {
            ScalarVariableElement::Real(r) => {
                let start = r.start.unwrap_or_else(|| panic!("{} has no start", v.name));
                let mut x = [f64::NAN];
                ok(inst.get_real(&[v.value_reference], &mut x), &v.name);
                assert_eq!(x[0].to_bits(), start.to_bits(), "{}", v.name);
                n += 1;
            }
            ScalarVariableElement::Integer(i) => {
                let start = i.start.unwrap_or_else(|| panic!("{} has no start", v.name));
                let mut x = [i32::MIN];
                ok(inst.get_integer(&[v.value_reference], &mut x), &v.name);
                assert_eq!(x[0], start, "{}", v.name);
                n += 1;
            }
            _ => {}
        }
    }
    assert_eq!(n, 24, "parameters + inputs checked");
    // And the defaults the library documents are those of the XML.
    assert_eq!(host.real(&mut inst, "excitation_amplitude"), AMPLITUDE);
    assert_eq!(host.real(&mut inst, "excitation_frequency"), FREQUENCY);
    assert_eq!(
        host.real(&mut inst, "bolster_mass"),
        Parameters::default().bolster_mass
    );
}

// ---------------------------------------------------------------------------------------
// 2. Host vs the library API: the FFI layer adds nothing
// ---------------------------------------------------------------------------------------

#[test]
fn host_run_is_bitwise_the_library_run() {
    let host = Host::load();
    let mut inst = host.initialized("ffi");
    let yb = host.vr("bolster_displacement");
    let mut sim = Simulator::new(
        Parameters::default(),
        Excitation::default(),
        SolverOptions::default(),
        0.0,
        0.0,
    )
    .expect("the library rejects its own defaults");
    let mut v = [0.0];
    ok(inst.get_real(&[yb], &mut v), "fmi2GetReal");
    assert_eq!(
        v[0].to_bits(),
        sim.outputs().bolster_displacement.to_bits(),
        "initial bolster_displacement: FMU {:e} vs library {:e}{}",
        v[0],
        sim.outputs().bolster_displacement,
        stale_hint()
    );
    for k in 0..STEPS {
        step_ok(&inst, k);
        ok(inst.get_real(&[yb], &mut v), "fmi2GetReal");
        // The FMU's step ends at currentCommunicationPoint + communicationStepSize.
        sim.advance_to(tc(k) + H, &mut |_| {})
            .unwrap_or_else(|e| panic!("library advance_to({}) failed: {e:?}", tc(k) + H));
        let lib = sim.outputs().bolster_displacement;
        assert!(
            v[0].to_bits() == lib.to_bits(),
            "t = {}: bolster_displacement through the host {:e} != library {:e} (diff {:e}){}",
            tc(k) + H,
            v[0],
            lib,
            v[0] - lib,
            stale_hint()
        );
    }
}

// ---------------------------------------------------------------------------------------
// 3. FMU state: get/set, serialize/deserialize into a separately loaded copy
// ---------------------------------------------------------------------------------------

#[test]
fn fmu_state_get_set_and_serialize_into_another_load() {
    let host = Host::load();
    let caps = host
        .import
        .model_description()
        .co_simulation
        .as_ref()
        .unwrap();
    assert_eq!(
        (caps.can_get_and_set_fmu_state, caps.can_serialize_fmu_state),
        (Some(true), Some(true))
    );
    let mut a = host.initialized("a");
    let half = STEPS / 4; // 0.5 s
    let full = STEPS / 2; // 1.0 s
    host.run(&mut a, 0, half);
    let at_half = host.outs(&mut a);
    let saved = a.get_fmu_state().expect("fmi2GetFMUstate");
    let first = host.run(&mut a, half, full);

    // Restore, check the outputs are those of 0.5 s, run again.
    ok(a.set_fmu_state(&saved).ok(), "fmi2SetFMUstate");
    assert_eq!(
        host.outs(&mut a),
        at_half,
        "outputs right after fmi2SetFMUstate"
    );
    let again = host.run(&mut a, half, full);
    assert_same_runs(&first, &again, "0.5 s -> 1 s after fmi2SetFMUstate");

    // Restoring twice from the same state works too (the state is not consumed).
    ok(
        a.set_fmu_state(&saved).ok(),
        "fmi2SetFMUstate (second time)",
    );
    let third = host.run(&mut a, half, half + 50);
    assert_same_runs(&first[..50], &third, "second restore");

    // Serialize, and deserialize into an instance of a separately loaded copy.
    let bytes = a
        .serialize_fmu_state(&saved)
        .expect("fmi2SerializeFMUstate");
    assert!(!bytes.is_empty());
    let other = Host::load();
    assert_ne!(
        other.import.archive_path(),
        host.import.archive_path(),
        "the second load must unpack (and dlopen) its own copy"
    );
    let mut b = other.instantiate("b");
    let state_b = b
        .deserialize_fmu_state(&bytes)
        .expect("fmi2DeSerializeFMUstate");
    ok(b.set_fmu_state(&state_b).ok(), "fmi2SetFMUstate on b");
    assert_eq!(other.outs(&mut b), at_half, "b's outputs after restore");
    let from_b = other.run(&mut b, half, full);
    assert_same_runs(&first, &from_b, "deserialized into a second load");

    // The round trip is stable: b serializes the state it was given to the same bytes.
    assert_eq!(
        b.serialize_fmu_state(&state_b).expect("serialize on b"),
        bytes,
        "serialize(deserialize(x)) != x"
    );

    // A corrupted blob is refused, not loaded, and b is unharmed.
    let mut bad = bytes.clone();
    let mid = bad.len() / 2;
    bad[mid] ^= 0x55;
    is_error(b.deserialize_fmu_state(&bad), "deserialize corrupted blob");
    is_error(
        b.deserialize_fmu_state(&bytes[..bytes.len() - 1]),
        "deserialize truncated blob",
    );
    is_error(b.deserialize_fmu_state(&[]), "deserialize empty blob");
    ok(
        b.set_fmu_state(&state_b).ok(),
        "fmi2SetFMUstate after refusals",
    );
    assert_eq!(other.outs(&mut b), at_half);
}

/// fmi2Reset brings an instance back to a fresh one: the same run again.
#[test]
fn reset_gives_the_same_run_again() {
    let host = Host::load();
    let mut inst = host.initialized("reset");
    let first = host.run(&mut inst, 0, 300);
    ok(Common::terminate(&mut inst), "fmi2Terminate");
    ok(Common::reset(&mut inst), "fmi2Reset");
    Host::initialize(&mut inst);
    let second = host.run(&mut inst, 0, 300);
    assert_same_runs(&first, &second, "after fmi2Reset");
}

// ---------------------------------------------------------------------------------------
// 4. Wrong sequences: fmi2Error, no crash, the instance unharmed
// ---------------------------------------------------------------------------------------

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

// ---------------------------------------------------------------------------------------
// 5. Independent instances
// ---------------------------------------------------------------------------------------

/// Instance B gets other parameters, so any leak between the two instances shows.
fn instantiate_b(host: &Host, name: &str) -> InstanceCS {
    let mut b = host.instantiate(name);
    ok(
        b.set_real(
            &[
                host.vr("excitation_frequency"),
                host.vr("excitation_amplitude"),
                host.vr("bolster_mass"),
            ],
            &[5.0, 0.01, 0.9],
        ),
        "setReal on b",
    );
    Host::initialize(&mut b);
    b
}

/// The default instance a and the differently parameterized b, each run alone for n steps.
fn alone_runs(host: &Host, n: usize) -> (Vec<Outs>, Vec<Outs>) {
    let alone_a = host.run(&mut host.initialized("alone a"), 0, n);
    let alone_b = host.run(&mut instantiate_b(host, "alone b"), 0, n);
    (alone_a, alone_b)
}

#[test]
fn interleaved_instances_equal_each_alone() {
    let host = Host::load();
    let n = 1000;
    let (alone_a, alone_b) = alone_runs(&host, n);
    assert_ne!(alone_a[n - 1], alone_b[n - 1], "a and b must differ");

    // Same loaded library (shared statics): instantiate both, then step alternately.
    let mut a = host.instantiate("a");
    let mut b = instantiate_b(&host, "b");
    Host::initialize(&mut a);
    let (mut ra, mut rb) = (vec![], vec![]);
    for k in 0..n {
        step_ok(&a, k);
        step_ok(&b, k);
        rb.push(host.outs(&mut b));
        ra.push(host.outs(&mut a));
    }
    assert_same_runs(&alone_a, &ra, "a interleaved with b");
    assert_same_runs(&alone_b, &rb, "b interleaved with a");

    // And one instance from each of two separately loaded copies.
    let other = Host::load();
    let mut a = host.initialized("a2");
    let mut b = instantiate_b(&other, "b2");
    let (mut ra, mut rb) = (vec![], vec![]);
    for k in 0..n {
        step_ok(&b, k);
        step_ok(&a, k);
        ra.push(host.outs(&mut a));
        rb.push(other.outs(&mut b));
    }
    assert_same_runs(&alone_a, &ra, "a (load 1) interleaved with b (load 2)");
    assert_same_runs(&alone_b, &rb, "b (load 2) interleaved with a (load 1)");
}

/// Two instances on two threads at once (canBeInstantiatedOnlyOncePerProcess="false"; each
/// instance used by one thread at a time, as FMI 2.0 allows).
#[test]
fn instances_on_two_threads_equal_each_alone() {
    let host = Host::load();
    let n = 1000;
    let (alone_a, alone_b) = alone_runs(&host, n);
    let (ra, rb) = std::thread::scope(|s| {
        let ta = s.spawn(|| {
            let mut a = host.initialized("thread a");
            host.run(&mut a, 0, n)
        });
        let tb = s.spawn(|| {
            let mut b = instantiate_b(&host, "thread b");
            host.run(&mut b, 0, n)
        });
        (ta.join().unwrap(), tb.join().unwrap())
    });
    assert_same_runs(&alone_a, &ra, "a on its own thread");
    assert_same_runs(&alone_b, &rb, "b on its own thread");
}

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
