//! The invariant behind the FrictionWedge FMU's output check: with valid parameters, inputs
//! within their limits and a state that passes `SolverState::check_bounded`, every output is
//! finite. The FMU checks the state's bound after each step instead of computing every output,
//! so this property test (parameters, inputs and states drawn over their whole ranges, ends
//! included) is what makes that check sound.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use friction_wedge::model::{limits, Parameters, SlidingDirection};
use friction_wedge::solver::{
    Excitation, ExcitationSource, InputTrajectory, Mode, Outputs, Signal, Simulator, SolverOptions,
    SolverState,
};
use proptest::prelude::*;

/// A positive value log-uniform in `[lo, hi]`, the ends themselves often.
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(lo),
        1 => Just(hi),
        6 => (lo.ln()..=hi.ln()).prop_map(move |x: f64| x.exp().clamp(lo, hi)),
    ]
}

/// A value with |x| ≤ `max`: 0, ±max, the smallest subnormal, or a sign times a log-uniform
/// magnitude.
fn signed(max: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(0.0),
        1 => Just(max),
        1 => Just(-max),
        1 => Just(TINY),
        6 => (any::<bool>(), log_uniform(max * 1e-40, max))
            .prop_map(|(neg, m)| if neg { -m } else { m }),
    ]
}

/// The smallest positive double (subnormal): hosts may set it, and the fuzzer does.
const TINY: f64 = 5e-324;

/// A non-negative value ≤ `max`: 0, the smallest subnormal, or log-uniform over the doubles.
fn non_negative(max: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(0.0),
        1 => Just(TINY),
        1 => Just(f64::MIN_POSITIVE),
        4 => log_uniform(1e-300, max),
    ]
}

/// Parameters drawn where the model accepts them often: the bolster's natural angular
/// frequency over its whole range (K_b = M_b ω0², ends included), the wedge's mass and spring
/// within ratios of 1e-4 … 1e4 of the bolster's (every value then clamped to its limits).
fn parameters() -> impl Strategy<Value = Parameters> {
    let angle = |lo: f64, hi: f64| prop_oneof![Just(lo), Just(hi), lo..hi];
    let clamp = |x: f64, (lo, hi): (f64, f64)| x.clamp(lo, hi);
    let unit = || prop_oneof![Just(0.0), Just(TINY), Just(1.0), 0.0..1.0];
    (
        (
            log_uniform(limits::MASS.0, limits::MASS.1),
            log_uniform(limits::ANGULAR_FREQUENCY.0, limits::ANGULAR_FREQUENCY.1),
        ),
        (log_uniform(1e-4, 1e4), log_uniform(1e-4, 1e4)),
        (
            angle(1e-9, std::f64::consts::FRAC_PI_2 - 1e-9),
            angle(
                -std::f64::consts::FRAC_PI_2 + 1e-9,
                std::f64::consts::FRAC_PI_2 - 1e-9,
            ),
        ),
        (unit(), unit()),
        (signed(limits::MAX_LENGTH), signed(limits::MAX_LENGTH)),
        prop_oneof![
            1 => Just(TINY),
            4 => log_uniform(1e-300, limits::MAX_GRAVITY),
        ],
    )
        .prop_map(
            move |(
                (mb, w0),
                (mass_ratio, stiffness_ratio),
                (alpha, gamma),
                (mu_ws, mu_wb),
                (yw0, yb0),
                g,
            )| {
                let kb = clamp(mb * w0 * w0, limits::STIFFNESS);
                Parameters {
                    wedge_mass: clamp(mb * mass_ratio, limits::MASS),
                    bolster_mass: mb,
                    wedge_spring_stiffness: clamp(kb * stiffness_ratio, limits::STIFFNESS),
                    bolster_spring_stiffness: kb,
                    wedge_angle: alpha,
                    side_frame_angle: gamma,
                    friction_coefficient_wedge_side_frame: mu_ws,
                    friction_coefficient_wedge_bolster: mu_wb,
                    wedge_spring_offset: yw0,
                    bolster_spring_offset: yb0,
                    gravity: g,
                }
            },
        )
}

fn excitation() -> impl Strategy<Value = Excitation> {
    let max_frequency = limits::ANGULAR_FREQUENCY.1 / (2.0 * std::f64::consts::PI);
    (
        any::<bool>(),
        non_negative(limits::MAX_LENGTH),
        non_negative(max_frequency),
    )
        .prop_map(|(inputs, amplitude, frequency)| Excitation {
            source: if inputs {
                ExcitationSource::Inputs
            } else {
                ExcitationSource::InternalHarmonic
            },
            amplitude,
            frequency,
        })
}

/// A polynomial input the FMU accepts: value within `bound`, the k-th derivative within
/// bound · ω_max^k (its coefficient of s^k is that over k!).
fn input(bound: f64) -> impl Strategy<Value = Signal> {
    let w = limits::ANGULAR_FREQUENCY.1;
    (
        signed(bound),
        signed(bound * w),
        signed(bound * w * w),
        signed(bound * w * w * w),
    )
        .prop_map(|(p0, d1, d2, d3)| Signal {
            poly: [p0, d1, 0.5 * d2, d3 / 6.0],
            ..Signal::default()
        })
}

fn inputs() -> impl Strategy<Value = InputTrajectory> {
    (
        input(limits::MAX_LENGTH),
        input(limits::MAX_VELOCITY),
        input(limits::MAX_ACCELERATION),
        input(limits::MAX_FORCE),
    )
        .prop_map(|(d, v, a, f)| InputTrajectory {
            reference_time: 0.0,
            side_frame_displacement: d,
            side_frame_velocity: v,
            side_frame_acceleration: a,
            bolster_external_force: f,
        })
}

/// The continuous quantities of a state within its bound, the mode and the counters.
#[derive(Debug, Clone)]
struct Drawn {
    values: [f64; 8],
    span: f64,
    mode: u8,
    periods: u64,
}

fn drawn() -> impl Strategy<Value = Drawn> {
    let m = limits::MAX_STATE;
    (
        [
            signed(m),
            signed(m),
            signed(m),
            signed(m),
            signed(m),
            signed(m),
            signed(m),
            signed(m),
        ],
        signed(limits::MAX_INPUT_SPAN),
        0u8..3,
        prop_oneof![Just(0u64), Just(1), Just(u64::MAX), any::<u64>()],
    )
        .prop_map(|(values, span, mode, periods)| Drawn {
            values,
            span,
            mode,
            periods,
        })
}

fn every_real(o: &Outputs) -> [(&'static str, f64); 20] {
    [
        ("time", o.time),
        ("bolster_displacement", o.bolster_displacement),
        ("bolster_velocity", o.bolster_velocity),
        ("bolster_acceleration", o.bolster_acceleration),
        ("wedge_vertical_displacement", o.wedge_vertical_displacement),
        (
            "wedge_horizontal_displacement",
            o.wedge_horizontal_displacement,
        ),
        ("normal_side_frame", o.forces.normal_side_frame),
        ("friction_side_frame", o.forces.friction_side_frame),
        ("normal_bolster", o.forces.normal_bolster),
        ("friction_bolster", o.forces.friction_bolster),
        ("force_on_side_frame", o.force_on_side_frame),
        ("friction_energy", o.friction_energy),
        ("excitation_displacement", o.excitation_displacement),
        ("excitation_velocity", o.excitation_velocity),
        ("excitation_acceleration", o.excitation_acceleration),
        ("bolster_external_force", o.bolster_external_force),
        ("isolation_rate", o.isolation_rate),
        ("isolation_rate_with_offset", o.isolation_rate_with_offset),
        (
            "bolster_absolute_displacement",
            o.excitation_displacement + o.bolster_displacement,
        ),
        (
            "bolster_absolute_acceleration",
            o.excitation_acceleration + o.bolster_acceleration,
        ),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 4000,
        max_global_rejects: 1_000_000,
        max_local_rejects: 1_000_000,
        ..ProptestConfig::default()
    })]

    #[test]
    fn a_bounded_state_has_finite_outputs(
        params in parameters(),
        excitation in excitation(),
        inputs in inputs(),
        drawn in drawn(),
    ) {
        let sim = Simulator::new(params, excitation, SolverOptions::default(), 0.0, 0.0);
        // Only parameters the FMU accepts.
        prop_assume!(sim.is_ok());
        let mut sim = sim.unwrap();
        // The time is drawn as the inputs' reference time plus the span (drawing the time
        // itself would round most spans away against a large time).
        let [reference, y, v, e, iy, iy2, piy, piy2] = drawn.values;
        let t = reference + drawn.span;
        let mut state = SolverState::initial(y, v);
        state.time = t;
        state.mode = match drawn.mode {
            0 => Mode::Stick,
            1 => Mode::Slide(SlidingDirection::Up),
            _ => Mode::Slide(SlidingDirection::Down),
        };
        state.friction_energy = e;
        state.integral_displacement = iy;
        state.integral_displacement_squared = iy2;
        state.period_integral_displacement = piy;
        state.period_integral_displacement_squared = piy2;
        state.completed_periods = drawn.periods;
        state.inputs = InputTrajectory { reference_time: reference, ..inputs };
        // The sum may leave the bound: the drawn state must pass the check itself.
        prop_assume!(state.check_bounded().is_ok());
        sim.set_state(state).unwrap();
        let outputs = sim.outputs();
        for (name, x) in every_real(&outputs) {
            prop_assert!(x.is_finite(), "{name} = {x} from {state:?}");
        }
    }
}

#[test]
fn an_unbounded_state_is_refused_with_its_name() {
    let mut state = SolverState::initial(0.0, 0.0);
    assert!(state.check_bounded().is_ok());
    state.integral_displacement_squared = f64::NAN;
    let e = state.check_bounded().unwrap_err();
    assert!(
        e.message.contains("integral_displacement_squared"),
        "{}",
        e.message
    );
    state.integral_displacement_squared = 0.0;
    state.inputs.reference_time = -2.0 * limits::MAX_INPUT_SPAN;
    let e = state.check_bounded().unwrap_err();
    assert!(e.message.contains("reference_time"), "{}", e.message);
}
