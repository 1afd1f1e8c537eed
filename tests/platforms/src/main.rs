//! The test host of every platform's FMU binaries. Built for the host (linux64),
//! x86_64-pc-windows-gnu (run under Wine: tests/platforms/run-win64) and
//! aarch64-unknown-linux-gnu (under qemu: tests/platforms/run-aarch64), it loads its own
//! platform's binary from each packed FMU and runs the same scenarios everywhere, writing a
//! report that tests/python/test_platforms.py compares across platforms:
//!
//! - FrictionWedge: the paper's Table 1 at A = 15 mm and 7, 3, 5, 10 Hz (10 Hz loses contact),
//!   at 7 Hz with the two-face stick rule and with the paper's RK4, and driven through its
//!   side-frame and force inputs; every output every 50 steps and at the end, and every
//!   logged message (the event log);
//! - FrictionWedge-fmi3: the same cases through the FMI 3.0 FMU's binary of this platform
//!   (target/fmu/fmi3/FrictionWedge.fmu, [`fmu3`]), its outputs under the FMI 2.0 type names;
//! - CarBody driven by piecewise-linear bolster motions, TrackIrregularity as it is;
//! - per FMU, the serialized FMU state at 1 s (a `.blob` file) and the run on to 2 s; with
//!   `--restore <dir>` (another platform's report directory), each of its blobs restored in
//!   a fresh instance: the outputs right after, whether serializing it again gives the same
//!   bytes, and the run on to 2 s.
//!
//! `platform_host <fmu-dir> <out-dir> [--restore <dir>]...`; the inputs are computed with
//! + - × / only, so they are the same bits on every platform.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod fmu;
mod fmu3;
mod slave3;

use std::ffi::{c_char, c_int};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use fmu::{c_str, Component, Fmu, Log, OK, PLATFORM};
use fmu3::Fmu3;
use slave3::Instance3;

const H: f64 = 1e-3;
const STEPS: usize = 2000;
const SAVE_AT: usize = 1000;
const TRACE_EVERY: usize = 50;

/// Inputs set before the step from `t`.
type Inputs = fn(f64) -> Vec<(&'static str, f64)>;

/// A triangle wave of period 1/`f` between -1 and 1 and its slope (exact arithmetic).
fn triangle(f: f64, t: f64) -> (f64, f64) {
    let x = t * f - (t * f).floor();
    if x < 0.5 {
        (4.0 * x - 1.0, 4.0 * f)
    } else {
        (3.0 - 4.0 * x, -4.0 * f)
    }
}

fn no_inputs(_: f64) -> Vec<(&'static str, f64)> {
    Vec::new()
}

/// Side-frame acceleration as a square wave of ±4 m/s² at 4 Hz, a force ramp.
fn side_frame_inputs(t: f64) -> Vec<(&'static str, f64)> {
    let (tri, _) = triangle(4.0, t);
    let a = if tri < 0.0 { -4.0 } else { 4.0 };
    vec![
        ("side_frame_acceleration", a),
        ("bolster_external_force", 200.0 * t),
    ]
}

/// The four bolster ends of the car body moving as triangle waves.
fn car_body_inputs(t: f64) -> Vec<(&'static str, f64)> {
    let (f, rf) = triangle(1.5, t);
    let (r, rr) = triangle(1.5, t + 0.125);
    let (a, b) = (0.01, 0.008);
    vec![
        ("front_left_bolster_displacement", a * f),
        ("front_left_bolster_velocity", a * rf),
        ("front_right_bolster_displacement", b * f),
        ("front_right_bolster_velocity", b * rf),
        ("rear_left_bolster_displacement", a * r),
        ("rear_left_bolster_velocity", a * rr),
        ("rear_right_bolster_displacement", b * r),
        ("rear_right_bolster_velocity", b * rr),
    ]
}

struct Case {
    name: &'static str,
    reals: &'static [(&'static str, f64)],
    integers: &'static [(&'static str, c_int)],
    inputs: Inputs,
}

const FRICTION_WEDGE: &[Case] = &[
    Case {
        name: "table1-15mm-7Hz",
        reals: &[
            ("excitation_frequency", 7.0),
            ("excitation_amplitude", 0.015),
        ],
        integers: &[],
        inputs: no_inputs,
    },
    Case {
        name: "table1-15mm-3Hz",
        reals: &[
            ("excitation_frequency", 3.0),
            ("excitation_amplitude", 0.015),
        ],
        integers: &[],
        inputs: no_inputs,
    },
    Case {
        name: "table1-15mm-5Hz",
        reals: &[
            ("excitation_frequency", 5.0),
            ("excitation_amplitude", 0.015),
        ],
        integers: &[],
        inputs: no_inputs,
    },
    Case {
        name: "table1-15mm-10Hz",
        reals: &[
            ("excitation_frequency", 10.0),
            ("excitation_amplitude", 0.015),
        ],
        integers: &[],
        inputs: no_inputs,
    },
    Case {
        name: "table1-15mm-7Hz-coulomb",
        reals: &[
            ("excitation_frequency", 7.0),
            ("excitation_amplitude", 0.015),
        ],
        integers: &[("stick_rule", 1)],
        inputs: no_inputs,
    },
    Case {
        name: "table1-15mm-7Hz-rk4",
        reals: &[
            ("excitation_frequency", 7.0),
            ("excitation_amplitude", 0.015),
        ],
        integers: &[("solver_method", 1)],
        inputs: no_inputs,
    },
    Case {
        name: "side-frame-inputs",
        reals: &[],
        integers: &[("excitation_source", 1)],
        inputs: side_frame_inputs,
    },
];

const CAR_BODY: &[Case] = &[Case {
    name: "triangle-bolsters",
    reals: &[],
    integers: &[],
    inputs: car_body_inputs,
}];

const TRACK: &[Case] = &[Case {
    name: "default",
    reals: &[],
    integers: &[],
    inputs: no_inputs,
}];

/// The report's name of the FMI 3.0 FMU (target/fmu/fmi3/FrictionWedge.fmu), run with the
/// FrictionWedge cases.
const FMI3_ID: &str = "FrictionWedge-fmi3";

/// The FMI 2.0 FMUs and their cases; the state is saved at 1 s in the first case of each.
const FMUS: [(&str, &[Case]); 3] = [
    ("FrictionWedge", FRICTION_WEDGE),
    ("CarBody", CAR_BODY),
    ("TrackIrregularity", TRACK),
];

fn check(status: c_int, what: &str) -> Result<(), String> {
    if status == OK {
        Ok(())
    } else {
        Err(format!("{what} returned status {status}, expected fmi2OK"))
    }
}

/// An instance of either FMI version, as the scenarios drive it.
pub trait Slave {
    /// Sets Reals (Float64) and Integers (Enumerations in FMI 3.0) by name.
    fn set(&self, reals: &[(&str, f64)], integers: &[(&str, c_int)]) -> Result<(), String>;
    /// Sets up the experiment from 0 to `stop_time` and enters initialization mode.
    fn enter_initialization(&self, stop_time: f64) -> Result<(), String>;
    fn exit_initialization(&self) -> Result<(), String>;
    /// One step from `t`: its status, or why it is not a result.
    fn step(&self, t: f64, h: f64) -> Result<c_int, String>;
    /// Every output, one report line each: `<prefix>\t<name>\t<type>\t<value>` (Reals as
    /// the hexadecimal bits).
    fn outputs(&self, prefix: &str, out: &mut String) -> Result<(), String>;
    fn log(&self) -> &Log;
    fn serialize(&self) -> Result<Vec<u8>, String>;
    fn restore(&self, bytes: &[u8]) -> Result<(), String>;
}

fn initialize(s: &impl Slave, case: &Case) -> Result<(), String> {
    s.enter_initialization(STEPS as f64 * H)?;
    s.set(case.reals, case.integers)?;
    s.set(&(case.inputs)(0.0), &[])?;
    s.exit_initialization()
}

/// Steps `from..to` with the case's inputs, recording every output each [`TRACE_EVERY`]
/// steps (`trace\t<case>@<step>` lines).
fn run(
    s: &impl Slave,
    case: &str,
    inputs: Inputs,
    (from, to): (usize, usize),
    out: &mut String,
) -> Result<(), String> {
    for k in from..to {
        let t = k as f64 * H;
        s.set(&inputs(t), &[])?;
        let status = s.step(t, H)?;
        // A warning (contact loss at 10 Hz) is a result too: it is in the log.
        if status != OK && status != 1 {
            return Err(format!("{case}: DoStep({t}) returned {status}"));
        }
        if (k + 1) % TRACE_EVERY == 0 {
            s.outputs(&format!("trace\t{case}@{}", k + 1), out)?;
        }
    }
    Ok(())
}

/// The log since the last call: `message\t<prefix>\t<status>\t<category>\t<text>`.
fn messages(s: &impl Slave, prefix: &str, out: &mut String) {
    for (status, category, text) in s.log().take() {
        let text = text.replace(['\t', '\n'], " ");
        let _ = writeln!(out, "message\t{prefix}\t{status}\t{category}\t{text}");
    }
}

/// One FMI 2.0 instance with its log.
struct Instance<'a> {
    fmu: &'a Fmu,
    c: Component,
    log: Box<Log>,
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        // SAFETY: c is a live instance of this FMU.
        unsafe { (self.fmu.f.FreeInstance)(self.c) };
    }
}

impl<'a> Instance<'a> {
    fn new(fmu: &'a Fmu, name: &str) -> Result<Self, String> {
        let log = Box::<Log>::default();
        let c = fmu.instantiate(name, &log)?;
        let categories = [c"logEvents".as_ptr(), c"logStatusWarning".as_ptr()];
        let inst = Self { fmu, c, log };
        // SAFETY: a live instance and two category strings.
        check(
            unsafe { (fmu.f.SetDebugLogging)(c, 1, categories.len(), categories.as_ptr()) },
            "fmi2SetDebugLogging",
        )?;
        Ok(inst)
    }
}

impl Slave for Instance<'_> {
    fn set(&self, reals: &[(&str, f64)], integers: &[(&str, c_int)]) -> Result<(), String> {
        for (name, v) in reals {
            let vr = self.fmu.vr(name)?;
            // SAFETY: one value reference, one value.
            check(unsafe { (self.fmu.f.SetReal)(self.c, &vr, 1, v) }, name)?;
        }
        for (name, v) in integers {
            let vr = self.fmu.vr(name)?;
            // SAFETY: as above.
            check(unsafe { (self.fmu.f.SetInteger)(self.c, &vr, 1, v) }, name)?;
        }
        Ok(())
    }

    fn enter_initialization(&self, stop_time: f64) -> Result<(), String> {
        let f = &self.fmu.f;
        // SAFETY: a live instance.
        check(
            unsafe { (f.SetupExperiment)(self.c, 0, 0.0, 0.0, 1, stop_time) },
            "fmi2SetupExperiment",
        )?;
        // SAFETY: as above.
        check(
            unsafe { (f.EnterInitializationMode)(self.c) },
            "fmi2EnterInitializationMode",
        )
    }

    fn exit_initialization(&self) -> Result<(), String> {
        // SAFETY: a live instance.
        check(
            unsafe { (self.fmu.f.ExitInitializationMode)(self.c) },
            "fmi2ExitInitializationMode",
        )
    }

    fn step(&self, t: f64, h: f64) -> Result<c_int, String> {
        // SAFETY: a live instance.
        Ok(unsafe { (self.fmu.f.DoStep)(self.c, t, h, 1) })
    }

    fn outputs(&self, prefix: &str, out: &mut String) -> Result<(), String> {
        for v in self.fmu.vars.iter().filter(|v| v.causality == "output") {
            let value = match v.ty.as_str() {
                "Real" => {
                    let mut x = f64::NAN;
                    // SAFETY: one value reference, one value.
                    check(
                        unsafe { (self.fmu.f.GetReal)(self.c, &v.vr, 1, &mut x) },
                        &v.name,
                    )?;
                    format!("{:016x}", x.to_bits())
                }
                "Integer" | "Boolean" => {
                    let mut x: c_int = -999;
                    let get = if v.ty == "Integer" {
                        self.fmu.f.GetInteger
                    } else {
                        self.fmu.f.GetBoolean
                    };
                    // SAFETY: as above.
                    check(unsafe { get(self.c, &v.vr, 1, &mut x) }, &v.name)?;
                    x.to_string()
                }
                _ => continue,
            };
            let _ = writeln!(out, "{prefix}\t{}\t{}\t{value}", v.name, v.ty);
        }
        Ok(())
    }

    fn log(&self) -> &Log {
        &self.log
    }

    fn serialize(&self) -> Result<Vec<u8>, String> {
        let f = &self.fmu.f;
        let mut state = std::ptr::null_mut();
        // SAFETY: a live instance; state is written by the FMU.
        check(
            unsafe { (f.GetFMUstate)(self.c, &mut state) },
            "fmi2GetFMUstate",
        )?;
        let mut size = 0;
        // SAFETY: state is the FMU's.
        check(
            unsafe { (f.SerializedFMUstateSize)(self.c, state, &mut size) },
            "fmi2SerializedFMUstateSize",
        )?;
        let mut bytes = vec![0u8; size];
        // SAFETY: a buffer of the size the FMU asked for.
        check(
            unsafe { (f.SerializeFMUstate)(self.c, state, bytes.as_mut_ptr().cast(), size) },
            "fmi2SerializeFMUstate",
        )?;
        // SAFETY: frees the state got above.
        check(
            unsafe { (f.FreeFMUstate)(self.c, &mut state) },
            "fmi2FreeFMUstate",
        )?;
        Ok(bytes)
    }

    fn restore(&self, bytes: &[u8]) -> Result<(), String> {
        let f = &self.fmu.f;
        let mut state = std::ptr::null_mut();
        // SAFETY: a live instance and a byte buffer of that length.
        check(
            unsafe {
                (f.DeSerializeFMUstate)(
                    self.c,
                    bytes.as_ptr() as *const c_char,
                    bytes.len(),
                    &mut state,
                )
            },
            "fmi2DeSerializeFMUstate",
        )?;
        // SAFETY: the state just deserialized.
        check(unsafe { (f.SetFMUstate)(self.c, state) }, "fmi2SetFMUstate")?;
        // SAFETY: frees it.
        check(
            unsafe { (f.FreeFMUstate)(self.c, &mut state) },
            "fmi2FreeFMUstate",
        )
    }
}

/// The platform of the report in `dir`.
fn platform_of(dir: &Path) -> Result<String, String> {
    std::fs::read_to_string(dir.join("report.txt"))
        .ok()
        .and_then(|r| {
            r.lines()
                .next()
                .and_then(|l| l.strip_prefix("platform\t"))
                .map(str::to_string)
        })
        .ok_or_else(|| format!("{}: no report.txt", dir.display()))
}

/// The cases of FMU `id` (instances made by `new`): the state of the first saved at 1 s into
/// `<out_dir>/<id>.blob`, then each `restore` directory's blob of `id` restored.
fn run_cases<S: Slave>(
    id: &str,
    cases: &[Case],
    new: impl Fn(&str) -> Result<S, String>,
    (out_dir, restore): (&Path, &[PathBuf]),
    out: &mut String,
) -> Result<(), String> {
    for (i, case) in cases.iter().enumerate() {
        let name = format!("{id}/{}", case.name);
        let inst = new(&name)?;
        initialize(&inst, case)?;
        if i == 0 {
            run(&inst, &name, case.inputs, (0, SAVE_AT), out)?;
            inst.outputs(&format!("saved\t{name}"), out)?;
            let path = out_dir.join(format!("{id}.blob"));
            std::fs::write(&path, inst.serialize()?)
                .map_err(|e| format!("{}: {e}", path.display()))?;
            run(&inst, &name, case.inputs, (SAVE_AT, STEPS), out)?;
        } else {
            run(&inst, &name, case.inputs, (0, STEPS), out)?;
        }
        inst.outputs(&format!("end\t{name}"), out)?;
        messages(&inst, &name, out);
    }
    let case = &cases[0];
    for dir in restore {
        let from = platform_of(dir)?;
        let path = dir.join(format!("{id}.blob"));
        let blob = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let name = format!("{id}/{}", case.name);
        let inst = new(&format!("{name} from {from}"))?;
        inst.restore(&blob)?;
        let prefix = format!("{name}\t{from}");
        inst.outputs(&format!("restored\t{prefix}"), out)?;
        let again = inst.serialize()?;
        let _ = writeln!(out, "reserialized\t{prefix}\t{}", again == blob);
        let mut trace = String::new();
        run(&inst, &name, case.inputs, (SAVE_AT, STEPS), &mut trace)?;
        inst.outputs(&format!("restored_end\t{prefix}"), out)?;
        messages(&inst, &format!("{name} from {from}"), out);
    }
    Ok(())
}

fn report(fmu_dir: &Path, out_dir: &Path, restore: &[PathBuf]) -> Result<String, String> {
    let mut out = String::new();
    let _ = writeln!(out, "platform\t{}", PLATFORM.0);
    for (id, cases) in FMUS {
        let fmu = Fmu::load(fmu_dir, id)?;
        let _ = writeln!(out, "fmu\t{id}\tguid\t{}", fmu.guid);
        // SAFETY (both): no arguments, a static string.
        let types_platform = c_str(unsafe { (fmu.f.GetTypesPlatform)() });
        let version = c_str(unsafe { (fmu.f.GetVersion)() });
        let _ = writeln!(out, "fmu\t{id}\ttypes_platform\t{types_platform}");
        let _ = writeln!(out, "fmu\t{id}\tversion\t{version}");
        let _ = writeln!(out, "fmu\t{id}\tresource_uri\t{}", fmu.resource_uri());
        let new = |name: &str| Instance::new(&fmu, name);
        run_cases(id, cases, new, (out_dir, restore), &mut out)?;
    }
    let fmu = Fmu3::load(fmu_dir, "FrictionWedge")?;
    let id = FMI3_ID;
    let _ = writeln!(out, "fmu\t{id}\tinstantiation_token\t{}", fmu.token);
    // SAFETY: no arguments, a static string.
    let version = c_str(unsafe { (fmu.f.GetVersion)() });
    let _ = writeln!(out, "fmu\t{id}\tversion\t{version}");
    let _ = writeln!(out, "fmu\t{id}\tresource_path\t{}", fmu.resource_path());
    let new = |name: &str| Instance3::new(&fmu, name);
    run_cases(id, FRICTION_WEDGE, new, (out_dir, restore), &mut out)?;
    Ok(out)
}

fn usage() -> std::process::ExitCode {
    eprintln!("usage: platform_host <fmu-dir> <out-dir> [--restore <dir>]...");
    std::process::ExitCode::from(2)
}

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut restore = Vec::new();
    let mut positional = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if a == "--restore" {
            match it.next() {
                Some(d) => restore.push(PathBuf::from(d)),
                None => return usage(),
            }
        } else {
            positional.push(PathBuf::from(a));
        }
    }
    let [fmu_dir, out_dir] = positional.as_slice() else {
        return usage();
    };
    let result = std::fs::create_dir_all(out_dir)
        .map_err(|e| format!("{}: {e}", out_dir.display()))
        .and_then(|()| report(fmu_dir, out_dir, &restore))
        .and_then(|r| std::fs::write(out_dir.join("report.txt"), r).map_err(|e| e.to_string()));
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("platform_host ({}): {e}", PLATFORM.0);
            std::process::ExitCode::FAILURE
        }
    }
}
