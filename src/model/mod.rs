//! Physics of the friction-wedge suspension: parameters, the constrained force balance per
//! sliding direction, contact forces, harmonic balance. Knows nothing of FMI or time stepping.

mod contact;
mod error;
mod forces;
mod harmonic_balance;
pub mod limits;
mod parameters;

pub use contact::{ClosedForm, Coefficients, FrictionPattern, ModeCoefficients, SlidingDirection};
pub use error::ModelError;
pub use forces::{ContactForces, Loading, StaticLine, WedgeAngles};
pub use harmonic_balance::{isolation_rate_db, HarmonicBalance};
pub use parameters::{Parameters, MIN_ABS_TAN_SIDE_FRAME_ANGLE};
