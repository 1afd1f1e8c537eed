//! fmi2GetDirectionalDerivative: dv_unknown = J dv_known from the model's exact partial
//! derivatives (`Model::partial_derivative`), with the unknowns and knowns FMI 2.0 allows: the
//! Real outputs, and in Model Exchange the state derivatives; the Real inputs, and in Model
//! Exchange the continuous states.

use super::*;

impl<M: Fmi2Model> Instance<M> {
    /// fmi2GetDirectionalDerivative; a refused call writes nothing.
    pub fn directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Status {
        const F: &str = "fmi2GetDirectionalDerivative";
        if let Err(s) = self.check(F, allowed::GET) {
            return s;
        }
        if !M::info().provides_directional_derivative {
            return self.error(F, "not provided (providesDirectionalDerivative=\"false\")");
        }
        if let Some(k) = seed.iter().position(|v| !v.is_finite()) {
            return self.error(F, &format!("dvKnown[{k}] = {} is not finite", seed[k]));
        }
        let me = self.interface == Interface::ModelExchange;
        let is_state = |vr: u32| M::info().derivatives().any(|d| d.derivative_of == Some(vr));
        for &vr in unknowns {
            let v = match self.variable(F, vr, BaseType::Float64) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if !(v.causality == Causality::Output || me && v.derivative_of.is_some()) {
                return self.error(
                    F,
                    &format!(
                        "{} is not an unknown here (Real outputs{})",
                        v.name,
                        if me { " and state derivatives" } else { "" }
                    ),
                );
            }
        }
        for &vr in knowns {
            let v = match self.variable(F, vr, BaseType::Float64) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if !(v.causality == Causality::Input || me && is_state(vr)) {
                return self.error(
                    F,
                    &format!(
                        "{} is not a known here (Real inputs{})",
                        v.name,
                        if me { " and continuous states" } else { "" }
                    ),
                );
            }
        }
        let mut result = vec![0.0; unknowns.len()];
        for (slot, &u) in result.iter_mut().zip(unknowns) {
            for (&k, &dv) in knowns.iter().zip(seed) {
                match self.model.partial_derivative(u, k) {
                    Ok(p) => *slot += p * dv,
                    Err(e) => return self.error(F, &e),
                }
            }
            if !slot.is_finite() {
                return self.error(F, &format!("the derivative of vr {u} would be {slot}"));
            }
        }
        out.copy_from_slice(&result);
        Status::Ok
    }
}
