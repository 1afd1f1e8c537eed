//! Int32 variables that select a variant of a Rust enumeration: the code of each variant is
//! written once ([`integer_codes!`](crate::integer_codes!)), and the variable's range,
//! description and the message refusing another code all follow from that table.

use std::fmt;
use std::marker::PhantomData;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The code table of an enumeration, for the variable that selects it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Codes {
    /// The enumeration's name (FMI 3.0 `EnumerationType`).
    pub name: &'static str,
    /// Each code with its variant's name and meaning (FMI 3.0 `Item`s), in the order of the
    /// table.
    pub items: &'static [(i32, &'static str, &'static str)],
    /// Each code with a short label (`0 (exact)` in messages), in the order of the table; the
    /// first is the start value.
    pub labels: &'static [(i32, &'static str)],
    /// The variable's description: `0: …; 1: …`.
    pub description: &'static str,
}

impl Codes {
    /// The first code of the table (the variable's start value).
    pub const fn start(&self) -> i32 {
        self.labels[0].0
    }

    /// The smallest and largest code.
    pub const fn range(&self) -> (f64, f64) {
        let (mut lo, mut hi) = (self.labels[0].0, self.labels[0].0);
        let mut i = 1;
        while i < self.labels.len() {
            let c = self.labels[i].0;
            if c < lo {
                lo = c;
            }
            if c > hi {
                hi = c;
            }
            i += 1;
        }
        (lo as f64, hi as f64)
    }

    /// The valid codes in words: `0 (a), 1 (b) or 2 (c)`.
    pub fn valid(&self) -> String {
        let items: Vec<String> = self
            .labels
            .iter()
            .map(|(code, label)| format!("{code} ({label})"))
            .collect();
        match items.split_last() {
            Some((last, [])) => last.clone(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => String::new(),
        }
    }
}

/// An enumeration selected by the code of an Int32 variable (implemented by
/// [`integer_codes!`](crate::integer_codes!)).
pub trait IntegerEnum: Copy + Sized {
    /// The code table.
    const CODES: Codes;
    /// The variant with `code`, if any.
    fn from_code(code: i32) -> Option<Self>;
    /// The code of this variant.
    fn code(self) -> i32;
}

/// The code of an Int32 variable as the host set it, typed by the enumeration it selects. A
/// parameter may hold an invalid code until the model initializes, which then refuses it with
/// [`Code::decode`]; it is serialized as the bare `i32`.
pub struct Code<E> {
    raw: i32,
    selects: PhantomData<E>,
}

impl<E: IntegerEnum> Code<E> {
    /// The code of `variant`.
    pub fn of(variant: E) -> Self {
        Self::from_raw(variant.code())
    }

    /// The variant, if the code is valid.
    pub fn get(self) -> Option<E> {
        E::from_code(self.raw)
    }

    /// The variant, or the message refusing the code of the variable `name`.
    pub fn decode(self, name: &str) -> Result<E, String> {
        self.get().ok_or_else(|| {
            format!(
                "{name} = {} is invalid: valid is {}",
                self.raw,
                E::CODES.valid()
            )
        })
    }
}

impl<E> Code<E> {
    /// Any code, valid or not.
    pub const fn from_raw(raw: i32) -> Self {
        Self {
            raw,
            selects: PhantomData,
        }
    }

    /// The code as set.
    pub const fn raw(self) -> i32 {
        self.raw
    }
}

impl<E> Clone for Code<E> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<E> Copy for Code<E> {}

impl<E> PartialEq for Code<E> {
    fn eq(&self, other: &Self) -> bool {
        self.raw == other.raw
    }
}

impl<E> fmt::Debug for Code<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.raw.fmt(f)
    }
}

impl<E> Serialize for Code<E> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.raw.serialize(s)
    }
}

impl<'de, E> Deserialize<'de> for Code<E> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        i32::deserialize(d).map(Self::from_raw)
    }
}

/// The code table of an enumeration defined elsewhere: each variant with its code, a short
/// label (for the message refusing another code) and its meaning (for the variable's
/// description `code: meaning; …`). The first variant is the start value.
///
/// ```text
/// fmi_core::integer_codes! {
///     impl Method {
///         0 => Exact("exact"): "exact piecewise closed form",
///         1 => PaperRk4("paper RK4"): "the paper's fixed-step RK4",
///     }
/// }
/// ```
#[macro_export]
macro_rules! integer_codes {
    (impl $enum:ident {
        $c0:literal => $v0:ident ($l0:literal): $d0:literal
        $(, $c:literal => $v:ident ($l:literal): $d:literal)* $(,)?
    }) => {
        impl $crate::variables::IntegerEnum for $enum {
            const CODES: $crate::variables::Codes = $crate::variables::Codes {
                name: stringify!($enum),
                items: &[
                    ($c0, stringify!($v0), $d0) $(, ($c, stringify!($v), $d))*
                ],
                labels: &[($c0, $l0) $(, ($c, $l))*],
                description: concat!($c0, ": ", $d0 $(, "; ", $c, ": ", $d)*),
            };

            fn from_code(code: i32) -> Option<Self> {
                match code {
                    $c0 => Some(Self::$v0),
                    $($c => Some(Self::$v),)*
                    _ => None,
                }
            }

            fn code(self) -> i32 {
                match self {
                    Self::$v0 => $c0,
                    $(Self::$v => $c,)*
                }
            }
        }
    };
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[derive(Debug, Clone, Copy, PartialEq)]
    enum Three {
        A,
        B,
        C,
    }

    crate::integer_codes! {
        impl Three {
            0 => A("a"): "the first",
            1 => B("b"): "the second",
            2 => C("c, really"): "the third",
        }
    }

    #[test]
    fn codes_map_both_ways_and_refuse_others_with_the_valid_ones() {
        for v in [Three::A, Three::B, Three::C] {
            assert_eq!(Three::from_code(v.code()), Some(v));
            assert_eq!(Code::of(v).get(), Some(v));
        }
        assert_eq!(
            Three::CODES.description,
            "0: the first; 1: the second; 2: the third"
        );
        assert_eq!(Three::CODES.range(), (0.0, 2.0));
        assert_eq!(Three::CODES.name, "Three");
        assert_eq!(Three::CODES.items[2], (2, "C", "the third"));
        assert_eq!(Three::CODES.start(), 0);
        let e = Code::<Three>::from_raw(7).decode("choice").unwrap_err();
        assert_eq!(
            e,
            "choice = 7 is invalid: valid is 0 (a), 1 (b) or 2 (c, really)"
        );
        let bytes = postcard::to_stdvec(&Code::<Three>::from_raw(-3)).unwrap();
        assert_eq!(bytes, postcard::to_stdvec(&-3i32).unwrap());
        let back: Code<Three> = postcard::from_bytes(&bytes).unwrap();
        assert_eq!(back.raw(), -3);
    }
}
