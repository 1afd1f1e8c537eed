//! The certified grid path of advance_to: arming, a grid step, its undo.

use super::*;

/// What the grid path does in the current mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum GridKind {
    /// Stuck: only the time moves.
    Stick,
    /// Sliding, the direct form advanced by rotation.
    Direct,
    /// Sliding, the sinc form (near resonance).
    General,
}

/// The certified fast path of `advance_to`, armed after each slow call when the closed form
/// is cached and a search has certified local times ahead (a cache derived from the state and
/// [`Active`], like it: never serialized). One grid step then touches only this and the
/// state; while armed, `Active::Slide::last` is stale and `s` holds it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Grid {
    /// Local times `s ≤ limit` are certified free of events (−∞: disarmed).
    pub(super) limit: f64,
    /// The anchor time of the mode.
    pub(super) anchor: f64,
    /// Local time of the last grid step (−∞: none since armed).
    pub(super) s: f64,
    pub(super) kind: GridKind,
    pub(super) form: DirectForm,
    /// The rotation cache's step tolerance for a direct form (-1 otherwise: no rotation).
    pub(super) tolerance: f64,
    /// Every state a grid step can reach keeps the state's bound (`SolverState::check_bounded`)
    /// with a margin of 2: a grid step then needs neither the check nor its undo.
    pub(super) bounded: bool,
}

impl Grid {
    pub(super) const OFF: Grid = Grid {
        limit: f64::NEG_INFINITY,
        anchor: 0.0,
        s: f64::NEG_INFINITY,
        kind: GridKind::Stick,
        form: DirectForm::ZERO,
        tolerance: -1.0,
        bounded: false,
    };

    /// Disarms (the rest is not read until armed again).
    pub(super) fn off(&mut self) {
        self.limit = f64::NEG_INFINITY;
        self.s = f64::NEG_INFINITY;
    }
}

/// Everything a grid step changes, to undo it.
#[derive(Clone, Copy)]
pub(super) struct GridUndo {
    /// The grid's last step and rotation tolerance (the rest stays).
    pub(super) grid: (f64, f64),
    pub(super) trig: TrigCache,
    pub(super) time: f64,
    pub(super) displacement: f64,
    pub(super) velocity: f64,
    pub(super) fresh_start: bool,
}

impl GridUndo {
    pub(super) fn of(sim: &Simulator) -> Self {
        let s = &sim.state;
        Self {
            grid: (sim.grid.s, sim.grid.tolerance),
            trig: s.trig,
            time: s.time,
            displacement: s.bolster_displacement,
            velocity: s.bolster_velocity,
            fresh_start: s.fresh_start,
        }
    }

    pub(super) fn apply(&self, sim: &mut Simulator) {
        let s = &mut sim.state;
        (sim.grid.s, sim.grid.tolerance) = self.grid;
        s.trig = self.trig;
        s.time = self.time;
        s.bolster_displacement = self.displacement;
        s.bolster_velocity = self.velocity;
        s.fresh_start = self.fresh_start;
    }
}

impl Simulator {
    /// The grid path of [`Simulator::advance_to`] as a transaction: when `t_end` is within the
    /// certified horizon of the cached closed form (no event, no period boundary, nothing to
    /// integrate), advances there and keeps the step if the new state is within its bound
    /// (`SolverState::check_bounded`), else puts everything back as it was. Where arming
    /// certified the bound for the whole span ([`Grid::bounded`]) the step is taken without
    /// the check. `None`, with nothing done, off the grid path.
    #[inline(always)]
    pub fn try_grid_advance(&mut self, t_end: f64) -> Option<Result<(), ModelError>> {
        if !(t_end >= self.state.time && t_end - self.grid.anchor <= self.grid.limit) {
            return None;
        }
        if self.grid.bounded {
            self.grid_step(t_end);
            return Some(Ok(()));
        }
        let undo = GridUndo::of(self);
        self.grid_step(t_end);
        Some(self.state.check_bounded().inspect_err(|_| undo.apply(self)))
    }

    /// Whether every state a grid step can reach from now to local time `limit` stays within
    /// half the state's bound: the time and its span from the inputs' reference time at the
    /// span's end, and for a slide Y_b and Ẏ_b by the direct form's magnitude bounds (the
    /// general form is not bounded here). The other quantities a grid step leaves as they are.
    pub(super) fn grid_span_bounded(
        &self,
        kind: GridKind,
        form: &DirectForm,
        anchor: f64,
        limit: f64,
    ) -> bool {
        let half = limits::MAX_STATE / 2.0;
        let t_end = anchor + limit;
        let span = (t_end - self.state.inputs.reference_time).abs();
        if !(t_end.abs() <= half && span <= limits::MAX_INPUT_SPAN / 2.0) {
            return false;
        }
        match kind {
            GridKind::Stick => true,
            GridKind::General => false,
            GridKind::Direct => {
                let (y, v) = form.magnitude_bounds(limit);
                y <= half && v <= half
            }
        }
    }

    /// The common case on a fine grid (see [`Grid`]): `t_end` within the certified horizon of
    /// the cached closed form, nothing to integrate: evaluate (or, stuck, just move the time)
    /// and return. The same arithmetic as the slow path's evaluation.
    #[inline(always)]
    pub(super) fn grid_step(&mut self, t_end: f64) -> bool {
        let grid = &mut self.grid;
        let s_b = t_end - grid.anchor;
        let covered = s_b <= grid.limit;
        if !covered {
            return false;
        }
        if grid.kind != GridKind::Stick {
            self.grid_slide_to(s_b);
        }
        self.state.time = t_end;
        true
    }

    /// The slide's state at local time `s_b` on the grid path (by rotation, else off it), set.
    #[inline(always)]
    pub(super) fn grid_slide_to(&mut self, s_b: f64) -> (f64, f64) {
        let grid = &self.grid;
        // Only a direct form has a tolerance ≥ 0.
        let rotated = grid
            .form
            .rotated_state(&mut self.state.trig, s_b, grid.tolerance);
        let (y, v) = match rotated {
            Some(state) => state,
            None => self.grid_general(s_b),
        };
        self.grid.s = s_b;
        self.state.bolster_displacement = y;
        self.state.bolster_velocity = v;
        self.state.fresh_start = false;
        (y, v)
    }

    /// A grid step of a slide the rotation does not cover (a new step, the 128th rotation,
    /// the sinc form).
    #[inline(never)]
    pub(super) fn grid_general(&mut self, s: f64) -> (f64, f64) {
        let state = match &self.active {
            Some(Active::Slide { seg, .. }) => seg.state_cached_general(&mut self.state.trig, s),
            // Never armed without the slide cached.
            _ => (self.state.bolster_displacement, self.state.bolster_velocity),
        };
        if self.grid.kind == GridKind::Direct {
            // The evaluation may have cached a new step.
            self.grid.tolerance = self.state.trig.step_tolerance();
        }
        state
    }

    /// Arms the grid path when the closed form of the current mode is cached at the current
    /// state and a search has certified local times ahead.
    pub(super) fn arm(&mut self) {
        self.grid.off();
        if self.options.method != Method::Exact {
            return;
        }
        let track = self.options.track_statistics;
        let anchor = self.state.anchor.time;
        let s_a = self.state.time - anchor;
        let limit = match self.state.horizon {
            Horizon::ClearUntil(c) => c,
            Horizon::ZeroAt(z, _) => z.next_down(),
            Horizon::Unknown => return,
        };
        let (kind, form) = match (self.state.mode, &self.active) {
            (Mode::Stick, Some(Active::Stick { anchor: a, .. })) if *a == anchor => {
                (GridKind::Stick, DirectForm::ZERO)
            }
            (
                Mode::Slide(dir),
                Some(Active::Slide {
                    anchor: a,
                    dir: d,
                    seg,
                    last,
                    ..
                }),
            ) if *a == anchor && *d == dir && last.0 == s_a => match seg.direct_form() {
                Some(form) => (GridKind::Direct, form),
                None => (GridKind::General, DirectForm::ZERO),
            },
            _ => return,
        };
        let tolerance = if kind == GridKind::Direct {
            self.state.trig.step_tolerance()
        } else {
            -1.0
        };
        // With statistics a slide needs their closed form (marked, added where the slide
        // ends: a grid step does not touch them) and the angles at the current state.
        let closed = kind == GridKind::Direct && self.slide_statistics_deferrable();
        if track && kind != GridKind::Stick && !(closed && self.state.trig.holds(s_a)) {
            return;
        }
        // Steps reaching the next excitation-period boundary take the slow path: a local time
        // below the rounded boundary means an absolute time below it (rounding is monotone).
        let limit = match self.next_period_boundary() {
            Some(boundary) if track => limit.min((boundary - anchor).next_down()),
            _ => limit,
        };
        if track && self.state.statistics_mark == StatisticsMark::Settled {
            // The grid steps' integrals are added from here (where the slide or the stick
            // ends, or when read).
            self.state.statistics_mark = match kind {
                GridKind::Stick => StatisticsMark::Stick {
                    time: self.state.time,
                },
                _ => {
                    // The rotation cache holds the angles at s_a (checked above).
                    let (sn, cs) = self.state.trig.lanes();
                    StatisticsMark::Slide {
                        s: s_a,
                        displacement: self.state.bolster_displacement,
                        velocity: self.state.bolster_velocity,
                        sin: sn,
                        cos: cs,
                    }
                }
            };
        }
        let bounded = self.grid_span_bounded(kind, &form, anchor, limit);
        self.grid = Grid {
            limit,
            anchor,
            s: f64::NEG_INFINITY,
            kind,
            form,
            tolerance,
            bounded,
        };
    }

    /// Leaves the grid path: `Active::Slide::last` takes the grid's last step.
    pub(super) fn disarm(&mut self) {
        if self.grid.s != f64::NEG_INFINITY {
            if let Some(Active::Slide { last, .. }) = &mut self.active {
                *last = (self.grid.s, None);
            }
        }
        self.grid.off();
    }
}
