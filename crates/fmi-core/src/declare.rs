//! One declaration per variable: [`variables!`](crate::variables!) turns a model's table of
//! variables, each with the way it is read and written, into its value references, its
//! [`Variable`](crate::variables::Variable) table and the `match` that dispatches each get
//! and set, so that nothing about a variable is written twice.

use serde::{Deserialize, Serialize};

use crate::codes::Code;
use crate::variables::{Causality, Kind};
use crate::{Interface, Model};

/// A Float64 input: the value the host set and its time derivatives of orders 1–3 for the coming
/// step (FMI 2.0 Co-Simulation's input derivatives).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RealInput {
    /// The value.
    pub value: f64,
    /// The derivatives of orders 1, 2 and 3.
    pub derivatives: [f64; 3],
}

impl RealInput {
    /// Highest derivative order a host may set.
    pub const MAX_DERIVATIVE_ORDER: i32 = 3;
}

/// What the declared Float64 inputs of a model (`input(…)` rows) need of it.
pub trait InputRules {
    /// The bound of an input's derivative of order n is the bound of its value times this
    /// rate to the n [1/s].
    const DERIVATIVE_RATE: f64;

    /// Called after an input or one of its derivatives was set.
    fn input_changed(&mut self) {}
}

/// The derivative rate of `M` ([`InputRules::DERIVATIVE_RATE`]).
#[doc(hidden)]
pub fn derivative_rate<M: InputRules>(_: &M) -> f64 {
    M::DERIVATIVE_RATE
}

/// A field of a model that a variable reads and writes in place (`field(…)` rows).
pub trait Field<T> {
    /// The value.
    fn read(&self) -> T;
    /// Replaces the value.
    fn write(&mut self, value: T);
}

/// A plain value (`f64`, `i32`, `bool`) is its own field.
impl<T: Copy> Field<T> for T {
    #[inline(always)]
    fn read(&self) -> T {
        *self
    }
    #[inline(always)]
    fn write(&mut self, value: T) {
        *self = value;
    }
}

impl<E> Field<i32> for Code<E> {
    #[inline(always)]
    fn read(&self) -> i32 {
        self.raw()
    }
    #[inline(always)]
    fn write(&mut self, value: i32) {
        *self = Code::from_raw(value);
    }
}

/// Checks what the compiler cannot see of a model's declarations: unique names, a
/// description for each, units among the unit definitions, and start values equal to what
/// a new model reports (the model's defaults and the table cannot drift apart).
pub fn check_declarations<M: Model>() -> Result<(), String> {
    let info = M::info();
    let model = M::new(Interface::CoSimulation);
    let mut names: Vec<&str> = info.variables.iter().map(|v| v.name).collect();
    names.sort_unstable();
    if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
        return Err(format!("{} is declared twice", w[0]));
    }
    for v in info.variables {
        let r = v.value_reference;
        if v.description.is_empty() {
            return Err(format!("{} has no description", v.name));
        }
        if let Some(u) = v.unit {
            if !info.units.iter().any(|x| x.name == u) {
                return Err(format!("{}: unit {u} is not defined", v.name));
            }
        }
        let settable = matches!(v.causality, Causality::Parameter | Causality::Input);
        let agrees = match v.kind {
            Kind::Float64(Some(s)) => model.get_float64(r)?.to_bits() == s.to_bits(),
            Kind::Int32(Some(s)) => model.get_int32(r)? == s,
            Kind::Boolean(Some(s)) => model.get_boolean(r)? == s,
            _ if settable => return Err(format!("{} has no start value", v.name)),
            _ => true,
        };
        if !agrees {
            return Err(format!(
                "{}: a new model does not hold the start value {}",
                v.name,
                v.kind.start_text()
            ));
        }
    }
    Ok(())
}

/// Declares the variables of a model, one row each, in the order of their value references:
///
/// ```text
/// name: Type(start) = value_reference, Causality attribute(…)… => access(…);
/// ```
///
/// - `Type` is `Float64`, `Int32` or `Boolean`; `(start)` is required for parameters and
///   inputs. `Causality` is `Parameter`, `CalculatedParameter`, `Input` or `Output`; the
///   variability follows from it (see [`Variable::new`](crate::variables::Variable::new)).
/// - The attributes are the builder methods of [`Variable`](crate::variables::Variable):
///   `about("description")`, `unit("m")`, `display("deg")`, `range(lo, hi)`, `discrete()`,
///   `codes(Enum::CODES)` (an [`IntegerEnum`](crate::variables::IntegerEnum)).
/// - The access says how the model reads and writes it, `m` being the model:
///   - `field(a.b.c)`: the field `m.a.b.c` ([`Field`]), read and written in place;
///   - `get(|m| expr)`: read only, `expr` a `Result` of the value;
///   - `jet(|m, n| expr)`: a Float64 output read only, `expr` the `Result` of its time
///     derivative of order `n` (0: the value);
///   - `input(a.b.c, max)`: a Float64 input held in the [`RealInput`] `m.a.b.c`, |value| ≤ `max`
///     and its derivatives bounded by `max` times [`InputRules::DERIVATIVE_RATE`] to their
///     order; [`InputRules::input_changed`] runs after each set.
///
/// It generates, in the invoking module, `mod vr` (each value reference as a `u32` constant
/// named as the variable), `mod var` (each [`Variable`](crate::variables::Variable), named as
/// itself), `static VARIABLES` (the table, sorted by value reference: the build fails
/// otherwise) and, on the model, `read_float64`, `read_int32`, `read_boolean`, `write_float64`,
/// `write_int32`, `write_boolean`, `write_input_derivative`, `read_float64_derivative`
/// (of `jet` rows) and `each_input` (visits the inputs with their name, unit and bound): a
/// `match` on the value reference per type, with the messages of the layer for value
/// references without such a variable.
#[macro_export]
macro_rules! variables {
    (
        impl $model:ty;
        $(
            $name:ident : $ty:ident $(($start:expr))? = $vr:literal, $causality:ident
                $($key:ident($($value:tt)*))*
                => $access:ident $args:tt;
        )*
    ) => {
        /// The value reference of each variable, named as the variable.
        #[allow(non_upper_case_globals, dead_code, missing_docs)]
        pub mod vr {
            $(pub const $name: u32 = $vr;)*
        }

        /// Each variable, named as itself.
        #[allow(non_upper_case_globals, dead_code, missing_docs)]
        pub mod var {
            #[allow(unused_imports)]
            use super::*;
            $(
                pub const $name: $crate::variables::Variable = $crate::variables::Variable::new(
                    stringify!($name),
                    $vr,
                    $crate::variables::Kind::$ty($crate::__variable_start!($($start)?)),
                    $crate::variables::Causality::$causality,
                )$(.$key($($value)*))*;
            )*
        }

        /// Every variable, sorted by value reference.
        pub static VARIABLES: &[$crate::variables::Variable] = &[$(var::$name),*];

        const _: () = $crate::variables::assert_sorted(&[$($vr),*]);

        $crate::__variables_dispatch! {
            impl $model; [] [] []
            $($ty $name $access $args,)*
        }
    };
}

/// Inside `impl Model for M`: the six get and set methods of [`Model`](crate::Model) as the
/// dispatch that [`variables!`] generated on `M`.
#[macro_export]
macro_rules! variable_methods {
    () => {
        fn get_float64(&self, r: u32) -> ::std::result::Result<f64, String> {
            self.read_float64(r)
        }
        fn get_int32(&self, r: u32) -> ::std::result::Result<i32, String> {
            self.read_int32(r)
        }
        fn get_boolean(&self, r: u32) -> ::std::result::Result<bool, String> {
            self.read_boolean(r)
        }
        fn set_float64(&mut self, r: u32, v: f64) -> ::std::result::Result<(), String> {
            self.write_float64(r, v)
        }
        fn set_int32(&mut self, r: u32, v: i32) -> ::std::result::Result<(), String> {
            self.write_int32(r, v)
        }
        fn set_boolean(&mut self, r: u32, v: bool) -> ::std::result::Result<(), String> {
            self.write_boolean(r, v)
        }
    };
}

/// Inside `impl CoSimulation for M`:
/// [`CoSimulation::set_input_derivative`](crate::CoSimulation::set_input_derivative) as the dispatch that [`variables!`] generated.
#[macro_export]
macro_rules! input_derivative_method {
    () => {
        fn set_input_derivative(
            &mut self,
            r: u32,
            order: i32,
            v: f64,
        ) -> ::std::result::Result<(), String> {
            self.write_input_derivative(r, order, v)
        }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __variable_start {
    () => {
        None
    };
    ($start:expr) => {
        Some($start)
    };
}

/// Sorts the rows by type, then writes the dispatch.
#[doc(hidden)]
#[macro_export]
macro_rules! __variables_dispatch {
    (impl $model:ty; [$($r:tt)*] [$($i:tt)*] [$($b:tt)*]
        Float64 $name:ident $access:ident $args:tt, $($rest:tt)*) => {
        $crate::__variables_dispatch! {
            impl $model; [$($r)* ($name $access $args)] [$($i)*] [$($b)*] $($rest)*
        }
    };
    (impl $model:ty; [$($r:tt)*] [$($i:tt)*] [$($b:tt)*]
        Int32 $name:ident $access:ident $args:tt, $($rest:tt)*) => {
        $crate::__variables_dispatch! {
            impl $model; [$($r)*] [$($i)* ($name $access $args)] [$($b)*] $($rest)*
        }
    };
    (impl $model:ty; [$($r:tt)*] [$($i:tt)*] [$($b:tt)*]
        Boolean $name:ident $access:ident $args:tt, $($rest:tt)*) => {
        $crate::__variables_dispatch! {
            impl $model; [$($r)*] [$($i)*] [$($b)* ($name $access $args)] $($rest)*
        }
    };
    (impl $model:ty;
        [$(($rn:ident $ra:ident $rargs:tt))*]
        [$(($in:ident $ia:ident $iargs:tt))*]
        [$(($bn:ident $ba:ident $bargs:tt))*]
    ) => {
        #[allow(
            dead_code,
            unused_variables,
            unused_mut,
            clippy::match_single_binding,
            clippy::needless_question_mark
        )]
        impl $model {
            /// The value of the Float64 variable `r`.
            #[inline]
            pub(crate) fn read_float64(&self, r: u32) -> ::std::result::Result<f64, String> {
                let model = self;
                match r {
                    $(vr::$rn => $crate::__variable_access!(read model; $ra $rargs),)*
                    _ => Err(::std::format!("no Float64 variable with value reference {r}")),
                }
            }

            /// The value of the Int32 variable `r`.
            #[inline]
            pub(crate) fn read_int32(&self, r: u32) -> ::std::result::Result<i32, String> {
                let model = self;
                match r {
                    $(vr::$in => $crate::__variable_access!(read model; $ia $iargs),)*
                    _ => Err(::std::format!("no Int32 variable with value reference {r}")),
                }
            }

            /// The value of the Boolean variable `r`.
            #[inline]
            pub(crate) fn read_boolean(&self, r: u32) -> ::std::result::Result<bool, String> {
                let model = self;
                match r {
                    $(vr::$bn => $crate::__variable_access!(read model; $ba $bargs),)*
                    _ => Err(::std::format!("no Boolean variable with value reference {r}")),
                }
            }

            /// Sets the Float64 variable `r`.
            #[inline]
            pub(crate) fn write_float64(
                &mut self,
                r: u32,
                v: f64,
            ) -> ::std::result::Result<(), String> {
                let model = self;
                match r {
                    $(vr::$rn => $crate::__variable_access!(write model, r, v, $rn; $ra $rargs),)*
                    _ => Err(::std::format!("value reference {r} cannot be set")),
                }
            }

            /// Sets the Int32 variable `r`.
            #[inline]
            pub(crate) fn write_int32(
                &mut self,
                r: u32,
                v: i32,
            ) -> ::std::result::Result<(), String> {
                let model = self;
                match r {
                    $(vr::$in => $crate::__variable_access!(write model, r, v, $in; $ia $iargs),)*
                    _ => Err(::std::format!("value reference {r} cannot be set")),
                }
            }

            /// Sets the Boolean variable `r`.
            #[inline]
            pub(crate) fn write_boolean(
                &mut self,
                r: u32,
                v: bool,
            ) -> ::std::result::Result<(), String> {
                let model = self;
                match r {
                    $(vr::$bn => $crate::__variable_access!(write model, r, v, $bn; $ba $bargs),)*
                    _ => Err(::std::format!("value reference {r} cannot be set")),
                }
            }

            /// Sets the derivative of order `order` of the Float64 input `r` for the coming step.
            pub(crate) fn write_input_derivative(
                &mut self,
                r: u32,
                order: i32,
                v: f64,
            ) -> ::std::result::Result<(), String> {
                let model = self;
                match r {
                    $(vr::$rn => {
                        $crate::__variable_access!(derivative model, r, order, v; $ra $rargs)
                    })*
                    _ => Err(::std::format!("value reference {r} is not an input")),
                }
            }

            /// The time derivative of order `order` of the Float64 output `r` (`jet` rows).
            pub(crate) fn read_float64_derivative(
                &self,
                r: u32,
                order: usize,
            ) -> ::std::result::Result<f64, String> {
                let model = self;
                match r {
                    $(vr::$rn => $crate::__variable_access!(jet model, r, order; $ra $rargs),)*
                    _ => Err(::std::format!("value reference {r} is not a Float64 output")),
                }
            }

            /// Calls `visit` with the name, unit, value and bound of each Float64 input, in the
            /// order of the table, and stops at its first error.
            pub(crate) fn each_input(
                &self,
                mut visit: impl FnMut(
                    &'static str,
                    &'static str,
                    &$crate::variables::RealInput,
                    f64,
                ) -> ::std::result::Result<(), String>,
            ) -> ::std::result::Result<(), String> {
                let model = self;
                $($crate::__variable_access!(visit model, visit, $rn; $ra $rargs);)*
                Ok(())
            }
        }
    };
}

/// One access of one row: `read`, `write`, `derivative`, `jet`, `visit`.
#[doc(hidden)]
#[macro_export]
macro_rules! __variable_access {
    (read $m:ident; field($($p:ident).+)) => {
        Ok($crate::variables::Field::read(&$m.$($p).+))
    };
    (read $m:ident; get(|$x:ident| $e:expr)) => {{
        let $x = $m;
        $e
    }};
    (read $m:ident; jet(|$x:ident, $n:ident| $e:expr)) => {{
        let ($x, $n) = ($m, 0usize);
        $e
    }};
    (read $m:ident; input($($p:ident).+, $max:expr)) => {
        Ok($m.$($p).+.value)
    };

    (write $m:ident, $r:ident, $v:ident, $name:ident; field($($p:ident).+)) => {{
        $crate::variables::Field::write(&mut $m.$($p).+, $v);
        Ok(())
    }};
    (write $m:ident, $r:ident, $v:ident, $name:ident; input($($p:ident).+, $max:expr)) => {{
        let unit = match var::$name.unit {
            Some(u) => u,
            None => "",
        };
        $m.$($p).+.value = $crate::checks::bounded_input($v, $max, unit)?;
        $crate::variables::InputRules::input_changed($m);
        Ok(())
    }};
    (write $m:ident, $r:ident, $v:ident, $name:ident; $other:ident $args:tt) => {
        Err(::std::format!("value reference {} cannot be set", $r))
    };

    (derivative $m:ident, $r:ident, $o:ident, $v:ident; input($($p:ident).+, $max:expr)) => {{
        let rate = $crate::variables::derivative_rate(&*$m);
        let (slot, v) = $crate::checks::bounded_input_derivative(
            $o,
            $crate::variables::RealInput::MAX_DERIVATIVE_ORDER,
            $v,
            |n| $max * rate.powi(n as i32),
        )?;
        $m.$($p).+.derivatives[slot] = v;
        $crate::variables::InputRules::input_changed($m);
        Ok(())
    }};
    (derivative $m:ident, $r:ident, $o:ident, $v:ident; $other:ident $args:tt) => {
        Err(::std::format!("value reference {} is not an input", $r))
    };

    (jet $m:ident, $r:ident, $o:ident; jet(|$x:ident, $n:ident| $e:expr)) => {{
        let ($x, $n) = ($m, $o);
        $e
    }};
    (jet $m:ident, $r:ident, $o:ident; $other:ident $args:tt) => {
        Err(::std::format!("value reference {} is not a Float64 output", $r))
    };

    (visit $m:ident, $f:ident, $name:ident; input($($p:ident).+, $max:expr)) => {
        let unit = match var::$name.unit {
            Some(u) => u,
            None => "",
        };
        $f(var::$name.name, unit, &$m.$($p).+, $max)?;
    };
    (visit $m:ident, $f:ident, $name:ident; $other:ident $args:tt) => {};
}
