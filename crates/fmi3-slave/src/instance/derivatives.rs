//! fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative from the model's exact partial
//! derivatives (`Model::partial_derivative`): unknowns are the Float64 outputs (and in Model
//! Exchange the state derivatives), knowns the Float64 inputs (and in Model Exchange the
//! continuous states). A refused call writes nothing.

use fmi_core::variables::Causality;

use super::*;

impl<M: Fmi3Model> Instance<M> {
    /// Checks the call and returns the Jacobian J[i][j] = ∂unknowns[i]/∂knowns[j].
    fn jacobian(&self, function: &str, unknowns: &[u32], knowns: &[u32]) -> Call<Vec<Vec<f64>>> {
        self.check(function, allowed::GET)?;
        if !M::info().provides_directional_derivative {
            return Err(self.error(function, "not provided by this model"));
        }
        let me = self.interface == Interface::ModelExchange;
        let is_state = |vr: u32| M::info().derivatives().any(|d| d.derivative_of == Some(vr));
        for &vr in unknowns {
            let v = self.variable(function, vr, Fmi3Type::Float64)?;
            let ok = v.causality == Causality::Output || me && v.derivative_of.is_some();
            if !ok || std::ptr::eq(v, &TIME) || std::ptr::eq(v, &INDICATOR) {
                return Err(self.not_allowed(function, v.name, "an unknown", me));
            }
        }
        for &vr in knowns {
            let v = self.variable(function, vr, Fmi3Type::Float64)?;
            let ok = v.causality == Causality::Input || me && is_state(vr);
            if !ok || std::ptr::eq(v, &TIME) || std::ptr::eq(v, &INDICATOR) {
                return Err(self.not_allowed(function, v.name, "a known", me));
            }
        }
        let mut j = vec![vec![0.0; knowns.len()]; unknowns.len()];
        for (row, &u) in j.iter_mut().zip(unknowns) {
            for (slot, &k) in row.iter_mut().zip(knowns) {
                *slot = self
                    .model
                    .partial_derivative(u, k)
                    .map_err(|e| self.error(function, &e))?;
            }
        }
        Ok(j)
    }

    #[cold]
    fn not_allowed(&self, function: &str, name: &str, what: &str, me: bool) -> Status {
        let rule = if me {
            "Float64 outputs and state derivatives are the unknowns, Float64 inputs and \
             continuous states the knowns"
        } else {
            "Float64 outputs are the unknowns, Float64 inputs the knowns"
        };
        self.error(function, &format!("{name} is not {what} here ({rule})"))
    }

    /// The checked seed, then `out` from `f(J, seed)` if every entry is finite.
    fn derivative(
        &self,
        function: &str,
        (unknowns, knowns): (&[u32], &[u32]),
        seed: &[f64],
        out: &mut [f64],
        f: impl Fn(&[Vec<f64>], &[f64]) -> Vec<f64>,
    ) -> Status {
        let j = match self.jacobian(function, unknowns, knowns) {
            Ok(j) => j,
            Err(s) => return s,
        };
        if let Some(k) = seed.iter().position(|v| !v.is_finite()) {
            return self.error(function, &format!("seed[{k}] = {} is not finite", seed[k]));
        }
        let result = f(&j, seed);
        if let Some(k) = result.iter().position(|v| !v.is_finite()) {
            return self.error(
                function,
                &format!("sensitivity[{k}] would be {}", result[k]),
            );
        }
        out.copy_from_slice(&result);
        Status::Ok
    }

    /// fmi3GetDirectionalDerivative: sensitivity = J seed (seed per known).
    pub fn directional(&self, vrs: (&[u32], &[u32]), seed: &[f64], out: &mut [f64]) -> Status {
        self.derivative("fmi3GetDirectionalDerivative", vrs, seed, out, |j, s| {
            j.iter()
                .map(|row| row.iter().zip(s).map(|(a, b)| a * b).sum())
                .collect()
        })
    }

    /// fmi3GetAdjointDerivative: sensitivity = Jᵀ seed (seed per unknown).
    pub fn adjoint(&self, vrs: (&[u32], &[u32]), seed: &[f64], out: &mut [f64]) -> Status {
        let n = vrs.1.len();
        self.derivative("fmi3GetAdjointDerivative", vrs, seed, out, |j, s| {
            (0..n)
                .map(|k| j.iter().zip(s).map(|(row, b)| row[k] * b).sum())
                .collect()
        })
    }
}
