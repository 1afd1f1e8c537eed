//! Quick native timing of the exact solver (development aid; the benchmark is scripts/bench).
use friction_wedge::model::*;
use friction_wedge::solver::*;
fn main() {
    let stats = std::env::args().any(|a| a == "--stats");
    let runs: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let p = Parameters::default();
    let ex = Excitation::default();
    let opts = SolverOptions {
        track_statistics: stats,
        ..Default::default()
    };
    let mut best = f64::INFINITY;
    let mut acc = 0.0;
    for _ in 0..runs {
        let t0 = std::time::Instant::now();
        let mut sim = Simulator::new(p, ex, opts, 0.0, 0.0).unwrap();
        for k in 1..=10000 {
            sim.advance_to(k as f64 * 1e-3, &mut |_e: &Event| {})
                .unwrap();
            acc += sim.state().bolster_displacement;
        }
        best = best.min(t0.elapsed().as_secs_f64());
    }
    println!("stats={stats} best {:.3} ms ({acc:e})", best * 1e3);
}
