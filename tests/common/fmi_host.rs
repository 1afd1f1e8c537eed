//! The host of the fmi_host tests (tests/fmi_host/): the BUILT FMU (target/fmu/FrictionWedge.fmu)
//! loaded and driven through a real FMI 2.0 importer, the `fmi` crate: the archive is
//! unpacked, modelDescription.xml parsed, the shared library dlopen'ed and called through its
//! C symbols, exactly as a co-simulation master would. Nothing here links the FMU's FFI layer
//! directly.
//!
//! tests/fmi_host/main.rs includes this one with `#[path]` as `host` (it is not a submodule of
//! `common`: the physics tests load no FMU).

#![allow(dead_code)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::schema::{Causality, ScalarVariableElement};
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use fmi::traits::FmiImport;

/// The C host of the fuzzer; here only for the target directory.
#[path = "../fuzz/ffi.rs"]
#[allow(dead_code)]
mod ffi;

/// Communication step of every run [s].
pub const H: f64 = 1e-3;
/// Steps of the 2 s default experiment.
pub const STEPS: usize = 2000;
/// Defaults that the tests' references are written against (the brief, not the FMU).
pub const AMPLITUDE: f64 = 0.015;
pub const FREQUENCY: f64 = 7.0;

/// The communication point before step `k` as a typical master computes it.
pub fn tc(k: usize) -> f64 {
    k as f64 * H
}

// ---------------------------------------------------------------------------------------
// Locating and loading the FMU
// ---------------------------------------------------------------------------------------

pub fn fmu_path() -> PathBuf {
    let p = ffi::target_dir().join("fmu").join("FrictionWedge.fmu");
    if !p.is_file() {
        panic!(
            "the built FMU is missing: {} does not exist.\n\
             Build it first with `scripts/build-fmu --host-only` (from {}), then run \
             `cargo test --release --test fmi_host` again.",
            p.display(),
            env!("CARGO_MANIFEST_DIR")
        );
    }
    p
}

/// A hint appended to comparison failures when a source file is newer than the FMU (a
/// stale FMU compared against a freshly compiled library is not an FFI bug).
pub fn stale_hint() -> String {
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
pub struct Host {
    pub import: Fmi2Import,
    pub vrs: HashMap<String, u32>,
    real_outputs: Vec<u32>,
    integer_outputs: Vec<u32>,
    boolean_outputs: Vec<u32>,
}

/// Every output of one communication point, Reals as bit patterns.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Outs {
    reals: Vec<u64>,
    integers: Vec<i32>,
    booleans: Vec<i32>,
}

impl Host {
    pub fn load() -> Self {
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

    pub fn vr(&self, name: &str) -> u32 {
        *self
            .vrs
            .get(name)
            .unwrap_or_else(|| panic!("modelDescription.xml has no variable '{name}'"))
    }

    pub fn instantiate(&self, name: &str) -> InstanceCS {
        self.import
            .instantiate_cs(name, false, false)
            .unwrap_or_else(|e| panic!("fmi2Instantiate({name}) failed: {e}"))
    }

    /// setupExperiment(0, 2) + enter + exit initialization, each must return fmi2OK.
    pub fn initialize(inst: &mut InstanceCS) {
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

    pub fn initialized(&self, name: &str) -> InstanceCS {
        let mut inst = self.instantiate(name);
        Self::initialize(&mut inst);
        inst
    }

    pub fn real(&self, inst: &mut InstanceCS, name: &str) -> f64 {
        let mut v = [f64::NAN];
        ok(inst.get_real(&[self.vr(name)], &mut v), "fmi2GetReal");
        v[0]
    }

    pub fn outs(&self, inst: &mut InstanceCS) -> Outs {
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
    pub fn run(&self, inst: &mut InstanceCS, from: usize, to: usize) -> Vec<Outs> {
        (from..to)
            .map(|k| {
                step_ok(inst, k);
                self.outs(inst)
            })
            .collect()
    }
}

pub fn ok(r: Result<Fmi2Res, Fmi2Error>, what: &str) {
    match r {
        Ok(Fmi2Res::OK) => {}
        other => panic!("{what} returned {other:?}, expected fmi2OK"),
    }
}

pub fn step_ok(inst: &InstanceCS, k: usize) {
    match inst.do_step(tc(k), H, true) {
        Ok(Fmi2Res::OK) => {}
        other => panic!("fmi2DoStep({}, {H}) returned {other:?}", tc(k)),
    }
}

pub fn is_error<T>(r: Result<T, Fmi2Error>, what: &str) {
    match r {
        Err(Fmi2Error::Error) => {}
        Err(e) => panic!("{what}: expected fmi2Error, got {e:?}"),
        Ok(_) => panic!("{what}: expected fmi2Error, got success"),
    }
}

/// First index at which two output sequences differ, with both values.
pub fn assert_same_runs(a: &[Outs], b: &[Outs], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths differ");
    if let Some(k) = (0..a.len()).find(|&k| a[k] != b[k]) {
        panic!(
            "{what}: first difference after step {k}:\n  {:?}\nvs\n  {:?}",
            a[k], b[k]
        );
    }
}
