//! The BUILT FMI 3.0 FMU (target/fmu/fmi3/FrictionWedge.fmu) through a Rust host that calls
//! its binary's fmi3 functions directly (the `fmi` crate 0.8 cannot import it: its FMI 3.0
//! schema refuses the `unit` attribute of a Float64), also under valgrind in scripts/test:
//! every output of every step equals the model driven natively with fmi2DoStep's arithmetic
//! (the step `(tc + h) - t`) to the bit, with and without Enumerations set; an FMU state set
//! again, and one serialized and deserialized into a second instance, continue to the bit.
//!
//! Build the FMU first: `scripts/build-fmu --host-only`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::ffi::{c_char, CStr, CString};
use std::io::Read;
use std::path::PathBuf;
use std::sync::Mutex;

use fmi3_slave::abi::*;
use fmi_core::variables::{BaseType, Causality};
use fmi_core::{CoSimulation as _, Experiment, Interface, LogCategory, LogSink, Model, StepStop};
use friction_wedge::fmu::{FrictionWedge, INFO};

const H: f64 = 1e-3;

/// The packed x86_64-linux binary, written once to a temporary file and opened.
fn library() -> &'static libloading::Library {
    static LIB: std::sync::OnceLock<libloading::Library> = std::sync::OnceLock::new();
    LIB.get_or_init(|| {
        let target = std::env::var_os("CARGO_TARGET_DIR")
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"));
        let fmu = target.join("fmu/fmi3/FrictionWedge.fmu");
        let file = std::fs::File::open(&fmu).unwrap_or_else(|e| {
            panic!(
                "{}: {e}; build it with scripts/build-fmu --host-only",
                fmu.display()
            )
        });
        let mut zip = zip::ZipArchive::new(file).unwrap();
        let mut bytes = Vec::new();
        let mut entry = zip
            .by_name("binaries/x86_64-linux/FrictionWedge.so")
            .unwrap();
        entry.read_to_end(&mut bytes).unwrap();
        let so = std::env::temp_dir().join(format!("fmi3_host-{}.so", std::process::id()));
        std::fs::write(&so, bytes).unwrap();
        // SAFETY: loading the FMU's shared library runs its initializers; it is the code under test.
        let lib = unsafe { libloading::Library::new(&so) }.unwrap();
        let _ = std::fs::remove_file(&so);
        lib
    })
}

/// The function `name` of the binary with the type `T` (the header's prototype).
fn sym<T: Copy>(name: &str) -> T {
    let name = CString::new(name).unwrap();
    // SAFETY: the caller names the prototype of the fmi3 function `name`.
    unsafe { *library().get::<T>(name.as_bytes_with_nul()).unwrap() }
}

type Instantiate = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    bool,
    bool,
    bool,
    bool,
    *const u32,
    usize,
    fmi3InstanceEnvironment,
    fmi3LogMessageCallback,
    fmi3IntermediateUpdateCallback,
) -> fmi3Instance;
type OfInstance = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
type Get<T> = unsafe extern "C" fn(fmi3Instance, *const u32, usize, *mut T, usize) -> fmi3Status;
type Set<T> = unsafe extern "C" fn(fmi3Instance, *const u32, usize, *const T, usize) -> fmi3Status;
type DoStep = unsafe extern "C" fn(
    fmi3Instance,
    f64,
    f64,
    bool,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut f64,
) -> fmi3Status;
type EnterInit = unsafe extern "C" fn(fmi3Instance, bool, f64, f64, bool, f64) -> fmi3Status;
type StatePtr = unsafe extern "C" fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status;
type StateSet = unsafe extern "C" fn(fmi3Instance, fmi3FMUState) -> fmi3Status;
type StateSize = unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut usize) -> fmi3Status;
type Serialize = unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut u8, usize) -> fmi3Status;
type Deserialize =
    unsafe extern "C" fn(fmi3Instance, *const u8, usize, *mut fmi3FMUState) -> fmi3Status;

/// Error messages logged by every instance.
static ERRORS: Mutex<Vec<String>> = Mutex::new(Vec::new());

unsafe extern "C" fn log(_: fmi3InstanceEnvironment, s: fmi3Status, _: fmi3String, m: fmi3String) {
    if s == fmi3Status_fmi3Error {
        let text = unsafe { CStr::from_ptr(m as *const c_char) }
            .to_string_lossy()
            .into_owned();
        ERRORS.lock().unwrap().push(text);
    }
}

fn ok(status: fmi3Status, what: &str) {
    assert_eq!(status, fmi3Status_fmi3OK, "{what}");
}

/// An initialized instance with the Enumeration codes `codes` set through fmi3SetInt64.
fn initialized(codes: &[(u32, i64)]) -> fmi3Instance {
    let token = CString::new(fmi3_slave::model_description::instantiation_token(&INFO)).unwrap();
    let c = unsafe {
        sym::<Instantiate>("fmi3InstantiateCoSimulation")(
            c"fw3".as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            Some(log),
            None,
        )
    };
    assert!(!c.is_null());
    unsafe {
        ok(
            sym::<EnterInit>("fmi3EnterInitializationMode")(c, false, 0.0, 0.0, false, 0.0),
            "init",
        );
        for &(vr, code) in codes {
            ok(
                sym::<Set<i64>>("fmi3SetInt64")(c, &vr, 1, &code, 1),
                "fmi3SetInt64",
            );
        }
        ok(sym::<OfInstance>("fmi3ExitInitializationMode")(c), "exit");
    }
    c
}

fn outputs(base: BaseType) -> Vec<u32> {
    let out = INFO
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output);
    out.filter(|v| v.kind.base() == base && v.codes.is_none())
        .map(|v| v.value_reference)
        .collect()
}

/// Every output as bits (Float64, Int32, Boolean).
fn row(c: fmi3Instance) -> Vec<u64> {
    let (f, i, b) = (
        outputs(BaseType::Float64),
        outputs(BaseType::Int32),
        outputs(BaseType::Boolean),
    );
    let (mut fv, mut iv, mut bv) = (vec![0.0; f.len()], vec![0; i.len()], vec![false; b.len()]);
    unsafe {
        ok(
            sym::<Get<f64>>("fmi3GetFloat64")(c, f.as_ptr(), f.len(), fv.as_mut_ptr(), f.len()),
            "f",
        );
        ok(
            sym::<Get<i32>>("fmi3GetInt32")(c, i.as_ptr(), i.len(), iv.as_mut_ptr(), i.len()),
            "i",
        );
        ok(
            sym::<Get<bool>>("fmi3GetBoolean")(c, b.as_ptr(), b.len(), bv.as_mut_ptr(), b.len()),
            "b",
        );
    }
    let f = fv.iter().map(|x| x.to_bits());
    f.chain(iv.iter().map(|&x| x as u64))
        .chain(bv.iter().map(|&x| x as u64))
        .collect()
}

fn step(c: fmi3Instance, k: usize) {
    let (mut event, mut terminate, mut early, mut last) = (true, true, true, 0.0);
    let tc = k as f64 * H;
    let s = unsafe {
        sym::<DoStep>("fmi3DoStep")(
            c,
            tc,
            H,
            false,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        )
    };
    ok(s, "fmi3DoStep");
    assert!(!(event || terminate || early) && last == tc + H);
}

struct Quiet;

impl LogSink for Quiet {
    fn enabled(&self, _: LogCategory) -> bool {
        false
    }
    fn log(&self, _: LogCategory, _: &str) {}
}

/// The outputs of the model driven natively, as fmi2DoStep drives it.
fn native(codes: &[(u32, i64)], steps: usize) -> Vec<Vec<u64>> {
    let mut m = FrictionWedge::new(Interface::CoSimulation);
    for &(vr, code) in codes {
        m.set_int32(vr, code as i32).unwrap();
    }
    m.initialize(&Experiment::starting_at(0.0), &Quiet).unwrap();
    let row = |m: &FrictionWedge| -> Vec<u64> {
        let f = outputs(BaseType::Float64)
            .into_iter()
            .map(|vr| m.get_float64(vr).unwrap().to_bits());
        let i = outputs(BaseType::Int32)
            .into_iter()
            .map(|vr| m.get_int32(vr).unwrap() as u64);
        let b = outputs(BaseType::Boolean)
            .into_iter()
            .map(|vr| m.get_boolean(vr).unwrap() as u64);
        f.chain(i).chain(b).collect()
    };
    let mut rows = vec![row(&m)];
    for k in 0..steps {
        let h = (k as f64 * H + H) - m.time();
        m.do_step(h, StepStop::AtTarget, &Quiet).unwrap();
        rows.push(row(&m));
    }
    rows
}

#[test]
fn runs_equal_the_native_model_to_the_bit() {
    let stick_rule = INFO.by_name("stick_rule").unwrap().value_reference;
    let action = INFO.by_name("contact_loss_action").unwrap().value_reference;
    for codes in [vec![], vec![(stick_rule, 1), (action, 2)]] {
        let steps = 500;
        let reference = native(&codes, steps);
        let c = initialized(&codes);
        let mut rows = vec![row(c)];
        for k in 0..steps {
            step(c, k);
            rows.push(row(c));
        }
        assert!(rows == reference, "the FMI 3.0 run differs ({codes:?})");
        unsafe {
            ok(sym::<OfInstance>("fmi3Terminate")(c), "terminate");
            sym::<unsafe extern "C" fn(fmi3Instance)>("fmi3FreeInstance")(c);
        }
    }
}

#[test]
fn fmu_states_set_again_and_deserialized_continue_to_the_bit() {
    let (c, d) = (initialized(&[]), initialized(&[]));
    let (mut state, mut copy): (fmi3FMUState, fmi3FMUState) =
        (std::ptr::null_mut(), std::ptr::null_mut());
    unsafe {
        (0..150).for_each(|k| step(c, k));
        ok(
            sym::<StatePtr>("fmi3GetFMUState")(c, &mut state),
            "get state",
        );
        let mut size = 0;
        ok(
            sym::<StateSize>("fmi3SerializedFMUStateSize")(c, state, &mut size),
            "size",
        );
        let mut blob = vec![0u8; size];
        ok(
            sym::<Serialize>("fmi3SerializeFMUState")(c, state, blob.as_mut_ptr(), size),
            "ser",
        );
        let first: Vec<_> = (150..300).map(|k| (step(c, k), row(c)).1).collect();
        ok(sym::<StateSet>("fmi3SetFMUState")(c, state), "set state");
        let again: Vec<_> = (150..300).map(|k| (step(c, k), row(c)).1).collect();
        assert!(first == again, "after fmi3SetFMUState");
        ok(
            sym::<Deserialize>("fmi3DeserializeFMUState")(d, blob.as_ptr(), size, &mut copy),
            "de",
        );
        ok(sym::<StateSet>("fmi3SetFMUState")(d, copy), "set copy");
        let other: Vec<_> = (150..300).map(|k| (step(d, k), row(d)).1).collect();
        assert!(first == other, "in a second instance");
        blob[size / 2] ^= 1;
        let bad = sym::<Deserialize>("fmi3DeserializeFMUState")(d, blob.as_ptr(), size, &mut copy);
        assert_eq!(bad, fmi3Status_fmi3Error);
        assert!(ERRORS.lock().unwrap().iter().any(|m| m.contains("CRC")));
        ok(sym::<StatePtr>("fmi3FreeFMUState")(c, &mut state), "free");
        ok(
            sym::<StatePtr>("fmi3FreeFMUState")(d, &mut copy),
            "free copy",
        );
        // A state left to fmi3FreeInstance is freed with its instance.
        ok(
            sym::<StatePtr>("fmi3GetFMUState")(d, &mut copy),
            "get state",
        );
        for i in [c, d] {
            sym::<unsafe extern "C" fn(fmi3Instance)>("fmi3FreeInstance")(i);
        }
    }
}
