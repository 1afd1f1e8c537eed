//! Native cost of the solver: 10 s of simulated time at A = 15 mm, f = 7 Hz (Table 1) on a
//! 1 ms output grid, median over many runs. Run with `scripts/bench` (or
//! `cargo bench --bench solver`).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::hint::black_box;
use std::time::Instant;

use friction_wedge::model::Parameters;
use friction_wedge::solver::{Event, Excitation, Method, Simulator, SolverOptions};

#[path = "support/fmu_c_api.rs"]
mod fmu_c_api;

const STEPS: usize = 10_000;
const DT: f64 = 1e-3;

/// Runs 10 s on the grid; returns (displacements, events).
fn run(options: SolverOptions) -> (Vec<f64>, u64) {
    let mut sim = Simulator::new(
        Parameters::default(),
        Excitation::default(),
        options,
        0.0,
        0.0,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let mut ys = Vec::with_capacity(STEPS);
    let mut events = 0;
    for k in 1..=STEPS {
        sim.advance_to(k as f64 * DT, &mut |_: &Event| events += 1)
            .unwrap_or_else(|e| panic!("{e}"));
        ys.push(sim.state().bolster_displacement);
    }
    (ys, events)
}

/// Every grid value, event and final statistic of both settings, one `name value bits` a line.
fn dump(exact: SolverOptions, with_stats: SolverOptions, fmu: SolverOptions) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    for (name, opts) in [("exact", exact), ("stats", with_stats), ("fmu", fmu)] {
        let mut sim =
            Simulator::new(Parameters::default(), Excitation::default(), opts, 0.0, 0.0).unwrap();
        let mut events = Vec::new();
        for k in 1..=STEPS {
            sim.advance_to(k as f64 * DT, &mut |e: &Event| events.push(*e))
                .unwrap();
            let s = sim.state();
            for (what, v) in [("y", s.bolster_displacement), ("v", s.bolster_velocity)] {
                writeln!(out, "{name} {k} {what} {v:e} {:016x}", v.to_bits()).unwrap();
            }
            for e in events.drain(..) {
                for (what, v) in [("event_t", e.time), ("event_y", e.bolster_displacement)] {
                    writeln!(out, "{name} {k} {what} {v:e} {:016x}", v.to_bits()).unwrap();
                }
            }
        }
        let s = sim.statistics();
        for (what, v) in [
            ("friction_energy", s.friction_energy),
            ("integral_y", s.integral_displacement),
            ("integral_y2", s.integral_displacement_squared),
        ] {
            writeln!(out, "{name} end {what} {v:e} {:016x}", v.to_bits()).unwrap();
        }
    }
    out
}

fn median_ms(runs: usize, options: SolverOptions) -> (f64, f64, f64) {
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            black_box(run(options));
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    (times[0], times[runs / 2], times[runs - 1])
}

fn main() {
    let exact = SolverOptions {
        track_statistics: false,
        ..SolverOptions::default()
    };
    let with_stats = SolverOptions::default();
    // What the FMU runs by default: statistics, and the exact time of any loss of contact.
    let fmu_setting = SolverOptions {
        stop_at_contact_loss: true,
        ..SolverOptions::default()
    };
    let rk4 = SolverOptions {
        method: Method::PaperRk4,
        track_statistics: false,
        ..SolverOptions::default()
    };
    // `SOLVER_BENCH_PROFILE=N`: only N exact runs, nothing else (for callgrind instruction
    // counts: `SOLVER_BENCH_PROFILE=1 valgrind --tool=callgrind target/release/deps/solver-*`;
    // `=stats:N` runs with the statistics, `=fmu:N` with the FMU's default options, `=capi:N`
    // the built FMU through its C API, `=capi-all:N` the same reading every Real output).
    if let Ok(spec) = std::env::var("SOLVER_BENCH_PROFILE") {
        // `=capi:N`: N runs of the built FMU through its C API (`=capi-all:N` reading every
        // Real output after each step).
        let capi = [("capi:", false), ("capi-all:", true)]
            .into_iter()
            .find_map(|(prefix, every)| spec.strip_prefix(prefix).map(|n| (n, every)));
        if let Some((n, every)) = capi {
            let n: usize = n.parse().unwrap_or(1);
            if fmu_c_api::profile(STEPS, DT, n, every) {
                println!("{n} runs through the C API");
            }
            return;
        }
        let (opts, n) = if let Some(n) = spec.strip_prefix("stats:") {
            (with_stats, n)
        } else if let Some(n) = spec.strip_prefix("fmu:") {
            (fmu_setting, n)
        } else {
            (exact, spec.as_str())
        };
        let n: usize = n.parse().unwrap_or(1);
        let mut events = 0;
        for _ in 0..n {
            events += black_box(run(opts)).1;
        }
        println!("{n} runs, {events} events");
        return;
    }
    // `SOLVER_BENCH_MEDIAN=N`: only the exact solver's median over N runs [ms], one number
    // (for pairing with the Python references in scripts/bench_reference.py).
    if let Ok(n) = std::env::var("SOLVER_BENCH_MEDIAN") {
        let n: usize = n.parse().unwrap_or(51).max(1);
        println!("{:.6}", median_ms(n, exact).1);
        return;
    }
    // `SOLVER_BENCH_DUMP=file`: write the grid values and events of the plain exact run, of
    // the run with statistics and of the FMU's setting (with their final statistics) as exact
    // bit patterns, for comparing two builds.
    if let Ok(path) = std::env::var("SOLVER_BENCH_DUMP") {
        std::fs::write(&path, dump(exact, with_stats, fmu_setting)).unwrap();
        println!("wrote {path}");
        return;
    }
    let (ys, events) = run(exact);
    // Accuracy reference: the same motion advanced in one call per event-free stretch is the
    // closed form evaluated afresh; compare the grid run with a run on a 0.1 ms grid.
    let mut fine = Simulator::new(
        Parameters::default(),
        Excitation::default(),
        exact,
        0.0,
        0.0,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let mut worst: f64 = 0.0;
    for (k, y) in ys.iter().enumerate() {
        for j in 1..=10 {
            fine.advance_to((k as f64 + j as f64 / 10.0) * DT, &mut |_: &Event| {})
                .unwrap_or_else(|e| panic!("{e}"));
        }
        worst = worst.max((fine.state().bolster_displacement - y).abs());
    }
    let (ys_rk4, _) = run(rk4);
    let rk4_err = ys
        .iter()
        .zip(&ys_rk4)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("10 s at 15 mm / 7 Hz, 1 ms output grid ({STEPS} points), {events} events");
    println!("grid independence: max |Y_b(1 ms grid) - Y_b(0.1 ms grid)| = {worst:.2e} m");
    let mut kernel = Vec::new();
    for (name, opts, runs) in [
        ("exact solver", exact, 101),
        (
            "exact solver + friction energy and RMS statistics",
            with_stats,
            51,
        ),
        (
            "exact solver + statistics + contact-loss search (the FMU's default options)",
            fmu_setting,
            51,
        ),
        ("paper's RK4 (0.001 in tau)", rk4, 11),
    ] {
        let (min, med, max) = median_ms(runs, opts);
        println!("{name}: median {med:.3} ms (min {min:.3}, max {max:.3}, {runs} runs)");
        kernel.push(med);
    }
    println!("paper's RK4 deviation from the exact solution: max {rk4_err:.2e} m");
    // The product path, same run, same process: the built FMU through its C API.
    if let Some((one, all)) = fmu_c_api::medians(STEPS, DT) {
        println!(
            "built FMU through its C API (instantiate .. free, fmi2DoStep + fmi2GetReal of \
             bolster_displacement per step): median {one:.3} ms = {:.2}x the kernel with \
             statistics, {:.2}x the kernel with the FMU's default options, {:.2}x the plain \
             exact kernel",
            one / kernel[1],
            one / kernel[2],
            one / kernel[0]
        );
        println!(
            "built FMU through its C API, every Real output read after each step: median \
             {all:.3} ms ({:.2} us per step)",
            all * 1e3 / STEPS as f64
        );
    }
}
