//! The FMI 3.0 front end, Co-Simulation and Model Exchange: a generic instance (state machine, value-reference
//! checks, logging through the host's `logMessage`, FMU state, the C API) driving any
//! [`Fmi3Model`] of the `fmi_core` contract. It knows nothing of the models it drives: a model
//! crate invokes [`export_fmi3!`] once in its cdylib to get the 75 `extern "C"` functions of
//! FMI 3.0 (the Model Exchange ones refuse a model that declares no Model Exchange interface).
//! What it does not provide yet (Co-Simulation's event mode and early return, intermediate
//! update, Scheduled Execution, clocks, configuration mode) is refused with a message.

pub mod abi;
#[doc(hidden)]
pub mod exports;
mod functions;
mod instance;
mod logging;
mod machine;
pub mod model_description;

pub use functions::FMI3_FUNCTIONS;

/// What the FMI 3.0 front end drives: a model of both interfaces of the contract (a model
/// without Model Exchange implements `ModelExchange` with its defaults and declares
/// `model_exchange: None`).
pub trait Fmi3Model: fmi_core::CoSimulation + fmi_core::ModelExchange {}

impl<M: fmi_core::CoSimulation + fmi_core::ModelExchange> Fmi3Model for M {}

/// Exports the 75 functions of the FMI 3.0 C API for the model type `$model` (an
/// [`Fmi3Model`]). Invoke it exactly once per cdylib: the symbols are `#[no_mangle]`. Every
/// function runs inside `catch_unwind` and checks its instance pointer against the live
/// instances of the library; each calls the generic function of the same name in [`exports`].
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        #[doc(hidden)]
        type __Fmi3Model = $model;

        #[doc(hidden)]
        #[allow(non_snake_case)]
        mod __fmi3_exports {
            use ::std::ffi::c_char;
            use $crate::abi::*;

            $crate::fmi3_functions!($crate::__fmi3_export_functions);
        }
    };
}

/// The `#[no_mangle]` wrappers of [`export_fmi3!`], one per signature.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_export_functions {
    ($(fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)?;)*) => {
        $(
            #[no_mangle]
            #[allow(clippy::too_many_arguments)]
            pub unsafe extern "C" fn $name($($arg: $ty),*) $(-> $ret)? {
                unsafe { $crate::exports::$name::<super::__Fmi3Model>($($arg),*) }
            }
        )*
    };
}
