//! fmi3DoStep, fmi3GetOutputDerivatives, directional and adjoint derivatives, variable
//! dependencies.

use super::*;
use crate::instance::StepOutcome;

pub unsafe fn fmi3DoStep<M: Fmi3Model>(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3DoStep";
    unsafe {
        with::<M>(instance, F, |i| {
            let outputs = [
                eventHandlingNeeded.is_null(),
                terminateSimulation.is_null(),
                earlyReturn.is_null(),
                lastSuccessfulTime.is_null(),
            ];
            if outputs.iter().any(|&null| null) {
                return i.error(
                    F,
                    "eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime is NULL",
                );
            }
            let mut outcome = StepOutcome {
                terminate: false,
                last_successful_time: currentCommunicationPoint,
            };
            let status = i.do_step(
                currentCommunicationPoint,
                communicationStepSize,
                &mut outcome,
            );
            if matches!(status, Status::Ok | Status::Warning | Status::Discard) {
                *eventHandlingNeeded = false;
                *earlyReturn = false;
                *terminateSimulation = outcome.terminate;
                *lastSuccessfulTime = outcome.last_successful_time;
            }
            status
        })
    }
}

pub unsafe fn fmi3GetOutputDerivatives<M: Fmi3Model>(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    orders: *const fmi3Int32,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetOutputDerivatives";
    unsafe {
        with::<M>(instance, F, |i| {
            if nValues != nValueReferences {
                return i.error(
                    F,
                    "nValues is not nValueReferences (no variable is an array)",
                );
            }
            let arrays = (
                slice(valueReferences, nValueReferences),
                slice(orders, nValueReferences),
                slice_mut(values, nValues),
            );
            match arrays {
                (Some(v), Some(o), Some(x)) => i.output_derivatives(v, o, x),
                _ => i.error(F, "valueReferences, orders or values is NULL"),
            }
        })
    }
}

/// The arrays of a directional or adjoint derivative: `seed` of `n_seed`, `sensitivity` of
/// `n_sensitivity` elements, which must be the numbers of knowns and unknowns (directional)
/// or of unknowns and knowns (adjoint).
#[allow(clippy::too_many_arguments)]
unsafe fn derivative<M: Fmi3Model>(
    instance: fmi3Instance,
    function: &str,
    (unknowns, n_unknowns): (*const fmi3ValueReference, usize),
    (knowns, n_knowns): (*const fmi3ValueReference, usize),
    (seed, n_seed): (*const fmi3Float64, usize),
    (sensitivity, n_sensitivity): (*mut fmi3Float64, usize),
    adjoint: bool,
    body: impl FnOnce(&Instance<M>, (&[u32], &[u32]), &[f64], &mut [f64]) -> Status,
) -> fmi3Status {
    unsafe {
        with::<M>(instance, function, |i| {
            let (want_seed, want_out) = if adjoint {
                (n_unknowns, n_knowns)
            } else {
                (n_knowns, n_unknowns)
            };
            if n_seed != want_seed || n_sensitivity != want_out {
                return i.error(
                    function,
                    &format!("nSeed = {n_seed} and nSensitivity = {n_sensitivity} must be {want_seed} and {want_out} (no variable is an array)"),
                );
            }
            let arrays = (
                slice(unknowns, n_unknowns),
                slice(knowns, n_knowns),
                slice(seed, n_seed),
                slice_mut(sensitivity, n_sensitivity),
            );
            let (Some(u), Some(k), Some(s), Some(out)) = arrays else {
                return i.error(function, "an array is NULL");
            };
            body(i, (u, k), s, out)
        })
    }
}

pub unsafe fn fmi3GetDirectionalDerivative<M: Fmi3Model>(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    unsafe {
        derivative::<M>(
            instance,
            "fmi3GetDirectionalDerivative",
            (unknowns, nUnknowns),
            (knowns, nKnowns),
            (seed, nSeed),
            (sensitivity, nSensitivity),
            false,
            |i, vrs, s, out| i.directional(vrs, s, out),
        )
    }
}

pub unsafe fn fmi3GetAdjointDerivative<M: Fmi3Model>(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    unsafe {
        derivative::<M>(
            instance,
            "fmi3GetAdjointDerivative",
            (unknowns, nUnknowns),
            (knowns, nKnowns),
            (seed, nSeed),
            (sensitivity, nSensitivity),
            true,
            |i, vrs, s, out| i.adjoint(vrs, s, out),
        )
    }
}
