//! Hang handling. Sequences run on a driver thread; every FMU call is bracketed by
//! [`begin`]/[`end`]. The supervising test thread polls [`stuck`]: when one call has run past
//! the abandon bound (an endless loop cannot be interrupted in-process), the supervisor
//! records a hang, calls [`abandon`] and starts a new driver for the next case. The abandoned
//! thread, should its call ever return, parks forever inside [`end`]: it never touches the
//! shared state, its instances or its stack buffers again (the FMU may still be using them).
//!
//! Calls that return, but slower than the 2 s hang bound, are property (6) findings of the
//! executor itself.

use std::cell::Cell;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use super::calls::Call;

static BASE: OnceLock<Instant> = OnceLock::new();
/// Generation of the active driver thread.
static ACTIVE: AtomicU64 = AtomicU64::new(0);
/// Start of the running call in ns since BASE, plus 1 (0: no call running).
static STARTED: AtomicU64 = AtomicU64::new(0);
static CALL_INDEX: AtomicUsize = AtomicUsize::new(0);
static SEQUENCE: Mutex<Option<(String, Arc<Vec<Call>>)>> = Mutex::new(None);

thread_local! {
    /// Generation of the driver running on this thread (u64::MAX: not a driver).
    static GENERATION: Cell<u64> = const { Cell::new(u64::MAX) };
}

fn now_ns() -> u64 {
    BASE.get_or_init(Instant::now).elapsed().as_nanos() as u64 + 1
}

fn active() -> bool {
    let g = GENERATION.with(Cell::get);
    g == u64::MAX || g == ACTIVE.load(Ordering::SeqCst)
}

/// Makes the calling thread the driver of generation `generation`.
pub fn enroll(generation: u64) {
    let _ = now_ns();
    GENERATION.with(|g| g.set(generation));
}

/// The generation of the active driver.
pub fn generation() -> u64 {
    ACTIVE.load(Ordering::SeqCst)
}

/// Registers the sequence about to run (reported if a call hangs).
pub fn sequence(fmu: &str, calls: &[Call]) {
    if !active() {
        return;
    }
    if let Ok(mut g) = SEQUENCE.lock() {
        *g = Some((fmu.to_string(), Arc::new(calls.to_vec())));
    }
}

/// The sequence's call `index` starts.
pub fn begin(index: usize) {
    if active() {
        CALL_INDEX.store(index, Ordering::SeqCst);
        STARTED.store(now_ns(), Ordering::SeqCst);
    }
}

/// The running call returned. On an abandoned driver this never returns.
pub fn end() {
    if active() {
        STARTED.store(0, Ordering::SeqCst);
        return;
    }
    loop {
        std::thread::park();
    }
}

/// A call that has been running for longer than `bound`: (FMU, sequence, call index, time).
pub fn stuck(bound: Duration) -> Option<(String, Arc<Vec<Call>>, usize, Duration)> {
    let s = STARTED.load(Ordering::SeqCst);
    if s == 0 {
        return None;
    }
    let running = Duration::from_nanos(now_ns().saturating_sub(s));
    if running <= bound {
        return None;
    }
    let (fmu, calls) = SEQUENCE.lock().ok()?.clone()?;
    Some((fmu, calls, CALL_INDEX.load(Ordering::SeqCst), running))
}

/// Abandons the active driver (its running call is stuck); returns the next generation.
pub fn abandon() -> u64 {
    STARTED.store(0, Ordering::SeqCst);
    ACTIVE.fetch_add(1, Ordering::SeqCst) + 1
}
