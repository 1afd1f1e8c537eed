//! The built FMU through the `fmi` crate host (tests/common/fmi_host.rs): the FMU state (get/set,
//! serialize/deserialize into a separately loaded copy, damaged blobs refused) and fmi2Reset.

use fmi::fmi2::instance::Common;
use fmi::traits::{FmiImport, FmiStatus};

use crate::host::{assert_same_runs, is_error, ok, Host, STEPS};

#[test]
fn fmu_state_get_set_and_serialize_into_another_load() {
    let host = Host::load();
    let caps = host
        .import
        .model_description()
        .co_simulation
        .as_ref()
        .unwrap();
    assert_eq!(
        (caps.can_get_and_set_fmu_state, caps.can_serialize_fmu_state),
        (Some(true), Some(true))
    );
    let mut a = host.initialized("a");
    let half = STEPS / 4; // 0.5 s
    let full = STEPS / 2; // 1.0 s
    host.run(&mut a, 0, half);
    let at_half = host.outs(&mut a);
    let saved = a.get_fmu_state().expect("fmi2GetFMUstate");
    let first = host.run(&mut a, half, full);

    // Restore, check the outputs are those of 0.5 s, run again.
    ok(a.set_fmu_state(&saved).ok(), "fmi2SetFMUstate");
    assert_eq!(
        host.outs(&mut a),
        at_half,
        "outputs right after fmi2SetFMUstate"
    );
    let again = host.run(&mut a, half, full);
    assert_same_runs(&first, &again, "0.5 s -> 1 s after fmi2SetFMUstate");

    // Restoring twice from the same state works too (the state is not consumed).
    ok(
        a.set_fmu_state(&saved).ok(),
        "fmi2SetFMUstate (second time)",
    );
    let third = host.run(&mut a, half, half + 50);
    assert_same_runs(&first[..50], &third, "second restore");

    // Serialize, and deserialize into an instance of a separately loaded copy.
    let bytes = a
        .serialize_fmu_state(&saved)
        .expect("fmi2SerializeFMUstate");
    assert!(!bytes.is_empty());
    let other = Host::load();
    assert_ne!(
        other.import.archive_path(),
        host.import.archive_path(),
        "the second load must unpack (and dlopen) its own copy"
    );
    let mut b = other.instantiate("b");
    let state_b = b
        .deserialize_fmu_state(&bytes)
        .expect("fmi2DeSerializeFMUstate");
    ok(b.set_fmu_state(&state_b).ok(), "fmi2SetFMUstate on b");
    assert_eq!(other.outs(&mut b), at_half, "b's outputs after restore");
    let from_b = other.run(&mut b, half, full);
    assert_same_runs(&first, &from_b, "deserialized into a second load");

    // The round trip is stable: b serializes the state it was given to the same bytes.
    assert_eq!(
        b.serialize_fmu_state(&state_b).expect("serialize on b"),
        bytes,
        "serialize(deserialize(x)) != x"
    );

    // A corrupted blob is refused, not loaded, and b is unharmed.
    let mut bad = bytes.clone();
    let mid = bad.len() / 2;
    bad[mid] ^= 0x55;
    is_error(b.deserialize_fmu_state(&bad), "deserialize corrupted blob");
    is_error(
        b.deserialize_fmu_state(&bytes[..bytes.len() - 1]),
        "deserialize truncated blob",
    );
    is_error(b.deserialize_fmu_state(&[]), "deserialize empty blob");
    ok(
        b.set_fmu_state(&state_b).ok(),
        "fmi2SetFMUstate after refusals",
    );
    assert_eq!(other.outs(&mut b), at_half);
}

/// fmi2Reset brings an instance back to a fresh one: the same run again.
#[test]
fn reset_gives_the_same_run_again() {
    let host = Host::load();
    let mut inst = host.initialized("reset");
    let first = host.run(&mut inst, 0, 300);
    ok(Common::terminate(&mut inst), "fmi2Terminate");
    ok(Common::reset(&mut inst), "fmi2Reset");
    Host::initialize(&mut inst);
    let second = host.run(&mut inst, 0, 300);
    assert_same_runs(&first, &second, "after fmi2Reset");
}
