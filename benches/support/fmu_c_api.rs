//! The product path: the built FrictionWedge FMU (`target/fmu/FrictionWedge.fmu`) loaded with
//! dlopen and driven through its C API as a native co-simulation host does, the same run as
//! the kernel bench (10 s at 15 mm / 7 Hz, 1 ms steps, default parameters and statistics).

use std::ffi::CString;
use std::hint::black_box;
use std::time::Instant;

#[path = "../../tests/fuzz/ffi.rs"]
#[allow(dead_code)]
mod ffi;

/// Runs of the C-API measurement (median taken).
const RUNS: usize = 31;

/// Medians [ms] of one run of `steps` steps of `h` through the C API: instantiate, initialize,
/// `steps` × (fmi2DoStep + fmi2GetReal of `bolster_displacement`), free; and the same reading
/// every Real output after each step. `None` when the FMU has not been built.
pub fn medians(steps: usize, h: f64) -> Option<(f64, f64)> {
    let path = ffi::target_dir().join("fmu").join("FrictionWedge.fmu");
    if !path.is_file() {
        println!(
            "(no {}: build it with scripts/build-fmu for the C-API figures)",
            path.display()
        );
        return None;
    }
    let fmu = ffi::load("FrictionWedge");
    let one = vec![fmu.var("bolster_displacement")?.vr];
    let all: Vec<u32> = fmu
        .select(ffi::Caus::Output, ffi::Ty::Real)
        .iter()
        .map(|v| v.vr)
        .collect();
    let mut out = Vec::new();
    for vrs in [&one, &all] {
        let mut times: Vec<f64> = (0..RUNS)
            .map(|_| {
                let t = Instant::now();
                black_box(run(&fmu, steps, h, vrs));
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        times.sort_by(f64::total_cmp);
        out.push(times[RUNS / 2]);
    }
    Some((out[0], out[1]))
}

/// `runs` runs reading `bolster_displacement` (`every`: every Real output) after each step,
/// nothing else (for callgrind instruction counts); false when the FMU has not been built.
pub fn profile(steps: usize, h: f64, runs: usize, every: bool) -> bool {
    let path = ffi::target_dir().join("fmu").join("FrictionWedge.fmu");
    if !path.is_file() {
        println!("(no {}: build it with scripts/build-fmu)", path.display());
        return false;
    }
    let fmu = ffi::load("FrictionWedge");
    let vrs: Vec<u32> = if every {
        let outputs = fmu.select(ffi::Caus::Output, ffi::Ty::Real);
        outputs.iter().map(|v| v.vr).collect()
    } else {
        let Some(one) = fmu.var("bolster_displacement") else {
            return false;
        };
        vec![one.vr]
    };
    for _ in 0..runs {
        black_box(run(&fmu, steps, h, &vrs));
    }
    true
}

/// One run; returns the last values read.
fn run(fmu: &ffi::Fmu, steps: usize, h: f64, vrs: &[u32]) -> Vec<f64> {
    let f = &fmu.f;
    let name = CString::new("bench").unwrap_or_default();
    let guid = CString::new(fmu.guid.clone()).unwrap_or_default();
    // A logger is required (NULL callbacks are refused); logging stays off.
    let log = ffi::LogRecord::default();
    let env = &log as *const ffi::LogRecord as *mut std::ffi::c_void;
    let callbacks = ffi::CallbackFunctions::new(true, env);
    let mut values = vec![0.0; vrs.len()];
    // SAFETY: the FMI 2.0 calling sequence on one instance, with valid pointers and lengths.
    unsafe {
        let c = (f.Instantiate)(
            name.as_ptr(),
            ffi::CO_SIMULATION,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        );
        assert!(!c.is_null(), "fmi2Instantiate failed");
        let ok = |s: ffi::Status, what: &str| assert_eq!(s, ffi::OK, "{what}");
        ok(
            (f.SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0),
            "fmi2SetupExperiment",
        );
        ok(
            (f.EnterInitializationMode)(c),
            "fmi2EnterInitializationMode",
        );
        ok((f.ExitInitializationMode)(c), "fmi2ExitInitializationMode");
        for k in 0..steps {
            ok((f.DoStep)(c, k as f64 * h, h, 1), "fmi2DoStep");
            ok(
                (f.GetReal)(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()),
                "fmi2GetReal",
            );
        }
        ok((f.Terminate)(c), "fmi2Terminate");
        (f.FreeInstance)(c);
    }
    values
}
