//! The forcing of the current mode: base acceleration, external force, loading.

use super::*;

impl Simulator {
    /// Base acceleration and external force as signals in local time from `t`, memoized
    /// for the last `t` (an event asks for them several times at one instant).
    pub(super) fn forcing_signals(&self, t: f64) -> (Signal, Signal) {
        if let Some((tm, acc, force)) = self.signals_memo.get() {
            if tm == t {
                return (acc, force);
            }
        }
        let pair = (
            self.base_acceleration_uncached(t),
            self.external_force_uncached(t),
        );
        self.signals_memo.set(Some((t, pair.0, pair.1)));
        pair
    }

    /// Side-frame acceleration Ÿ_s as a signal in local time from `t`.
    pub(super) fn base_acceleration(&self, t: f64) -> Signal {
        self.forcing_signals(t).0
    }

    /// External bolster force as a signal in local time from `t`.
    pub(super) fn external_force(&self, t: f64) -> Signal {
        self.forcing_signals(t).1
    }

    pub(super) fn base_acceleration_uncached(&self, t: f64) -> Signal {
        match self.excitation.source {
            ExcitationSource::InternalHarmonic => {
                let w = self.excitation.angular_frequency();
                Signal {
                    omega: w,
                    cos_amplitude: -self.excitation.amplitude * w * w,
                    sin_amplitude: 0.0,
                    poly: [0.0; 4],
                }
                .shifted(t)
            }
            ExcitationSource::Inputs => {
                let i = &self.state.inputs;
                i.side_frame_acceleration.shifted(t - i.reference_time)
            }
        }
    }

    pub(super) fn external_force_uncached(&self, t: f64) -> Signal {
        let i = &self.state.inputs;
        i.bolster_external_force.shifted(t - i.reference_time)
    }

    /// r(s) of `Ÿ_b + f Y_b = r` in the mode `dir`, with the base acceleration and force signals.
    pub(super) fn mode_forcing(&self, dir: SlidingDirection, t: f64) -> (Signal, Signal, Signal) {
        let (acc, force) = self.forcing_signals(t);
        (self.mode_forcing_from(dir, &acc, &force), acc, force)
    }

    /// r(s) of the mode `dir` from the base acceleration and force signals.
    pub(super) fn mode_forcing_from(
        &self,
        dir: SlidingDirection,
        acc: &Signal,
        force: &Signal,
    ) -> Signal {
        let m = self.coefficients.mode(dir);
        let mut r = Signal::combine(-m.l, acc, m.e, force);
        r.poly[0] += -m.h - m.l * self.params.gravity;
        r
    }

    /// Ÿ_b the law of `dir` would give at rest at `y`, as a signal from `t`.
    pub(super) fn acceleration_at_rest(&self, dir: SlidingDirection, y: f64, t: f64) -> Signal {
        let (acc, force) = self.forcing_signals(t);
        self.acceleration_at_rest_from(dir, y, &acc, &force)
    }

    pub(super) fn acceleration_at_rest_from(
        &self,
        dir: SlidingDirection,
        y: f64,
        acc: &Signal,
        force: &Signal,
    ) -> Signal {
        let mut r = self.mode_forcing_from(dir, acc, force);
        r.poly[0] -= self.coefficients.mode(dir).f * y;
        r
    }

    pub(super) fn loading(&self, y: f64, t: f64) -> Loading {
        Loading {
            bolster_displacement: y,
            side_frame_acceleration: self.base_acceleration(t).value(0.0),
            bolster_external_force: self.external_force(t).value(0.0),
        }
    }

    pub(super) fn stuck_forces(&self, y: f64, t: f64) -> ContactForces {
        StaticLine::with_angles(&self.params, &self.wedge_angles, &self.loading(y, t))
            .stuck_forces()
    }
}
