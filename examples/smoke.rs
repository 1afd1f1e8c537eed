use friction_wedge::model::*;
use friction_wedge::solver::*;
fn main() {
    let p = Parameters::default();
    let c = Coefficients::for_parameters(&p).unwrap();
    println!(
        "up {:?}\ndown {:?}",
        c.up.nondimensional(&p),
        c.down.nondimensional(&p)
    );
    for f in [2.0, 5.0, 7.0, 10.0] {
        let ex = Excitation {
            frequency: f,
            ..Default::default()
        };
        let mut sim = Simulator::new(p, ex, SolverOptions::default(), 0.0, 0.0).unwrap();
        let mut n = 0;
        let mut sticks_at = vec![];
        let mut cl = 0;
        let t0 = std::time::Instant::now();
        for k in 1..=10000 {
            sim.advance_to(k as f64 * 1e-3, &mut |e: &Event| {
                n += 1;
                if e.to == Mode::Stick && e.time > 8.0 {
                    sticks_at.push((e.time, e.bolster_displacement));
                }
            })
            .unwrap();
            if sim.outputs().contact_lost {
                cl += 1;
            }
        }
        let o = sim.outputs();
        println!("f={f} events={n} sticks={} y={:.6e} E={:.6} iso={:.3} {:.3} contact_lost_steps={cl} dt={:?}", o.stick_count, o.bolster_displacement, o.friction_energy, o.isolation_rate, o.isolation_rate_with_offset, t0.elapsed());
        println!(
            "   last sticks {:?}",
            &sticks_at.iter().take(4).collect::<Vec<_>>()
        );
    }
}
#[allow(dead_code)]
fn unused() {}
