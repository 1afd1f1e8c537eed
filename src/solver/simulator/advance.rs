//! advance_to and its general path: pieces, searches, events, the work limits of one call.

use super::*;

/// Work limit of one call of `advance_to`: half-periods of the fastest motion (both sliding
/// modes' natural frequencies and the excitation) that one call may span. At the Table 1
/// parameters that is a span of about 3000 s; a longer call is refused before any work.
pub const MAX_HALF_PERIODS_PER_ADVANCE: f64 = 1e5;

/// Work limit of one call with the paper's RK4: its fixed steps (0.001 in τ = ω0 t).
pub const MAX_RK4_STEPS_PER_ADVANCE: f64 = 1e7;

/// Mode switches per half-period of the fastest motion that a non-Zeno motion stays below
/// (a slide between two velocity zeros lasts about a half-period; a stick ends where a
/// forcing signal crosses a guard), and the switches allowed in any call on top of them
/// (guards crossed by the cubic input polynomials, starts and ends of pieces). More in one
/// call means accumulating events or lost precision: the call is refused.
pub(super) const EVENTS_PER_HALF_PERIOD: f64 = 16.0;

pub(super) const EVENTS_PER_ADVANCE: f64 = 256.0;

pub(super) enum Piece {
    ToEnd,
    Event(Event),
    ContactLost(f64),
}

impl Simulator {
    /// Advances to `t_end` through every event, calling `on_event` for each mode switch.
    #[inline(always)]
    pub fn advance_to(
        &mut self,
        t_end: f64,
        on_event: &mut dyn FnMut(&Event),
    ) -> Result<Advance, ModelError> {
        // NaN and times before now fail this test and are rejected below; +∞ is never
        // covered by a certified horizon.
        if t_end >= self.state.time && self.grid_step(t_end) {
            return Ok(Advance::Completed);
        }
        self.advance_slow(t_end, on_event)
    }

    /// [`Simulator::advance_to`] off the grid path: disarmed, through the pieces, rearmed.
    #[inline(never)]
    pub(super) fn advance_slow(
        &mut self,
        t_end: f64,
        on_event: &mut dyn FnMut(&Event),
    ) -> Result<Advance, ModelError> {
        self.disarm();
        let result = self.advance_through(t_end, on_event);
        self.arm();
        result
    }

    /// [`Simulator::advance_to`] beyond the fast path: pieces, searches and events.
    pub(super) fn advance_through(
        &mut self,
        t_end: f64,
        on_event: &mut dyn FnMut(&Event),
    ) -> Result<Advance, ModelError> {
        if !t_end.is_finite() || t_end < self.state.time {
            return Err(ModelError::invalid(
                "time",
                t_end,
                "finite and ≥ the current time",
            ));
        }
        let max_events = self.event_budget(t_end - self.state.time)?;
        let mut events = 0u64;
        while self.state.time < t_end {
            let t_a = self.state.time;
            let (t_b, boundary) = match self.next_period_boundary() {
                Some(tp) if tp <= t_end && tp > t_a => (tp, true),
                _ => (t_end, false),
            };
            let piece = match self.options.method {
                Method::Exact => match self.state.mode {
                    Mode::Slide(dir) => self.slide_piece(dir, t_a, t_b),
                    Mode::Stick => self.stick_piece(t_a, t_b - t_a),
                },
                Method::PaperRk4 => self.rk4_piece(t_a, t_b),
            };
            match piece {
                Piece::ToEnd => {
                    self.state.time = t_b;
                    if boundary {
                        self.settle_statistics();
                        self.state.completed_periods += 1;
                        self.state.period_integral_displacement = self.state.integral_displacement;
                        self.state.period_integral_displacement_squared =
                            self.state.integral_displacement_squared;
                    }
                }
                Piece::Event(e) => {
                    events += 1;
                    on_event(&e);
                    if events > max_events {
                        return Err(ModelError::other(
                            "time",
                            format!(
                                "more than {max_events} mode switches before t = {t_end} (the \
                                 bound for this span at these parameters): the motion is Zeno \
                                 (accumulating events) or has lost its precision at t = {}",
                                self.state.time
                            ),
                        ));
                    }
                }
                Piece::ContactLost(t) => return Ok(Advance::ContactLost { time: t }),
            }
        }
        Ok(Advance::Completed)
    }

    /// The most mode switches that a call spanning `span` seconds may take, or an error when
    /// the span exceeds the work limit of one call.
    pub(super) fn event_budget(&self, span: f64) -> Result<u64, ModelError> {
        let fastest = limits::fastest_angular_frequency(
            &self.coefficients,
            self.excitation_angular_frequency(),
        );
        let half_periods = fastest * span / std::f64::consts::PI;
        let limit_span = MAX_HALF_PERIODS_PER_ADVANCE * std::f64::consts::PI / fastest;
        if half_periods > MAX_HALF_PERIODS_PER_ADVANCE {
            return Err(ModelError::other(
                "time",
                format!(
                    "a step of {span:e} s is beyond the work limit of one call: it spans \
                     {half_periods:.3e} half-periods of the fastest motion ({fastest:.6e} rad/s), \
                     at most {MAX_HALF_PERIODS_PER_ADVANCE:e}; valid steps at these parameters \
                     are up to {limit_span:.6e} s"
                ),
            ));
        }
        let mut budget = EVENTS_PER_HALF_PERIOD * half_periods + EVENTS_PER_ADVANCE;
        if self.options.method == Method::PaperRk4 {
            let dt = self.rk4_step();
            let steps = span / dt;
            if steps > MAX_RK4_STEPS_PER_ADVANCE {
                return Err(ModelError::other(
                    "time",
                    format!(
                        "a step of {span:e} s is beyond the work limit of one call: the paper's \
                         RK4 would take {steps:.3e} steps of {dt:.6e} s, at most \
                         {MAX_RK4_STEPS_PER_ADVANCE:e}; valid steps at these parameters are up \
                         to {:.6e} s",
                        MAX_RK4_STEPS_PER_ADVANCE * dt
                    ),
                ));
            }
            // Each RK4 step can switch at most once.
            budget += steps;
        }
        Ok(budget.ceil() as u64)
    }

    pub(super) fn switch(&mut self, kind: EventKind, to: Mode, t: f64, y: f64) -> Event {
        // The mode's integrals up to the switch (a slide's are settled at its velocity zero).
        self.settle_statistics();
        let from = self.state.mode;
        self.state.mode = to;
        self.state.event_count += 1;
        self.state.bolster_velocity = 0.0;
        self.state.fresh_start = to != Mode::Stick;
        if to == Mode::Stick {
            self.state.stick_count += 1;
        }
        self.reanchor();
        Event {
            time: t,
            kind,
            from,
            to,
            bolster_displacement: y,
        }
    }
}
