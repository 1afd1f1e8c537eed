//! The value pools and the proptest strategies generating the calls: any single call, and
//! whole sequences of chunks (the happy path to StepComplete, runs of steps, FMU-state round
//! trips, a contact loss).

use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::select;

use super::model_exchange::{any_me_call, me_init_chunk, me_steps_chunk};
use super::{
    BlobSel, Buf, Call, Cats, InstKind, Lib, Mutation, Nulls, RealV, Slot, StateSel, Stop, Target,
    Tc, VarSel,
};

// ---------------------------------------------------------------------------------------
// Value pools
// ---------------------------------------------------------------------------------------

/// Typical values first (proptest's `select` shrinks towards the front).
pub const SPECIAL_REALS: &[f64] = &[
    0.0,
    1.0,
    -1.0,
    0.015,
    7.0,
    -0.0,
    1e-3,
    1e3,
    1e6,
    5e-324,
    -5e-324,
    2.2250738585072014e-308,
    1e-300,
    -1e-300,
    1e300,
    -1e300,
    f64::MAX,
    -f64::MAX,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
];

/// Factors applied to a variable's start value.
const START_FACTORS: &[f64] = &[
    1.0,
    0.5,
    2.0,
    10.0 / 7.0,
    1.1,
    0.0,
    -1.0,
    10.0,
    1e3,
    1e6,
    1e300,
    f64::NAN,
];

/// Communication step sizes.
pub const STEP_SIZES: &[f64] = &[1e-3, 0.05, 1e-6, 1.0, 1e3, 1e300, 0.0, -1.0, f64::NAN];

/// Integer values.
const INTEGERS: &[i32] = &[0, 1, 2, -1, 3, 100, i32::MAX, i32::MIN];

/// fmi2Boolean values (only 0 and 1 are valid).
const BOOLEANS: &[i32] = &[0, 1, 2, -1, i32::MIN];

/// Log category names, including unknown ones.
const CATEGORIES: &[&str] = &[
    "logAll",
    "logEvents",
    "logStatusWarning",
    "logStatusError",
    "logStatusFatal",
    "LOGALL",
    "",
    "logEvents ",
];

/// Raw value references (mostly unknown).
const RAW_VRS: &[u32] = &[0, 999, 17, 25, 99, 1 << 31, u32::MAX, 1, 100];

/// fmi2StatusKind values: the four defined ones and invalid ones.
const STATUS_KINDS: &[i32] = &[0, 1, 2, 3, -1, 4, i32::MAX];

// ---------------------------------------------------------------------------------------
// Strategies
// ---------------------------------------------------------------------------------------

fn lib() -> impl Strategy<Value = Lib> {
    prop_oneof![9 => Just(Lib::Primary), 1 => Just(Lib::Other)]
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

fn var_sel() -> impl Strategy<Value = VarSel> {
    prop_oneof![
        3 => any::<u8>().prop_map(VarSel::Input),
        3 => any::<u8>().prop_map(VarSel::Param),
        3 => any::<u8>().prop_map(VarSel::Output),
        1 => any::<u8>().prop_map(VarSel::CalcParam),
        1 => any::<u8>().prop_map(VarSel::Any),
        1 => select(RAW_VRS).prop_map(VarSel::Raw),
    ]
}

/// Mostly the unknowns fmi2GetDirectionalDerivative takes (Real outputs), sometimes any.
fn unknown_sel() -> impl Strategy<Value = VarSel> {
    prop_oneof![6 => any::<u8>().prop_map(VarSel::Output), 1 => var_sel()]
}

/// Mostly the knowns fmi2GetDirectionalDerivative takes (Real inputs), sometimes any.
fn known_sel() -> impl Strategy<Value = VarSel> {
    prop_oneof![6 => any::<u8>().prop_map(VarSel::Input), 1 => var_sel()]
}

fn real() -> impl Strategy<Value = f64> {
    prop_oneof![3 => -10.0f64..10.0, 4 => select(SPECIAL_REALS)]
}

fn real_v() -> impl Strategy<Value = RealV> {
    prop_oneof![
        3 => real().prop_map(RealV::Lit),
        2 => select(START_FACTORS).prop_map(RealV::Start),
    ]
}

fn nulls() -> impl Strategy<Value = Nulls> {
    prop_oneof![
        12 => Just(Nulls::None),
        1 => Just(Nulls::Vr),
        1 => Just(Nulls::Value),
        1 => Just(Nulls::Order),
    ]
}

fn cats() -> impl Strategy<Value = Cats> {
    prop_oneof![
        8 => vec(select(CATEGORIES), 0..3).prop_map(Cats::Names),
        1 => Just(Cats::NullArray),
        1 => Just(Cats::NullElement),
    ]
}

fn stop() -> impl Strategy<Value = Stop> {
    prop_oneof![
        3 => select(&[0.0, 1.0, f64::NAN][..]).prop_map(Stop::Undefined),
        3 => select(&[10.0, 1.0, 0.01, 0.0, -1.0, 1e300][..]).prop_map(Stop::Rel),
        1 => select(SPECIAL_REALS).prop_map(Stop::Abs),
    ]
}

fn tc() -> impl Strategy<Value = Tc> {
    prop_oneof![
        12 => Just(Tc::Current),
        1 => select(&[1e-3, -1e-3, 1e-12, 1e-6, 1.0, -1e300][..]).prop_map(Tc::Plus),
        1 => select(&[1e-10, -1e-10, 1e-8, 1e-15][..]).prop_map(Tc::Scaled),
        1 => select(SPECIAL_REALS).prop_map(Tc::Abs),
    ]
}

fn step_size() -> impl Strategy<Value = f64> {
    prop_oneof![6 => select(&[1e-3, 0.05][..]), 3 => select(STEP_SIZES)]
}

fn state_sel() -> impl Strategy<Value = StateSel> {
    prop_oneof![
        6 => Just(StateSel::Latest),
        3 => any::<u8>().prop_map(StateSel::Any),
        1 => Just(StateSel::Null),
        1 => Just(StateSel::Garbage),
    ]
}

fn slot() -> impl Strategy<Value = Slot> {
    prop_oneof![
        6 => Just(Slot::Holding(StateSel::Null)),
        3 => state_sel().prop_map(Slot::Holding),
        1 => Just(Slot::NullPtr),
    ]
}

fn buf() -> impl Strategy<Value = Buf> {
    prop_oneof![
        8 => Just(Buf::Exact),
        1 => Just(Buf::Larger),
        1 => Just(Buf::Smaller),
        1 => Just(Buf::Zero),
        1 => Just(Buf::Null),
    ]
}

fn blob_sel() -> impl Strategy<Value = BlobSel> {
    prop_oneof![
        6 => Just(BlobSel::Latest),
        3 => any::<u8>().prop_map(BlobSel::Any),
        1 => vec(any::<u8>(), 0..40).prop_map(BlobSel::Bytes),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        5 => Just(Mutation::None),
        3 => (any::<u16>(), any::<u8>()).prop_map(|(p, b)| Mutation::BitFlip(p, b)),
        2 => any::<u16>().prop_map(Mutation::Truncate),
        1 => any::<u8>().prop_map(Mutation::Extend),
        1 => Just(Mutation::Empty),
        1 => Just(Mutation::NullPtr),
    ]
}

fn inst_kind() -> impl Strategy<Value = InstKind> {
    prop_oneof![
        12 => Just(InstKind::Valid),
        1 => Just(InstKind::NullResource),
        1 => Just(InstKind::NullEnvironment),
        1 => Just(InstKind::NullFunctions),
        1 => Just(InstKind::NullLogger),
        1 => Just(InstKind::ModelExchange),
        1 => select(&[2, -1, 7, i32::MIN][..]).prop_map(InstKind::BadType),
        1 => Just(InstKind::WrongGuid),
        1 => Just(InstKind::OtherGuid),
        1 => Just(InstKind::NullGuid),
        1 => Just(InstKind::EmptyName),
        1 => Just(InstKind::NullName),
    ]
}

fn derivative_order() -> impl Strategy<Value = i32> {
    prop_oneof![3 => 1..=3i32, 1 => -1..=5i32]
}

/// Any single call, arguments valid or not.
pub fn any_call() -> BoxedStrategy<Call> {
    let status_call = |f: fn(Lib, Target, i32, bool) -> Call| {
        (
            lib(),
            target(),
            select(STATUS_KINDS),
            prop::bool::weighted(0.1),
        )
            .prop_map(move |(l, t, k, n)| f(l, t, k, n))
    };
    prop_oneof![
        1 => lib().prop_map(|lib| Call::GetTypesPlatform { lib }),
        1 => lib().prop_map(|lib| Call::GetVersion { lib }),
        4 => (lib(), inst_kind(), any::<bool>(), any::<bool>()).prop_map(
            |(lib, kind, logging_on, visible)| Call::Instantiate { lib, kind, logging_on, visible }
        ),
        2 => (lib(), target()).prop_map(|(lib, t)| Call::FreeInstance { lib, t }),
        3 => (lib(), target(), any::<bool>(), cats())
            .prop_map(|(lib, t, on, cats)| Call::SetDebugLogging { lib, t, on, cats }),
        3 => (lib(), target(), prop::option::of(real()), prop_oneof![3 => Just(0.0), 1 => real()], stop())
            .prop_map(|(lib, t, tolerance, start, stop)| Call::SetupExperiment {
                lib, t, tolerance, start, stop
            }),
        3 => (lib(), target()).prop_map(|(lib, t)| Call::EnterInitializationMode { lib, t }),
        3 => (lib(), target()).prop_map(|(lib, t)| Call::ExitInitializationMode { lib, t }),
        2 => (lib(), target()).prop_map(|(lib, t)| Call::Terminate { lib, t }),
        2 => (lib(), target()).prop_map(|(lib, t)| Call::Reset { lib, t }),
        3 => (lib(), target(), vec(var_sel(), 0..4), nulls())
            .prop_map(|(lib, t, vrs, nulls)| Call::GetReal { lib, t, vrs, nulls }),
        2 => (lib(), target(), vec(var_sel(), 0..4), nulls())
            .prop_map(|(lib, t, vrs, nulls)| Call::GetInteger { lib, t, vrs, nulls }),
        2 => (lib(), target(), vec(var_sel(), 0..4), nulls())
            .prop_map(|(lib, t, vrs, nulls)| Call::GetBoolean { lib, t, vrs, nulls }),
        1 => (lib(), target(), vec(var_sel(), 0..3), nulls())
            .prop_map(|(lib, t, vrs, nulls)| Call::GetString { lib, t, vrs, nulls }),
        6 => (lib(), target(), vec((var_sel(), real_v()), 0..4), nulls())
            .prop_map(|(lib, t, items, nulls)| Call::SetReal { lib, t, items, nulls }),
        3 => (lib(), target(), vec((var_sel(), select(INTEGERS)), 0..3), nulls())
            .prop_map(|(lib, t, items, nulls)| Call::SetInteger { lib, t, items, nulls }),
        1 => (lib(), target(), vec((var_sel(), select(BOOLEANS)), 0..3), nulls())
            .prop_map(|(lib, t, items, nulls)| Call::SetBoolean { lib, t, items, nulls }),
        1 => (lib(), target(), vec(var_sel(), 0..3), nulls())
            .prop_map(|(lib, t, vrs, nulls)| Call::SetString { lib, t, vrs, nulls }),
        3 => (lib(), target(), slot()).prop_map(|(lib, t, slot)| Call::GetFMUstate { lib, t, slot }),
        3 => (lib(), target(), state_sel())
            .prop_map(|(lib, t, state)| Call::SetFMUstate { lib, t, state }),
        2 => (lib(), target(), prop_oneof![3 => state_sel().prop_map(Slot::Holding), 1 => slot()])
            .prop_map(|(lib, t, slot)| Call::FreeFMUstate { lib, t, slot }),
        1 => (lib(), target(), state_sel(), prop::bool::weighted(0.15)).prop_map(
            |(lib, t, state, null_size)| Call::SerializedFMUstateSize { lib, t, state, null_size }
        ),
        3 => (lib(), target(), state_sel(), buf())
            .prop_map(|(lib, t, state, buf)| Call::SerializeFMUstate { lib, t, state, buf }),
        3 => (lib(), target(), blob_sel(), mutation(), slot()).prop_map(
            |(lib, t, blob, mutation, slot)| Call::DeSerializeFMUstate { lib, t, blob, mutation, slot }
        ),
        3 => (lib(), target(), vec(unknown_sel(), 0..3), vec(known_sel(), 0..3), prop::bool::weighted(0.1)).prop_map(
            |(lib, t, unknowns, knowns, nulls)| Call::GetDirectionalDerivative {
                lib, t, unknowns, knowns, nulls
            }
        ),
        4 => (lib(), target(), vec((var_sel(), derivative_order(), real_v()), 0..4), nulls())
            .prop_map(|(lib, t, items, nulls)| Call::SetRealInputDerivatives { lib, t, items, nulls }),
        3 => (lib(), target(), vec((var_sel(), derivative_order()), 0..4), nulls())
            .prop_map(|(lib, t, items, nulls)| Call::GetRealOutputDerivatives { lib, t, items, nulls }),
        8 => (lib(), target(), tc(), step_size(), any::<bool>()).prop_map(
            |(lib, t, tc, h, no_set_prior)| Call::DoStep { lib, t, tc, h, no_set_prior }
        ),
        1 => (lib(), target()).prop_map(|(lib, t)| Call::CancelStep { lib, t }),
        1 => status_call(|lib, t, kind, null_value| Call::GetStatus { lib, t, kind, null_value }),
        1 => status_call(|lib, t, kind, null_value| Call::GetRealStatus { lib, t, kind, null_value }),
        1 => status_call(|lib, t, kind, null_value| Call::GetIntegerStatus { lib, t, kind, null_value }),
        1 => status_call(|lib, t, kind, null_value| Call::GetBooleanStatus { lib, t, kind, null_value }),
        1 => status_call(|lib, t, kind, null_value| Call::GetStringStatus { lib, t, kind, null_value }),
    ]
    .boxed()
}

/// A parameter or input set with plausible values (start value scaled), for the init chunk.
fn setting(lib: Lib) -> impl Strategy<Value = Call> {
    let t = Target::Last;
    prop_oneof![
        3 => (vec((prop_oneof![3 => any::<u8>().prop_map(VarSel::Param), 1 => any::<u8>().prop_map(VarSel::Input)], real_v()), 1..3))
            .prop_map(move |items| Call::SetReal { lib, t, items, nulls: Nulls::None }),
        2 => (any::<u8>(), select(&[1, 0, 1, 2, -1, 100][..]))
            .prop_map(move |(k, v)| Call::SetInteger { lib, t, items: vec![(VarSel::Param(k), v)], nulls: Nulls::None }),
    ]
}

/// Instantiate + setup + enter + a few settings + exit: the happy path to StepComplete.
fn init_chunk(lib: Lib) -> impl Strategy<Value = Vec<Call>> {
    let t = Target::Last;
    (
        any::<bool>(),
        select(&[0.0, 0.0, 1.0, 100.0][..]),
        prop_oneof![
            2 => Just(Stop::Undefined(0.0)),
            1 => select(&[10.0, 1.0, 0.01][..]).prop_map(Stop::Rel)
        ],
        vec(setting(lib), 0..3),
    )
        .prop_map(move |(logging_on, start, stop, settings)| {
            let mut v = vec![
                Call::Instantiate {
                    lib,
                    kind: InstKind::Valid,
                    logging_on,
                    visible: false,
                },
                Call::SetupExperiment {
                    lib,
                    t,
                    tolerance: None,
                    start,
                    stop,
                },
                Call::EnterInitializationMode { lib, t },
            ];
            v.extend(settings);
            v.push(Call::ExitInitializationMode { lib, t });
            v
        })
}

/// A run of steps on the last instance, with input values and derivatives in between.
fn steps_chunk() -> impl Strategy<Value = Vec<Call>> {
    let lib = Lib::Primary;
    let t = Target::Last;
    let call = prop_oneof![
        6 => select(&[1e-3, 1e-3, 0.05, 0.01][..]).prop_map(move |h| Call::DoStep {
            lib, t, tc: Tc::Current, h, no_set_prior: false
        }),
        1 => (any::<u8>(), real_v()).prop_map(move |(k, v)| Call::SetReal {
            lib, t, items: vec![(VarSel::Input(k), v)], nulls: Nulls::None
        }),
        1 => (any::<u8>(), 1..=3i32, real_v()).prop_map(move |(k, o, v)| Call::SetRealInputDerivatives {
            lib, t, items: vec![(VarSel::Input(k), o, v)], nulls: Nulls::None
        }),
        1 => any::<u8>().prop_map(move |k| Call::GetReal {
            lib, t, vrs: vec![VarSel::Output(k)], nulls: Nulls::None
        }),
    ];
    vec(call, 1..12)
}

/// Save, serialize, (damage,) deserialize, restore.
fn state_chunk() -> impl Strategy<Value = Vec<Call>> {
    let lib = Lib::Primary;
    let t = Target::Last;
    (mutation(), prop::bool::weighted(0.7)).prop_map(move |(mutation, restore)| {
        let mut v = vec![
            Call::GetFMUstate {
                lib,
                t,
                slot: Slot::Holding(StateSel::Null),
            },
            Call::SerializeFMUstate {
                lib,
                t,
                state: StateSel::Latest,
                buf: Buf::Exact,
            },
            Call::DeSerializeFMUstate {
                lib,
                t,
                blob: BlobSel::Latest,
                mutation,
                slot: Slot::Holding(StateSel::Null),
            },
        ];
        if restore {
            v.push(Call::SetFMUstate {
                lib,
                t,
                state: StateSel::Latest,
            });
        }
        v
    })
}

/// FrictionWedge set up to lose contact (Table 1 at 15 mm / 10 Hz) with contact_loss_action = 1,
/// then stepped until fmi2DoStep returns fmi2Discard: reaches StepFailed. The names do not
/// exist in the other models (their calls are then refused, which is fine too).
fn contact_loss_chunk() -> impl Strategy<Value = Vec<Call>> {
    let lib = Lib::Primary;
    let t = Target::Last;
    (any::<bool>(), 4..12usize).prop_map(move |(logging_on, steps)| {
        let mut v = vec![
            Call::Instantiate {
                lib,
                kind: InstKind::Valid,
                logging_on,
                visible: false,
            },
            Call::EnterInitializationMode { lib, t },
            Call::SetInteger {
                lib,
                t,
                items: vec![(VarSel::Named("contact_loss_action"), 1)],
                nulls: Nulls::None,
            },
            Call::SetReal {
                lib,
                t,
                items: vec![(VarSel::Named("excitation_frequency"), RealV::Lit(10.0))],
                nulls: Nulls::None,
            },
            Call::ExitInitializationMode { lib, t },
        ];
        v.extend((0..steps).map(|_| Call::DoStep {
            lib,
            t,
            tc: Tc::Current,
            h: 0.025,
            no_set_prior: false,
        }));
        v
    })
}

/// A sequence: most often an initialized instance first (Co-Simulation or, a quarter of the
/// time, Model Exchange in continuous-time mode), then chunks of calls, flattened.
pub fn sequence(max_chunks: usize) -> impl Strategy<Value = Vec<Call>> {
    let chunk = prop_oneof![
        10 => any_call().prop_map(|c| vec![c]),
        2 => init_chunk(Lib::Primary).boxed(),
        1 => init_chunk(Lib::Other).boxed(),
        4 => steps_chunk().boxed(),
        2 => state_chunk().boxed(),
        1 => contact_loss_chunk().boxed(),
        3 => any_me_call().prop_map(|c| vec![c]).boxed(),
        2 => (me_init_chunk(), me_steps_chunk())
            .prop_map(|(mut a, b)| {
                a.extend(b);
                a
            })
            .boxed(),
        4 => me_steps_chunk().boxed(),
    ];
    let first = prop_oneof![
        3 => init_chunk(Lib::Primary).boxed(),
        1 => me_init_chunk().boxed(),
    ];
    (
        prop::option::weighted(0.8, first),
        vec(chunk, 1..=max_chunks),
    )
        .prop_map(|(first, chunks)| {
            let mut v = first.unwrap_or_default();
            v.extend(chunks.into_iter().flatten());
            v
        })
}
