//! One FMI 3.0 Co-Simulation instance driven as [`crate::Slave`]: enumerations set with
//! fmi3SetInt64, outputs reported under their FMI 2.0 type names (`Float64` as `Real`,
//! `Int32` as `Integer`) so the report compares with the FMI 2.0 FMU's line for line.

use std::ffi::c_int;
use std::fmt::Write as _;

use crate::fmu::{Log, Status, OK};
use crate::fmu3::{Fmu3, Instance};
use crate::Slave;

fn check(status: Status, what: &str) -> Result<(), String> {
    if status == OK {
        Ok(())
    } else {
        Err(format!("{what} returned status {status}, expected fmi3OK"))
    }
}

pub struct Instance3<'a> {
    fmu: &'a Fmu3,
    c: Instance,
    log: Box<Log>,
}

impl Drop for Instance3<'_> {
    fn drop(&mut self) {
        // SAFETY: c is a live instance of this FMU.
        unsafe { (self.fmu.f.FreeInstance)(self.c) };
    }
}

impl<'a> Instance3<'a> {
    pub fn new(fmu: &'a Fmu3, name: &str) -> Result<Self, String> {
        let log = Box::<Log>::default();
        let c = fmu.instantiate(name, &log)?;
        let categories = [c"logEvents".as_ptr(), c"logStatusWarning".as_ptr()];
        let inst = Self { fmu, c, log };
        // SAFETY: a live instance and two category strings.
        check(
            unsafe { (fmu.f.SetDebugLogging)(c, true, categories.len(), categories.as_ptr()) },
            "fmi3SetDebugLogging",
        )?;
        Ok(inst)
    }

    fn get(&self, vr: u32, ty: &str) -> Result<Option<String>, String> {
        let f = &self.fmu.f;
        let (c, n) = (self.c, 1);
        // SAFETY (each call): one value reference, one value.
        Ok(Some(match ty {
            "Float64" => {
                let mut x = f64::NAN;
                check(
                    unsafe { (f.GetFloat64)(c, &vr, n, &mut x, n) },
                    "fmi3GetFloat64",
                )?;
                format!("{:016x}", x.to_bits())
            }
            "Int32" => {
                let mut x = -999;
                check(
                    unsafe { (f.GetInt32)(c, &vr, n, &mut x, n) },
                    "fmi3GetInt32",
                )?;
                x.to_string()
            }
            "Enumeration" => {
                let mut x = -999;
                check(
                    unsafe { (f.GetInt64)(c, &vr, n, &mut x, n) },
                    "fmi3GetInt64",
                )?;
                x.to_string()
            }
            "Boolean" => {
                let mut x = false;
                check(
                    unsafe { (f.GetBoolean)(c, &vr, n, &mut x, n) },
                    "fmi3GetBoolean",
                )?;
                i32::from(x).to_string()
            }
            _ => return Ok(None),
        }))
    }
}

impl Slave for Instance3<'_> {
    fn set(&self, reals: &[(&str, f64)], integers: &[(&str, c_int)]) -> Result<(), String> {
        for (name, v) in reals {
            let vr = self.fmu.vr(name)?;
            // SAFETY: one value reference, one value.
            check(
                unsafe { (self.fmu.f.SetFloat64)(self.c, &vr, 1, v, 1) },
                name,
            )?;
        }
        for (name, v) in integers {
            let vr = self.fmu.vr(name)?;
            // SAFETY: as above (the integers set are enumerations: Int64).
            check(
                unsafe { (self.fmu.f.SetInt64)(self.c, &vr, 1, &i64::from(*v), 1) },
                name,
            )?;
        }
        Ok(())
    }

    fn enter_initialization(&self, stop_time: f64) -> Result<(), String> {
        // SAFETY: a live instance.
        let s = unsafe {
            (self.fmu.f.EnterInitializationMode)(self.c, false, 0.0, 0.0, true, stop_time)
        };
        check(s, "fmi3EnterInitializationMode")
    }

    fn exit_initialization(&self) -> Result<(), String> {
        // SAFETY: a live instance.
        let s = unsafe { (self.fmu.f.ExitInitializationMode)(self.c) };
        check(s, "fmi3ExitInitializationMode")
    }

    fn step(&self, t: f64, h: f64) -> Result<Status, String> {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, f64::NAN);
        // SAFETY: a live instance and four outputs.
        let s = unsafe {
            (self.fmu.f.DoStep)(
                self.c,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        if terminate || early || event {
            return Err(format!(
                "fmi3DoStep({t}): terminate {terminate}, early return {early}, event {event}"
            ));
        }
        Ok(s)
    }

    fn outputs(&self, prefix: &str, out: &mut String) -> Result<(), String> {
        for v in self.fmu.vars.iter().filter(|v| v.causality == "output") {
            let Some(value) = self
                .get(v.vr, &v.ty)
                .map_err(|e| format!("{}: {e}", v.name))?
            else {
                continue;
            };
            let ty = match v.ty.as_str() {
                "Float64" => "Real",
                "Int32" => "Integer",
                other => other,
            };
            let _ = writeln!(out, "{prefix}\t{}\t{ty}\t{value}", v.name);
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
            unsafe { (f.GetFMUState)(self.c, &mut state) },
            "fmi3GetFMUState",
        )?;
        let mut size = 0;
        // SAFETY: state is the FMU's.
        check(
            unsafe { (f.SerializedFMUStateSize)(self.c, state, &mut size) },
            "fmi3SerializedFMUStateSize",
        )?;
        let mut bytes = vec![0u8; size];
        // SAFETY: a buffer of the size the FMU asked for.
        check(
            unsafe { (f.SerializeFMUState)(self.c, state, bytes.as_mut_ptr(), size) },
            "fmi3SerializeFMUState",
        )?;
        // SAFETY: frees the state got above.
        check(
            unsafe { (f.FreeFMUState)(self.c, &mut state) },
            "fmi3FreeFMUState",
        )?;
        Ok(bytes)
    }

    fn restore(&self, bytes: &[u8]) -> Result<(), String> {
        let f = &self.fmu.f;
        let mut state = std::ptr::null_mut();
        // SAFETY: a live instance and a byte buffer of that length.
        check(
            unsafe { (f.DeserializeFMUState)(self.c, bytes.as_ptr(), bytes.len(), &mut state) },
            "fmi3DeserializeFMUState",
        )?;
        // SAFETY: the state just deserialized.
        check(unsafe { (f.SetFMUState)(self.c, state) }, "fmi3SetFMUState")?;
        // SAFETY: frees it.
        check(
            unsafe { (f.FreeFMUState)(self.c, &mut state) },
            "fmi3FreeFMUState",
        )
    }
}
