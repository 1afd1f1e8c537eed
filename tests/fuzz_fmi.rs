//! Random call sequences over the C ABI of the three BUILT FMUs (FrictionWedge, CarBody,
//! TrackIrregularity): every one of the 44 fmi2 functions (Model Exchange instances of
//! FrictionWedge with their own call sequences), valid and invalid arguments
//! (extreme Reals, unknown or wrongly typed value references, NULL arrays, wrong
//! communication points, bad log categories, freed/foreign/damaged FMU states, several
//! instances, a second model in the same process), checked after every call against a model
//! of the FMI 2.0 state machine (Co-Simulation and Model Exchange) as these FMUs implement it.
//! The properties are listed in tests/fuzz/exec.rs (P1..P11).
//!
//! proptest generates the sequences (`Vec<Call>`, seeded, so a run is replayable) and shrinks
//! the first failing sequence of every new finding (FMU, property, function) to a minimal one,
//! which is then cut down further call by call. Failure persistence is off: a run is
//! identified by its seed.
//!
//! Build the FMUs first (`scripts/build-fmu --host-only`, same CARGO_TARGET_DIR), then
//! `cargo test --release --test fuzz_fmi -- --nocapture`. Environment:
//! - `FW_FUZZ_CASES`: sequences per FMU (default 1000);
//! - `FW_FUZZ_SEED`: base seed (else `PROPTEST_RNG_SEED`, else a fixed default);
//! - `FW_FUZZ_ONLY`: comma-separated FMU names to fuzz (default all three);
//! - `FW_FUZZ_SHRINK_S`: time budget per finding for shrinking (default 20 s);
//! - `FW_FUZZ_ABANDON_S`: a call still running after this long is reported as a hang (P6)
//!   and its thread abandoned (default 20 s; calls that return after more than the 2 s bound
//!   are P6 findings anyway). A hang cannot be shrunk (each candidate would hang): its
//!   sequence is reported cut at the hanging call.
//!
//! The sequences run on a driver thread; this test's thread supervises it. When a call hangs
//! (an endless loop cannot be interrupted in-process), the driver is abandoned (it parks
//! forever should the call ever return, and keeps the libraries loaded) and a new driver
//! resumes with the next case: one core stays busy, the run goes on (after 2 hangs in one FMU
//! with the next FMU, after 4 in all the run stops). The unpacked FMUs of such a run stay in the
//! temporary directory (the abandoned thread keeps the libraries loaded).
//!
//! At the end the test prints every finding (property, FMU, function, the minimal sequence as
//! run, with statuses and log messages), the coverage per FMU and a one-line summary
//! (sequences, calls, findings); it fails when there is any finding.
#![cfg(all(target_os = "linux", target_arch = "x86_64"))]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod fuzz;

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngSeed, TestRunner};

use fuzz::calls::{self, Call};
use fuzz::exec::{self, Finding, Histogram, Key};
use fuzz::ffi::{self, Fmu};
use fuzz::watchdog;

const FMUS: [&str; 3] = ["FrictionWedge", "CarBody", "TrackIrregularity"];
/// Sequences per FMU by default.
const DEFAULT_CASES: u64 = 1000;
/// Base seed by default.
const DEFAULT_SEED: u64 = 0x00F1_5EED_2024;
/// Chunks per sequence at most (a chunk is one call or a short happy-path run).
const MAX_CHUNKS: usize = 20;
/// The hang bound of property (6): generous, a hang detector, not a speed target.
const HANG: Duration = Duration::from_secs(2);
/// Hanging calls after which the FMU under test is left for the next one.
const MAX_HANGS_PER_FMU: u64 = 2;
/// Hanging calls after which the run stops (each keeps a core busy).
const MAX_HANGS: usize = 4;

fn env_u64(name: &str) -> Option<u64> {
    let v = std::env::var(name).ok()?;
    let v = v.trim().replace('_', "");
    let parsed = match v.strip_prefix("0x") {
        Some(hex) => u64::from_str_radix(hex, 16),
        None => v.parse(),
    };
    Some(parsed.unwrap_or_else(|_| panic!("{name} = {v:?} is not an unsigned integer")))
}

/// The run's settings.
#[derive(Debug, Clone)]
struct Settings {
    cases: u64,
    seed: u64,
    only: Option<Vec<String>>,
    shrink_budget: Duration,
    abandon_after: Duration,
}

impl Settings {
    fn from_env() -> Self {
        Self {
            cases: env_u64("FW_FUZZ_CASES").unwrap_or(DEFAULT_CASES),
            seed: env_u64("FW_FUZZ_SEED")
                .or_else(|| env_u64("PROPTEST_RNG_SEED"))
                .unwrap_or(DEFAULT_SEED),
            only: std::env::var("FW_FUZZ_ONLY")
                .ok()
                .map(|s| s.split(',').map(|x| x.trim().to_string()).collect()),
            shrink_budget: Duration::from_secs(env_u64("FW_FUZZ_SHRINK_S").unwrap_or(20)),
            abandon_after: Duration::from_secs(env_u64("FW_FUZZ_ABANDON_S").unwrap_or(20)),
        }
    }

    fn selected(&self, i: usize) -> bool {
        self.only
            .as_ref()
            .is_none_or(|o| o.iter().any(|x| x == FMUS[i]))
    }

    /// The proptest seed of FMU `i`.
    fn fmu_seed(&self, i: usize) -> u64 {
        self.seed
            .wrapping_add((i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
    }
}

/// One distinct finding: its first occurrence, minimized.
struct Report {
    finding: Finding,
    /// The minimal sequence as run (empty for a hang: it cannot be replayed).
    trace: Vec<String>,
    calls: Vec<Call>,
    occurrences: u64,
    first_case: u64,
    seed: u64,
    /// The FMU under test when it was found.
    primary: &'static str,
}

/// Counters of one FMU under test.
#[derive(Default)]
struct FmuStats {
    sequences: u64,
    calls: u64,
    cut_short: u64,
    hangs: u64,
    histogram: Histogram,
    time: Duration,
    started: bool,
}

/// What the driver threads and the supervisor share.
struct Shared {
    reports: BTreeMap<Key, Report>,
    stats: Vec<FmuStats>,
    /// The case being run: (FMU index, case).
    current: (usize, u64),
}

fn lock(s: &Mutex<Shared>) -> MutexGuard<'_, Shared> {
    s.lock().unwrap_or_else(|p| p.into_inner())
}

/// Locks the shared state for the driver of `generation`; an abandoned driver parks forever.
fn lock_as(s: &Mutex<Shared>, generation: u64) -> MutexGuard<'_, Shared> {
    let g = lock(s);
    if watchdog::generation() != generation {
        drop(g);
        loop {
            std::thread::park();
        }
    }
    g
}

/// The index of the call raising `key` in `calls`, if it does.
fn reproduces(pair: [&Fmu; 2], calls: &[Call], key: &Key) -> Option<usize> {
    watchdog::sequence(&pair[0].name, calls);
    exec::run(pair, calls, false, HANG)
        .finding
        .filter(|f| &f.key() == key)
        .map(|f| f.call)
}

/// proptest's shrinking (simplify/complicate on the value tree, as `TestRunner` does), then
/// deleting single calls while the same finding remains.
fn shrink(
    tree: &mut impl ValueTree<Value = Vec<Call>>,
    key: &Key,
    at: usize,
    pair: [&Fmu; 2],
    budget: Duration,
) -> Vec<Call> {
    let t0 = Instant::now();
    let mut best = tree.current();
    best.truncate(at + 1);
    if tree.simplify() {
        let mut iterations = 0;
        while iterations < 4096 && t0.elapsed() < budget {
            iterations += 1;
            let candidate = tree.current();
            if let Some(at) = reproduces(pair, &candidate, key) {
                best = candidate;
                best.truncate(at + 1);
                if !tree.simplify() {
                    break;
                }
            } else if !tree.complicate() {
                break;
            }
        }
    }
    // Skipped calls are no-ops: dropping them all cannot change the outcome (checked).
    watchdog::sequence(&pair[0].name, &best);
    let skipped = exec::run(pair, &best, false, HANG).skipped;
    if !skipped.is_empty() {
        let kept: Vec<Call> = best
            .iter()
            .enumerate()
            .filter(|(k, _)| !skipped.contains(k))
            .map(|(_, c)| c.clone())
            .collect();
        if let Some(at) = reproduces(pair, &kept, key) {
            best = kept;
            best.truncate(at + 1);
        }
    }
    let mut changed = true;
    while changed && t0.elapsed() < budget {
        changed = false;
        let mut i = best.len();
        while i > 0 && best.len() > 1 {
            i -= 1;
            let mut candidate = best.clone();
            candidate.remove(i);
            if let Some(at) = reproduces(pair, &candidate, key) {
                candidate.truncate(at + 1);
                best = candidate;
                i = i.min(best.len());
                changed = true;
            }
        }
    }
    best
}

/// Runs the cases from `from` = (FMU index, case) on, as the driver of `generation`.
fn drive(
    generation: u64,
    fmus: Arc<Vec<Fmu>>,
    shared: Arc<Mutex<Shared>>,
    settings: Settings,
    from: (usize, u64),
) {
    watchdog::enroll(generation);
    let strategy = calls::sequence(MAX_CHUNKS);
    for i in from.0..FMUS.len() {
        if !settings.selected(i) {
            continue;
        }
        let pair = [&fmus[i], &fmus[(i + 1) % FMUS.len()]];
        let seed = settings.fmu_seed(i);
        let config = Config {
            cases: settings.cases.min(u64::from(u32::MAX)) as u32,
            rng_seed: RngSeed::Fixed(seed),
            failure_persistence: None,
            ..Config::default()
        };
        let mut runner = TestRunner::new(config);
        let first = if i == from.0 { from.1 } else { 0 };
        for case in 0..settings.cases {
            // Cases before `first` are generated again (not run) to keep the random stream.
            let mut tree = strategy
                .new_tree(&mut runner)
                .unwrap_or_else(|e| panic!("strategy: {e}"));
            if case < first {
                continue;
            }
            {
                let mut g = lock_as(&shared, generation);
                g.current = (i, case);
                g.stats[i].started = true;
            }
            let t0 = Instant::now();
            let seq = tree.current();
            watchdog::sequence(FMUS[i], &seq);
            let out = exec::run(pair, &seq, false, HANG);
            // A new finding: its key and the index of the failing call.
            let (key, at) = {
                let mut g = lock_as(&shared, generation);
                let st = &mut g.stats[i];
                st.sequences += 1;
                st.calls += out.calls;
                st.cut_short += u64::from(out.cut_short);
                st.time += t0.elapsed();
                for (k, v) in &out.statuses {
                    let e = st.histogram.entry(*k).or_default();
                    e.time += v.time;
                    for (a, b) in e.statuses.iter_mut().zip(v.statuses) {
                        *a += b;
                    }
                }
                let Some(f) = out.finding else {
                    continue;
                };
                let key = f.key();
                if let Some(r) = g.reports.get_mut(&key) {
                    r.occurrences += 1;
                    continue;
                }
                // Recorded at once (unshrunk), in case shrinking hangs.
                let at = f.call;
                g.reports.insert(
                    key.clone(),
                    Report {
                        finding: f,
                        trace: vec![],
                        calls: seq[..=at.min(seq.len() - 1)].to_vec(),
                        occurrences: 1,
                        first_case: case,
                        seed,
                        primary: FMUS[i],
                    },
                );
                (key, at)
            };
            let t1 = Instant::now();
            let minimal = shrink(&mut tree, &key, at, pair, settings.shrink_budget);
            watchdog::sequence(FMUS[i], &minimal);
            let replay = exec::run(pair, &minimal, true, HANG);
            let mut g = lock_as(&shared, generation);
            g.stats[i].time += t1.elapsed();
            if let Some(r) = g.reports.get_mut(&key) {
                r.trace = replay.trace;
                match replay.finding.filter(|f| f.key() == key) {
                    Some(f) => r.finding = f,
                    None => r.trace.push(
                        "     (the traced replay did not reproduce it: timing-dependent?)".into(),
                    ),
                }
                r.calls = minimal;
            }
        }
    }
}

fn histogram_line(h: &Histogram, function: &'static str) -> String {
    let c = h
        .get(&(0, function))
        .map(|t| t.statuses)
        .unwrap_or_default();
    format!(
        "{function} OK {} / Warning {} / Discard {} / Error {} / Fatal {}",
        c[0], c[1], c[2], c[3], c[4]
    )
}

/// The ten Model Exchange functions.
const ME_FUNCTIONS: [&str; 10] = [
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
];

/// The Model Exchange part of the coverage of the FMU under test: instances, calls of the
/// ten functions (OK/Warning and refused), the ones of the event iteration and the states.
fn model_exchange_line(h: &Histogram) -> String {
    let c = |f: &'static str| h.get(&(0, f)).map(|t| t.statuses).unwrap_or_default();
    let (mut total, mut accepted) = (0u64, 0u64);
    for f in ME_FUNCTIONS {
        let s = c(f);
        total += s.iter().sum::<u64>();
        accepted += s[0] + s[1];
    }
    let inst = c("fmi2Instantiate[fmuType=fmi2ModelExchange]");
    format!(
        "Model Exchange: {} instances ({} refused), {total} calls of the 10 ME functions \
         ({accepted} OK/Warning); {}; {}; {}",
        inst[0],
        inst[3],
        histogram_line(h, "fmi2NewDiscreteStates"),
        histogram_line(h, "fmi2SetContinuousStates"),
        histogram_line(h, "fmi2CompletedIntegratorStep"),
    )
}

/// The functions of the FMU under test that took the most time in total.
fn slowest(h: &Histogram) -> String {
    let mut v: Vec<_> = h.iter().filter(|((k, _), _)| *k == 0).collect();
    v.sort_by_key(|t| std::cmp::Reverse(t.1.time));
    v.iter()
        .take(3)
        .map(|((_, f), t)| format!("{f} {:.2} s", t.time.as_secs_f64()))
        .collect::<Vec<_>>()
        .join(", ")
}

#[test]
fn random_call_sequences_keep_the_fmi_contract() {
    let settings = Settings::from_env();
    let fmus: Arc<Vec<Fmu>> = Arc::new(FMUS.iter().map(|n| ffi::load(n)).collect());
    let shared = Arc::new(Mutex::new(Shared {
        reports: BTreeMap::new(),
        stats: (0..FMUS.len()).map(|_| FmuStats::default()).collect(),
        current: (0, 0),
    }));
    let t0 = Instant::now();
    let spawn = |generation: u64, from: (usize, u64)| {
        let (fmus, shared, settings) = (Arc::clone(&fmus), Arc::clone(&shared), settings.clone());
        std::thread::Builder::new()
            .name(format!("fuzz driver {generation}"))
            .spawn(move || drive(generation, fmus, shared, settings, from))
            .unwrap_or_else(|e| panic!("cannot start the driver thread: {e}"))
    };
    let mut driver = spawn(watchdog::generation(), (0, 0));
    let mut hangs = 0;
    loop {
        std::thread::sleep(Duration::from_millis(50));
        if driver.is_finished() {
            if let Err(p) = driver.join() {
                std::panic::resume_unwind(p);
            }
            break;
        }
        let Some((fmu, seq, index, running)) = watchdog::stuck(settings.abandon_after) else {
            continue;
        };
        let next = watchdog::abandon();
        hangs += 1;
        let mut g = lock(&shared);
        let (i, case) = g.current;
        let cut = seq[..=index.min(seq.len() - 1)].to_vec();
        let function = cut.last().map_or("?", |c| c.function());
        let victim = if cut.last().is_some_and(Call::to_other) {
            fmus[(i + 1) % FMUS.len()].name.clone()
        } else {
            fmu
        };
        // A separate key from the P6 findings of calls that returned late.
        let function: &'static str = Box::leak(format!("{function} (hang)").into_boxed_str());
        let key: Key = (victim.clone(), "P6", function);
        g.stats[i].hangs += 1;
        g.stats[i].sequences += 1;
        match g.reports.get_mut(&key) {
            Some(r) => r.occurrences += 1,
            None => {
                let finding = Finding {
                    fmu: victim,
                    property: "P6",
                    function,
                    detail: format!(
                        "call #{index} did not return within {:.0} s (an endless loop?); its \
                         thread was abandoned, the run goes on",
                        running.as_secs_f64()
                    ),
                    call: index,
                };
                g.reports.insert(
                    key,
                    Report {
                        finding,
                        trace: vec![],
                        calls: cut,
                        occurrences: 1,
                        first_case: case,
                        seed: settings.fmu_seed(i),
                        primary: FMUS[i],
                    },
                );
            }
        }
        drop(g);
        if hangs >= MAX_HANGS {
            eprintln!("fuzz_fmi: {hangs} hanging calls, stopping the run");
            break;
        }
        let fmu_hangs = lock(&shared).stats[i].hangs;
        let resume = if fmu_hangs >= MAX_HANGS_PER_FMU {
            eprintln!(
                "fuzz_fmi: {fmu_hangs} hanging calls in {}, going on with the next FMU",
                FMUS[i]
            );
            (i + 1, 0)
        } else {
            (i, case + 1)
        };
        driver = spawn(next, resume);
    }

    let g = lock(&shared);
    let (mut sequences, mut total_calls) = (0u64, 0u64);
    let mut coverage = vec![];
    for (i, st) in g.stats.iter().enumerate().filter(|(_, s)| s.started) {
        sequences += st.sequences;
        total_calls += st.calls;
        let h = &st.histogram;
        coverage.push(format!(
            "  {} (+ {} in the same process): {} sequences ({} cut short by the time budget, \
             {} hanging), {} calls, {:.1} s (in calls: {}); {}; {}; {}; {}; {}",
            FMUS[i],
            FMUS[(i + 1) % FMUS.len()],
            st.sequences,
            st.cut_short,
            st.hangs,
            st.calls,
            st.time.as_secs_f64(),
            slowest(h),
            histogram_line(h, "fmi2Instantiate"),
            histogram_line(h, "fmi2ExitInitializationMode"),
            histogram_line(h, "fmi2DoStep"),
            histogram_line(h, "fmi2GetDirectionalDerivative"),
            model_exchange_line(h),
        ));
    }
    for r in g.reports.values() {
        let f = &r.finding;
        eprintln!(
            "\n[{}] {} {}: {}\n  seen in {} sequence(s); first: case {} of seed {:#x} (FW_FUZZ_SEED={:#x} FW_FUZZ_ONLY={})\n  minimal sequence ({} calls; the last one fails):",
            f.property,
            f.fmu,
            f.function,
            f.detail,
            r.occurrences,
            r.first_case,
            r.seed,
            settings.seed,
            r.primary,
            r.calls.len()
        );
        if r.trace.is_empty() {
            for (k, c) in r.calls.iter().enumerate() {
                eprintln!("    {k:>3}  {c:?}");
            }
        } else {
            for line in &r.trace {
                eprintln!("    {line}");
            }
            eprintln!("  as generated: {:?}", r.calls);
        }
    }
    eprintln!("\nfuzz_fmi coverage:\n{}", coverage.join("\n"));
    let summary = format!(
        "fuzz_fmi summary: seed {:#x}, {sequences} sequences, {total_calls} calls, {} findings{}, {:.1} s",
        settings.seed,
        g.reports.len(),
        if g.reports.is_empty() {
            String::new()
        } else {
            format!(
                " ({})",
                g.reports
                    .values()
                    .map(|r| format!("{} {} {}", r.finding.property, r.finding.fmu, r.finding.function))
                    .collect::<Vec<_>>()
                    .join("; ")
            )
        },
        t0.elapsed().as_secs_f64()
    );
    println!("{summary}");
    eprintln!("{summary}");
    assert!(g.reports.is_empty(), "{summary}");
}
