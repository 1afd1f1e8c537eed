//! The random call-sequence fuzzer over the C ABI of the built FMUs (driven by
//! tests/fuzz_fmi.rs): the FFI host, the call vocabulary and its strategies, the host's model
//! of the FMI 2.0 state machine (Co-Simulation and Model Exchange), the executor with the property checks, and a
//! hang watchdog.

pub mod calls;
pub mod exec;
pub mod ffi;
pub mod model;
pub mod watchdog;
