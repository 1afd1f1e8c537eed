//! Unit tests of the car body.

#![allow(clippy::unwrap_used)]
use super::*;

#[test]
fn van_loan_work_matches_fine_quadrature() {
    let p = CarBodyParameters {
        center_plate_damping: 3.0e5,
        ..Default::default()
    };
    let mut b = CarBody::new(p, 0.0, [1e-3, 0.02, 1e-4, -0.003]).unwrap();
    let jets = [
        [0.002, 0.01, -0.3, 2.0],
        [0.01, -0.3, 2.0, 5.0],
        [-0.001, 0.02, 0.4, -1.0],
        [0.02, 0.4, -1.0, 3.0],
    ];
    let h = 2e-3;
    // Reference: many small exact steps of the sampled polynomial inputs, power by Simpson.
    let mut fine = b.clone();
    let n = 2000;
    let dt = h / n as f64;
    let mut work = 0.0;
    let power = |c: &CarBody, s: f64| {
        let u = eval(&jets, s);
        let f = c.center_plate_forces(&u);
        f[0] * u[1] + f[1] * u[3]
    };
    for i in 0..n {
        let s0 = i as f64 * dt;
        let p0 = power(&fine, s0);
        let mut mid = fine.clone();
        mid.step(dt / 2.0, &shift(&jets, s0)).unwrap();
        let pm = power(&mid, s0 + dt / 2.0);
        fine.step(dt, &shift(&jets, s0)).unwrap();
        let p1 = power(&fine, s0 + dt);
        work += dt / 6.0 * (p0 + 4.0 * pm + p1);
    }
    b.step(h, &jets).unwrap();
    assert!((b.center_plate_work() - work).abs() < 1e-9 * work.abs().max(1.0));
    for i in 0..4 {
        assert!((b.body()[i] - fine.body()[i]).abs() < 1e-12 * (1.0 + b.body()[i].abs()));
    }
}

fn eval(jets: &InputJets, s: f64) -> [f64; 4] {
    let mut u = [0.0; 4];
    for (i, j) in jets.iter().enumerate() {
        u[i] = j[0] + j[1] * s + j[2] * s * s / 2.0 + j[3] * s * s * s / 6.0;
    }
    u
}

fn shift(jets: &InputJets, s: f64) -> InputJets {
    let mut out = [[0.0; 4]; 4];
    for (i, j) in jets.iter().enumerate() {
        out[i] = [
            j[0] + j[1] * s + j[2] * s * s / 2.0 + j[3] * s * s * s / 6.0,
            j[1] + j[2] * s + j[3] * s * s / 2.0,
            j[2] + j[3] * s,
            j[3],
        ];
    }
    out
}

#[test]
fn reused_operators_on_a_host_grid_agree_with_fresh_ones_to_the_rounding_of_time() {
    // A master's grid tc = k h: the effective steps (tc + h) − t differ from h in the last
    // bits of t. Reference: fresh operators for every effective step (a rebuilt body).
    let p = CarBodyParameters {
        center_plate_damping: 3.0e5,
        ..Default::default()
    };
    let h = 1e-4;
    let mut cached = CarBody::new(p, 0.0, [1e-3, 0.02, 1e-4, -0.003]).unwrap();
    let mut fresh = cached.clone();
    let mut differing_steps = 0;
    let mut worst: f64 = 0.0;
    for k in 0..2000 {
        let t = cached.time();
        // The grid; every 50th step ends 1e-10 s early (the next one catches up): sizes
        // that must not reuse the grid's operators (a loose tolerance fails the bound).
        let early = if k % 50 == 49 { 1e-10 } else { 0.0 };
        let h_eff = ((k + 1) as f64 * h - early) - t;
        differing_steps += usize::from(h_eff != h && (h_eff - h).abs() < 1e-15);
        let s = (k as f64 * h * 40.0).sin();
        let jets = [[1e-3 * s, 0.04 * s, 0.0, 0.0]; 4];
        cached.step(h_eff, &jets).unwrap();
        let state = CarBodyState {
            step_size: None,
            ..fresh.state()
        };
        let mut rebuilt = CarBody::from_state(&state).unwrap();
        rebuilt.step(h_eff, &jets).unwrap();
        fresh = rebuilt;
        for (a, b) in cached.body().iter().zip(fresh.body()) {
            worst = worst.max((a - b).abs());
        }
    }
    eprintln!("{differing_steps} steps off the grid's h; worst difference {worst:e} m");
    assert!(
        differing_steps > 100,
        "the grid must exercise the tolerance: {differing_steps}"
    );
    // Per step |ẋ| · 4 ε (t + h) with |ẋ| < 0.1, summed over the steps: below 2e-14.
    assert!(
        worst < 2e-14,
        "cached and fresh operators differ by {worst:e}"
    );
    let dw = (cached.center_plate_work() - fresh.center_plate_work()).abs();
    assert!(
        dw < 1e-9 * fresh.center_plate_work().abs().max(1.0),
        "work differs by {dw:e}"
    );
}
