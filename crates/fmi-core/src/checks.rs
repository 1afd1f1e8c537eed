//! Argument checks and model-state encoding shared by the model adapters, so every FMU words
//! its refusals the same way.

use serde::{de::DeserializeOwned, Serialize};

/// `v` if finite, else an error saying the instance is unchanged.
pub fn finite_input(v: f64) -> Result<f64, String> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!(
            "input value {v} is not finite; the instance is unchanged"
        ))
    }
}

/// `v` if finite and |v| ≤ `bound`, else an error giving the valid range (the bound keeps the
/// model's arithmetic far from overflow and its work per step bounded).
pub fn bounded_input(v: f64, bound: f64, unit: &str) -> Result<f64, String> {
    let v = finite_input(v)?;
    if v.abs() > bound {
        return Err(format!(
            "input value {v:e} is out of range: valid is |value| ≤ {bound:e}{sep}{unit}; the \
             instance is unchanged",
            sep = if unit.is_empty() { "" } else { " " }
        ));
    }
    Ok(v)
}

/// [`input_derivative`] with |v| ≤ `bound`, the bound of the `order`-th derivative.
pub fn bounded_input_derivative(
    order: i32,
    max: i32,
    v: f64,
    bound: impl Fn(usize) -> f64,
) -> Result<(usize, f64), String> {
    let (slot, v) = input_derivative(order, max, v)?;
    let b = bound(slot + 1);
    if v.abs() > b {
        return Err(format!(
            "derivative of order {order} = {v:e} is out of range: valid is |value| ≤ {b:e}; the \
             instance is unchanged"
        ));
    }
    Ok((slot, v))
}

/// The slot index (0-based) of an input-derivative `order` within 1..=`max`, and the value if
/// finite.
pub fn input_derivative(order: i32, max: i32, v: f64) -> Result<(usize, f64), String> {
    if !(1..=max).contains(&order) {
        return Err(format!(
            "derivative order {order} is not supported: valid is 1..={max}"
        ));
    }
    if !v.is_finite() {
        return Err(format!(
            "derivative value {v} is not finite; the instance is unchanged"
        ));
    }
    Ok((order as usize - 1, v))
}

/// The length of a Co-Simulation step from `tc` over `h` for a model at time `t` (finite) with
/// the experiment's `stop` time: `(tc + h) - t`, so that the step ends at `tc + h` even where
/// `tc` differs from `t` by rounding. Refused: `h` not finite and > 0, `tc` more than 1e-9
/// relative off `t` (NaN or infinite included), `tc + h` past `stop`.
#[inline]
pub fn step_length(tc: f64, h: f64, t: f64, stop: Option<f64>) -> Result<f64, String> {
    // (Plain comparisons: NaN fails them.)
    if !(h > 0.0 && h < f64::INFINITY) {
        return Err(format!(
            "communicationStepSize = {h} must be finite and > 0"
        ));
    }
    let on_time = (tc - t).abs() <= 1e-9 * t.abs().max(1.0);
    if !on_time {
        return Err(format!(
            "currentCommunicationPoint = {tc} is not the current time {t}"
        ));
    }
    if let Some(stop) = stop {
        if tc + h > stop + 1e-9 * stop.abs().max(1.0) {
            return Err(format!(
                "the step to {} goes past stopTime = {stop}",
                tc + h
            ));
        }
    }
    Ok((tc + h) - t)
}

/// A model's state as bytes: its format `version`, then `value` (postcard). The generic layer
/// wraps this in the checksummed FMU-state blob.
pub fn save_model_state<T: Serialize>(version: u16, value: &T) -> Vec<u8> {
    postcard::to_stdvec(&(version, value)).unwrap_or_default()
}

/// Decodes bytes written by [`save_model_state`] with the same `version`.
pub fn restore_model_state<T: DeserializeOwned>(version: u16, bytes: &[u8]) -> Result<T, String> {
    let (found, value): (u16, T) =
        postcard::from_bytes(bytes).map_err(|e| format!("model state cannot be decoded: {e}"))?;
    if found != version {
        return Err(format!("model state version {found} is not {version}"));
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn model_state_round_trips_and_rejects_other_versions_and_garbage() {
        let value = (1.5f64, Some(7u32), vec![true, false]);
        let bytes = save_model_state(3, &value);
        let back: (f64, Option<u32>, Vec<bool>) = restore_model_state(3, &bytes).unwrap();
        assert_eq!(back, value);
        let other: Result<(f64, Option<u32>, Vec<bool>), _> = restore_model_state(4, &bytes);
        assert!(other.unwrap_err().contains("version 3 is not 4"));
        let cut: Result<(f64, Option<u32>, Vec<bool>), _> =
            restore_model_state(3, &bytes[..bytes.len() - 1]);
        assert!(cut.is_err());
    }

    #[test]
    fn derivative_orders_and_values_are_checked() {
        assert_eq!(input_derivative(2, 3, 0.5).unwrap(), (1, 0.5));
        for order in [0, 4, -1] {
            assert!(input_derivative(order, 3, 0.5).is_err());
        }
        assert!(input_derivative(1, 3, f64::NAN).is_err());
        assert!(finite_input(f64::INFINITY).is_err());
        assert_eq!(finite_input(-2.0).unwrap(), -2.0);
    }

    #[test]
    fn bounded_values_are_refused_with_the_range() {
        assert_eq!(bounded_input(-1e3, 1e3, "m").unwrap(), -1e3);
        let e = bounded_input(-1.5e3, 1e3, "m").unwrap_err();
        assert!(e.contains("|value| ≤ 1e3 m"), "{e}");
        assert!(bounded_input(f64::NAN, 1e3, "m").is_err());
        let bound = |k: usize| 10f64.powi(k as i32);
        assert_eq!(
            bounded_input_derivative(2, 3, 100.0, bound).unwrap(),
            (1, 100.0)
        );
        let e = bounded_input_derivative(2, 3, 101.0, bound).unwrap_err();
        assert!(e.contains("order 2") && e.contains("1e2"), "{e}");
        assert!(bounded_input_derivative(4, 3, 0.0, bound).is_err());
    }
}
