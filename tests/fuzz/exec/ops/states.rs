//! The FMU-state calls: fmi2Get/Set/FreeFMUstate, fmi2SerializedFMUstateSize,
//! fmi2Serialize/DeSerializeFMUstate.

use std::ffi::c_char;
use std::ptr::{null, null_mut};

use super::{Made, Op};
use crate::fuzz::calls::{BlobSel, Buf, Call, Mutation};
use crate::fuzz::exec::{timed, Exec, Update};
use crate::fuzz::ffi::FmuState;

impl<'a> Exec<'a> {
    /// The FMU-state functions.
    pub(super) fn states(&self, c: &Call, op: &mut Op<'a>) -> Made {
        let (fmu, l, ptr, index, inst) = (op.fmu, op.l, op.ptr, op.index, op.inst);
        let f = &fmu.f;
        let mut refuse = |why: String| op.refuse(why);
        let mut update = Update::None;
        let args;
        let function: &'static str;
        let (status, dt);
        match c {
            Call::GetFMUstate { slot, .. } => {
                function = "fmi2GetFMUstate";
                let (mut var, null_ptr) = self.slot(*slot);
                if null_ptr {
                    refuse("FMUstate is NULL".into());
                } else if let Some(k) = inst {
                    if !var.is_null() && !self.owned(l, k, var) {
                        refuse(format!("*FMUstate is {}", self.state_desc(var)));
                    }
                }
                args = if null_ptr {
                    "NULL".into()
                } else {
                    format!("&({})", self.state_desc(var))
                };
                let p: *mut FmuState = if null_ptr { null_mut() } else { &mut var };
                // SAFETY: p is NULL or points to a host variable.
                (status, dt) = timed(index, || unsafe { (f.GetFMUstate)(ptr, p) });
                update = Update::Got { addr: var as usize };
            }
            Call::SetFMUstate { state, .. } => {
                function = "fmi2SetFMUstate";
                let s = self.state_ptr(*state);
                if let Some(k) = inst {
                    if !self.owned(l, k, s) {
                        refuse(format!("FMUstate is {}", self.state_desc(s)));
                    }
                    let me = self.insts[k].info.me;
                    if self
                        .saved
                        .get(&(s as usize))
                        .is_some_and(|v| v.info.me != me)
                    {
                        refuse(format!(
                            "FMUstate is {}, one of the other interface",
                            self.state_desc(s)
                        ));
                    }
                }
                args = self.state_desc(s);
                // SAFETY: the FMU must check the handle before using it.
                (status, dt) = timed(index, || unsafe { (f.SetFMUstate)(ptr, s) });
                update = Update::Restore { addr: s as usize };
            }
            Call::FreeFMUstate { slot, .. } => {
                function = "fmi2FreeFMUstate";
                let (mut var, null_ptr) = self.slot(*slot);
                let addr = var as usize;
                if let Some(k) = inst {
                    if !null_ptr && !var.is_null() && !self.owned(l, k, var) {
                        refuse(format!("*FMUstate is {}", self.state_desc(var)));
                    }
                }
                args = if null_ptr {
                    "NULL".into()
                } else {
                    format!("&({})", self.state_desc(var))
                };
                let p: *mut FmuState = if null_ptr { null_mut() } else { &mut var };
                // SAFETY: p is NULL or points to a host variable.
                (status, dt) = timed(index, || unsafe { (f.FreeFMUstate)(ptr, p) });
                update = Update::Free { addr };
            }
            Call::SerializedFMUstateSize {
                state, null_size, ..
            } => {
                function = "fmi2SerializedFMUstateSize";
                let s = self.state_ptr(*state);
                if let Some(k) = inst {
                    if !self.owned(l, k, s) {
                        refuse(format!("FMUstate is {}", self.state_desc(s)));
                    }
                }
                if *null_size {
                    refuse("size is NULL".into());
                }
                args = format!(
                    "{}{}",
                    self.state_desc(s),
                    if *null_size { ", size=NULL" } else { "" }
                );
                let mut n = 0usize;
                let np: *mut usize = if *null_size { null_mut() } else { &mut n };
                // SAFETY: np is NULL or a host variable.
                (status, dt) = timed(index, || unsafe { (f.SerializedFMUstateSize)(ptr, s, np) });
            }
            Call::SerializeFMUstate { state, buf, .. } => {
                function = "fmi2SerializeFMUstate";
                let s = self.state_ptr(*state);
                let owned = inst.is_some_and(|k| self.owned(l, k, s));
                let n = if owned {
                    inst.and_then(|k| self.serialized_size(k, s)).unwrap_or(256)
                } else {
                    256
                };
                if !owned && inst.is_some() {
                    refuse(format!("FMUstate is {}", self.state_desc(s)));
                }
                let size = match buf {
                    Buf::Exact | Buf::Null => n,
                    Buf::Larger => n + 16,
                    Buf::Smaller => n.saturating_sub(1),
                    Buf::Zero => 0,
                };
                if matches!(buf, Buf::Smaller | Buf::Zero | Buf::Null) {
                    refuse(format!("the buffer ({buf:?}) cannot hold the state"));
                }
                let mut bytes = vec![0u8; size.max(1)];
                let bp: *mut c_char = if *buf == Buf::Null {
                    null_mut()
                } else {
                    bytes.as_mut_ptr() as *mut c_char
                };
                args = format!("{}, buffer {buf:?} ({size} bytes)", self.state_desc(s));
                // SAFETY: bp is NULL or a buffer of at least `size` bytes.
                (status, dt) = timed(index, || unsafe { (f.SerializeFMUstate)(ptr, s, bp, size) });
                if owned && size >= n {
                    bytes.truncate(n);
                    update = Update::Serialized {
                        addr: s as usize,
                        bytes,
                    };
                }
            }
            Call::DeSerializeFMUstate {
                blob,
                mutation,
                slot,
                ..
            } => {
                function = "fmi2DeSerializeFMUstate";
                let (mut bytes, origin, what) = match blob {
                    BlobSel::Latest => match self.blobs.last() {
                        Some(b) => (
                            b.bytes.clone(),
                            Some((b.lib, b.info)),
                            format!("blob#{}", self.blobs.len() - 1),
                        ),
                        None => (b"F2SLAVE\0no blob yet".to_vec(), None, "junk bytes".into()),
                    },
                    BlobSel::Any(k) => {
                        if self.blobs.is_empty() {
                            (b"F2SLAVE\0no blob yet".to_vec(), None, "junk bytes".into())
                        } else {
                            let i = *k as usize % self.blobs.len();
                            let b = &self.blobs[i];
                            (b.bytes.clone(), Some((b.lib, b.info)), format!("blob#{i}"))
                        }
                    }
                    BlobSel::Bytes(v) => (v.clone(), None, format!("{} random bytes", v.len())),
                };
                let what = match origin {
                    Some((bl, info)) => format!(
                        "{what} of {} saved in {:?}",
                        self.fmus[bl].name, info.machine
                    ),
                    None => what,
                };
                let mut valid = origin.is_some_and(|(bl, _)| bl == l);
                let mut size = bytes.len();
                let mut null_bytes = false;
                let len = bytes.len();
                match *mutation {
                    Mutation::None => {}
                    Mutation::BitFlip(p, b) if len > 0 => {
                        bytes[p as usize % len] ^= 1 << (b % 8);
                        valid = false;
                    }
                    Mutation::Truncate(n) if len > 0 => {
                        size = len - (1 + n as usize % len);
                        valid = false;
                    }
                    Mutation::Extend(x) => {
                        bytes.push(x);
                        size += 1;
                        valid = false;
                    }
                    Mutation::Empty => {
                        size = 0;
                        valid = false;
                    }
                    Mutation::NullPtr => {
                        null_bytes = true;
                        valid = false;
                    }
                    _ => {}
                }
                if !valid {
                    refuse(format!(
                        "the bytes are no valid state of this FMU ({what}, {mutation:?})"
                    ));
                }
                let (mut var, null_ptr) = self.slot(*slot);
                if null_ptr {
                    refuse("FMUstate is NULL".into());
                }
                args = format!(
                    "{what}, {mutation:?} ({size} bytes), {}",
                    if null_ptr {
                        "NULL".into()
                    } else {
                        format!("&({})", self.state_desc(var))
                    }
                );
                let bp: *const c_char = if null_bytes {
                    null()
                } else {
                    bytes.as_ptr() as *const c_char
                };
                let p: *mut FmuState = if null_ptr { null_mut() } else { &mut var };
                // SAFETY: bp is NULL or holds at least `size` bytes; p is NULL or a host variable.
                (status, dt) = timed(index, || unsafe {
                    (f.DeSerializeFMUstate)(ptr, bp, size, p)
                });
                update = Update::Deserialized {
                    addr: var as usize,
                    info: if valid { origin.map(|(_, i)| i) } else { None },
                };
            }
            _ => unreachable!("not a states call"),
        }
        Made {
            function,
            args,
            status,
            dt,
            update,
        }
    }
}
