//! Get and set of variables: the value references and types are checked, a set is applied to
//! a copy that replaces the model only if every value was accepted.

use fmi_core::variables::Causality;

use super::*;
use crate::model_description::{indicator_index, TIME_REFERENCE};

impl<M: Fmi3Model> Instance<M> {
    /// fmi3Get{Float64,Int32,Int64,Boolean} for the variables of FMI 3.0 type `ty`.
    pub fn get<T: Copy>(
        &self,
        function: &str,
        ty: Fmi3Type,
        vrs: &[u32],
        out: &mut [T],
        read: impl Fn(&M, u32) -> Result<T, String>,
    ) -> Status {
        if let Err(s) = self.check(function, allowed::GET) {
            return s;
        }
        for (vr, slot) in vrs.iter().zip(out.iter_mut()) {
            let v = match self.variable(function, *vr, ty) {
                Ok(v) => v,
                Err(s) => return s,
            };
            match read(&self.model, *vr) {
                Ok(x) => *slot = x,
                Err(e) => return self.error(function, &format!("{}: {e}", v.name)),
            }
        }
        Status::Ok
    }

    /// The time, an event indicator or a Float64 variable (the read of fmi3GetFloat64).
    pub fn float64(model: &M, vr: u32) -> Result<f64, String> {
        if vr == TIME_REFERENCE {
            return Ok(model.time());
        }
        if let Some(k) = indicator_index(M::info(), vr) {
            let mut z = vec![0.0; Self::indicators_count()];
            model.event_indicators(&mut z)?;
            return Ok(z[k]);
        }
        model.get_float64(vr)
    }

    /// fmi3Set{Float64,Int32,Int64,Boolean} for the variables of FMI 3.0 type `ty`.
    pub fn set<T: Copy>(
        &mut self,
        function: &str,
        ty: Fmi3Type,
        vrs: &[u32],
        values: &[T],
        write: impl Fn(&mut M, u32, T) -> Result<(), String>,
    ) -> Status {
        if let Err(s) = self.check(function, allowed::SET) {
            return s;
        }
        let mut model = self.model.clone();
        for (vr, value) in vrs.iter().zip(values) {
            let v = match self.variable(function, *vr, ty) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if let Err(e) = self.settable(v) {
                return self.error(function, &e);
            }
            if let Err(e) = write(&mut model, *vr, *value) {
                return self.error(function, &format!("{}: {e}", v.name));
            }
        }
        if self.initialized() {
            if let Err(e) = model.check_outputs() {
                return self.error(
                    function,
                    &format!("refused: {e}; the instance is unchanged"),
                );
            }
        }
        self.model = model;
        Status::Ok
    }

    /// Inputs may be set in every state that allows a set, parameters before the end of
    /// initialization; nothing else.
    fn settable(&self, v: &Variable) -> Result<(), String> {
        let ok = match v.causality {
            Causality::Input => true,
            Causality::Parameter => matches!(
                self.state,
                MachineState::Instantiated | MachineState::InitializationMode
            ),
            _ => false,
        };
        if ok {
            return Ok(());
        }
        let causality = if std::ptr::eq(v, &TIME) {
            "independent"
        } else {
            v.causality.attribute()
        };
        Err(format!(
            "{} (causality {causality}) cannot be set in state {}",
            v.name,
            self.state.name()
        ))
    }
}
