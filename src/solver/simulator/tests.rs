//! Unit tests of the simulator.

use super::*;

/// A state saved at any communication point continues bit-identically, also in the middle
/// of a slide whose event was certified by a search started before the save.
#[test]
fn restored_states_continue_bit_identically_everywhere() -> Result<(), ModelError> {
    let opts = SolverOptions {
        stop_at_contact_loss: true,
        ..SolverOptions::default()
    };
    let new = || Simulator::new(Parameters::default(), Excitation::default(), opts, 0.0, 0.0);
    let (n, run) = (1000, 40);
    let mut sim = new()?;
    let mut states = Vec::with_capacity(n);
    let mut trace = Vec::with_capacity(n);
    let bits = |s: &SolverState| {
        (
            s.bolster_displacement.to_bits(),
            s.bolster_velocity.to_bits(),
            s.friction_energy.to_bits(),
        )
    };
    for k in 1..=n {
        states.push(*sim.state());
        sim.advance_to(k as f64 * 1e-3, &mut |_| {})?;
        trace.push(bits(sim.state()));
    }
    for start in (0..n - run).step_by(3) {
        let mut restored = new()?;
        restored.set_state(states[start])?;
        for k in start + 1..=start + run {
            restored.advance_to(k as f64 * 1e-3, &mut |_| {})?;
            assert_eq!(
                bits(restored.state()),
                trace[k - 1],
                "restored at step {start}, differs after step {k}"
            );
        }
    }
    Ok(())
}
