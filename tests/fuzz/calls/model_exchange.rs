//! The Model Exchange calls of a fuzzed sequence (`Call::Me`): the ten ME functions, their
//! argument selectors, and the proptest strategies (any single ME call; the happy path to
//! continuous-time mode; runs of integrator steps with event handling).

use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::select;

use super::strategies::SPECIAL_REALS;
use super::{Call, InstKind, Lib, Nulls, RealV, Stop, Target, VarSel};

/// An array length argument (nx or ni).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Len {
    /// The declared count.
    Declared,
    /// The declared count plus this (saturating at 0; the host's buffer is always large
    /// enough for what it passes).
    Off(i8),
}

/// The time of fmi2SetTime.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeSel {
    /// The FMU's current time (as the host models it).
    Current,
    /// Current time + this.
    Plus(f64),
    /// This value.
    Abs(f64),
}

/// The states of fmi2SetContinuousStates.
#[derive(Debug, Clone, PartialEq)]
pub enum StatesSel {
    /// The FMU's current states, read back first.
    Current,
    /// An explicit Euler step of this size from the current states and derivatives.
    Euler(f64),
    /// The current states with element `k % n` replaced by this value.
    Poke(u8, f64),
    /// These values (padded with 0 or cut to the passed length).
    Lit(Vec<f64>),
}

/// One Model Exchange call (the component argument is in `Call::Me`).
#[derive(Debug, Clone, PartialEq)]
pub enum MeCall {
    EnterEventMode,
    /// eventInfo NULL when `null_info`.
    NewDiscreteStates {
        null_info: bool,
    },
    EnterContinuousTimeMode,
    /// enterEventMode/terminateSimulation NULL when `null_flags`.
    CompletedIntegratorStep {
        no_set_prior: bool,
        null_flags: bool,
    },
    SetTime(TimeSel),
    SetContinuousStates {
        x: StatesSel,
        n: Len,
        null: bool,
    },
    GetDerivatives {
        n: Len,
        null: bool,
    },
    GetEventIndicators {
        n: Len,
        null: bool,
    },
    GetContinuousStates {
        n: Len,
        null: bool,
    },
    GetNominalsOfContinuousStates {
        n: Len,
        null: bool,
    },
}

impl MeCall {
    /// The C function this call invokes.
    pub fn function(&self) -> &'static str {
        match self {
            MeCall::EnterEventMode => "fmi2EnterEventMode",
            MeCall::NewDiscreteStates { .. } => "fmi2NewDiscreteStates",
            MeCall::EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
            MeCall::CompletedIntegratorStep { .. } => "fmi2CompletedIntegratorStep",
            MeCall::SetTime(_) => "fmi2SetTime",
            MeCall::SetContinuousStates { .. } => "fmi2SetContinuousStates",
            MeCall::GetDerivatives { .. } => "fmi2GetDerivatives",
            MeCall::GetEventIndicators { .. } => "fmi2GetEventIndicators",
            MeCall::GetContinuousStates { .. } => "fmi2GetContinuousStates",
            MeCall::GetNominalsOfContinuousStates { .. } => "fmi2GetNominalsOfContinuousStates",
        }
    }
}

// ---------------------------------------------------------------------------------------
// Strategies
// ---------------------------------------------------------------------------------------

/// Times for fmi2SetTime: far ones among them (a jump of 1e15 s crosses ~7e15 excitation
/// periods, the event iteration must not count them one by one).
const TIMES: &[f64] = &[1e9, 1e15, 1e50, 1e99, 1e101, -1e-3];

fn len() -> impl Strategy<Value = Len> {
    prop_oneof![8 => Just(Len::Declared), 2 => (-6i8..=3).prop_map(Len::Off)]
}

fn null() -> impl Strategy<Value = bool> {
    prop::bool::weighted(0.08)
}

fn time_sel() -> impl Strategy<Value = TimeSel> {
    prop_oneof![
        3 => Just(TimeSel::Current),
        6 => select(&[1e-4, 1e-3, 1e-3, 0.01, 1e-9, 0.0, -1e-3, 1.0][..]).prop_map(TimeSel::Plus),
        1 => select(TIMES).prop_map(TimeSel::Plus),
        2 => select(SPECIAL_REALS).prop_map(TimeSel::Abs),
    ]
}

fn state_value() -> impl Strategy<Value = f64> {
    prop_oneof![3 => -1.0f64..1.0, 4 => select(SPECIAL_REALS), 1 => select(TIMES)]
}

fn states_sel() -> impl Strategy<Value = StatesSel> {
    prop_oneof![
        3 => Just(StatesSel::Current),
        6 => select(&[1e-4, 1e-3, 0.01, 1.0, -1e-3][..]).prop_map(StatesSel::Euler),
        3 => (any::<u8>(), state_value()).prop_map(|(k, x)| StatesSel::Poke(k, x)),
        1 => vec(state_value(), 0..7).prop_map(StatesSel::Lit),
    ]
}

/// Any single ME call, arguments valid or not.
pub fn me_call() -> impl Strategy<Value = MeCall> {
    prop_oneof![
        2 => Just(MeCall::EnterEventMode),
        2 => null().prop_map(|null_info| MeCall::NewDiscreteStates { null_info }),
        2 => Just(MeCall::EnterContinuousTimeMode),
        2 => (any::<bool>(), null()).prop_map(|(no_set_prior, null_flags)| {
            MeCall::CompletedIntegratorStep { no_set_prior, null_flags }
        }),
        3 => time_sel().prop_map(MeCall::SetTime),
        3 => (states_sel(), len(), null())
            .prop_map(|(x, n, null)| MeCall::SetContinuousStates { x, n, null }),
        2 => (len(), null()).prop_map(|(n, null)| MeCall::GetDerivatives { n, null }),
        2 => (len(), null()).prop_map(|(n, null)| MeCall::GetEventIndicators { n, null }),
        1 => (len(), null()).prop_map(|(n, null)| MeCall::GetContinuousStates { n, null }),
        1 => (len(), null())
            .prop_map(|(n, null)| MeCall::GetNominalsOfContinuousStates { n, null }),
    ]
}

fn target() -> impl Strategy<Value = Target> {
    prop_oneof![
        12 => Just(Target::Last),
        4 => any::<u8>().prop_map(Target::Live),
        1 => Just(Target::Null),
        1 => any::<u8>().prop_map(Target::Freed),
        1 => any::<u8>().prop_map(Target::Foreign),
        1 => Just(Target::Garbage),
    ]
}

/// Any single ME call on any component (the other FMU's too).
pub fn any_me_call() -> impl Strategy<Value = Call> {
    (
        prop_oneof![9 => Just(Lib::Primary), 1 => Just(Lib::Other)],
        target(),
        me_call(),
    )
        .prop_map(|(lib, t, call)| Call::Me { lib, t, call })
}

fn me(call: MeCall) -> Call {
    Call::Me {
        lib: Lib::Primary,
        t: Target::Last,
        call,
    }
}

/// Instantiate as Model Exchange + setup + enter + a few settings + exit + the first event
/// iteration + continuous-time mode: the happy path of an ME host.
pub fn me_init_chunk() -> impl Strategy<Value = Vec<Call>> {
    let (lib, t) = (Lib::Primary, Target::Last);
    let setting = prop_oneof![
        3 => (any::<u8>(), select(&[1.0, 0.5, 2.0, 10.0 / 7.0, 1.1][..])).prop_map(move |(k, f)| {
            Call::SetReal { lib, t, items: vec![(VarSel::Param(k), RealV::Start(f))], nulls: Nulls::None }
        }),
        1 => (any::<u8>(), select(&[0, 1, 2][..])).prop_map(move |(k, v)| Call::SetInteger {
            lib, t, items: vec![(VarSel::Param(k), v)], nulls: Nulls::None
        }),
        1 => Just(Call::SetInteger {
            lib, t, items: vec![(VarSel::Named("contact_loss_action"), 1)], nulls: Nulls::None
        }),
        1 => Just(Call::SetReal {
            lib, t, items: vec![(VarSel::Named("excitation_frequency"), RealV::Lit(10.0))],
            nulls: Nulls::None
        }),
    ];
    (
        any::<bool>(),
        select(&[0.0, 0.0, 1.0][..]),
        vec(setting, 0..3),
        prop::bool::weighted(0.85),
    )
        .prop_map(move |(logging_on, start, settings, ct)| {
            let mut v = vec![
                Call::Instantiate {
                    lib,
                    kind: InstKind::ModelExchange,
                    logging_on,
                    visible: false,
                },
                Call::SetupExperiment {
                    lib,
                    t,
                    tolerance: None,
                    start,
                    stop: Stop::Undefined(0.0),
                },
                Call::EnterInitializationMode { lib, t },
            ];
            v.extend(settings);
            v.push(Call::ExitInitializationMode { lib, t });
            v.push(me(MeCall::NewDiscreteStates { null_info: false }));
            if ct {
                v.push(me(MeCall::EnterContinuousTimeMode));
            }
            v
        })
}

/// Integrator steps on the last instance (time, Euler states, completed step, indicators)
/// and event handling (enter event mode, event iteration, back to continuous time), with
/// input sets and reads in between.
pub fn me_steps_chunk() -> impl Strategy<Value = Vec<Call>> {
    let (lib, t) = (Lib::Primary, Target::Last);
    let step = select(&[1e-4, 1e-3, 1e-3, 5e-3][..]).prop_map(|h| {
        vec![
            me(MeCall::SetTime(TimeSel::Plus(h))),
            me(MeCall::SetContinuousStates {
                x: StatesSel::Euler(h),
                n: Len::Declared,
                null: false,
            }),
            me(MeCall::CompletedIntegratorStep {
                no_set_prior: true,
                null_flags: false,
            }),
            me(MeCall::GetEventIndicators {
                n: Len::Declared,
                null: false,
            }),
        ]
    });
    let event = Just(vec![
        me(MeCall::EnterEventMode),
        me(MeCall::NewDiscreteStates { null_info: false }),
        me(MeCall::GetContinuousStates {
            n: Len::Declared,
            null: false,
        }),
        me(MeCall::EnterContinuousTimeMode),
    ]);
    let other = prop_oneof![
        2 => me_call().prop_map(me),
        1 => (any::<u8>(), prop_oneof![3 => (-10.0f64..10.0).prop_map(RealV::Lit), 1 => select(SPECIAL_REALS).prop_map(RealV::Lit)])
            .prop_map(move |(k, v)| Call::SetReal {
                lib, t, items: vec![(VarSel::Input(k), v)], nulls: Nulls::None
            }),
        1 => any::<u8>().prop_map(move |k| Call::GetReal {
            lib, t, vrs: vec![VarSel::Output(k)], nulls: Nulls::None
        }),
    ]
    .prop_map(|c| vec![c]);
    vec(prop_oneof![8 => step, 2 => event, 2 => other], 1..16)
        .prop_map(|v| v.into_iter().flatten().collect())
}
