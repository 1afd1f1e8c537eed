//! Friction-wedge suspension of a three-piece freight bogie (Lyu et al., 2021) as an
//! FMI 2.0 Co-Simulation slave.
//!
//! Three layers with one direction of dependency: [`model`] (parameters, constrained force
//! balance, contact forces, harmonic balance) → [`solver`] (modes, certified events, exact
//! integration) → `fmi2` (the C API, instance state machine, variables, logging, FMU state).

pub mod fmi2;
pub mod fmu;
pub mod model;
pub mod solver;
