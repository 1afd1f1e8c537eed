//! The FMI 2.0 Co-Simulation front end: a generic slave (instance state machine, value-reference
//! checks, logging through the host's callback, FMU state, the C API) driving any
//! [`fmi_core::CoSimulation`] model. It knows nothing of the models it drives: a model crate
//! declares its variables with `fmi_core::variables!`, implements the contract of `fmi_core`
//! and invokes [`export_fmi2!`] once in its cdylib to get the 34 `extern "C"` functions of FMI
//! 2.0 Co-Simulation.

pub mod docs;
#[doc(hidden)]
pub mod exports;
mod instance;
mod logging;
mod machine;
pub mod model_description;

#[doc(hidden)]
pub use fmi_sys;

#[doc(hidden)]
pub use fmi2_link;

/// Exports the 34 functions of the FMI 2.0 Co-Simulation C API for the model type `$model`
/// (an [`fmi_core::CoSimulation`]). Invoke it exactly once per cdylib: the symbols are `#[no_mangle]`.
/// Every function runs inside `catch_unwind` and checks its instance pointer against the
/// live instances of the library. The functions and their signatures are those of
/// `fmi2_link::fmi2_functions!`, each calling the generic function of the same name in
/// [`exports`].
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        #[doc(hidden)]
        type __Fmi2Model = $model;

        #[doc(hidden)]
        #[allow(non_snake_case)]
        mod __fmi2_exports {
            use ::std::ffi::c_char;
            use $crate::fmi_sys::fmi2::*;

            $crate::fmi2_link::fmi2_functions!($crate::__fmi2_export_functions);
        }
    };
}

/// The `#[no_mangle]` wrappers of [`export_fmi2!`], one per signature.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_export_functions {
    ($(fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)?;)*) => {
        $(
            #[no_mangle]
            pub unsafe extern "C" fn $name($($arg: $ty),*) $(-> $ret)? {
                unsafe { $crate::exports::$name::<super::__Fmi2Model>($($arg),*) }
            }
        )*
    };
}
