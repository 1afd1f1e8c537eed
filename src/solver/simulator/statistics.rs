//! The tracked statistics (friction energy, ∫Y_b, ∫Y_b²): the state's values at its
//! [`StatisticsMark`] plus the current mode's closed form since (numerics.md §7). The closed
//! form is added in one evaluation when the mode ends, at an excitation-period boundary or
//! when the inputs change; a read computes it without storing it.

use super::*;

/// The tracked integrals at the state's time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Statistics {
    /// Work of the model's friction forces since the start [J].
    pub friction_energy: f64,
    /// ∫ Y_b dt since the start [m s].
    pub integral_displacement: f64,
    /// ∫ Y_b² dt since the start [m² s].
    pub integral_displacement_squared: f64,
}

impl Simulator {
    /// The tracked integrals now (0 when statistics are not tracked).
    pub fn statistics(&self) -> Statistics {
        let s = &self.state;
        let (e, iy, iy2) = self.pending_statistics();
        Statistics {
            friction_energy: s.friction_energy + e,
            integral_displacement: s.integral_displacement + iy,
            integral_displacement_squared: s.integral_displacement_squared + iy2,
        }
    }

    /// The integrals from the mark to the state's time.
    pub(super) fn pending_statistics(&self) -> (f64, f64, f64) {
        let s = &self.state;
        match s.statistics_mark {
            StatisticsMark::Settled => (0.0, 0.0, 0.0),
            StatisticsMark::Stick { time } => {
                let (y, len) = (s.bolster_displacement, s.time - time);
                (0.0, y * len, y * y * len)
            }
            StatisticsMark::Slide { .. } => {
                let end = (s.bolster_displacement, s.bolster_velocity);
                self.slide_statistics_to(s.time - s.anchor.time, None, end)
            }
        }
    }

    /// The slide's integrals from its mark to local time `s1` with the motion `end` there and
    /// the angles `angles1` (None: from the rotation cache when it holds `s1`, else computed).
    pub(super) fn slide_statistics_to(
        &self,
        s1: f64,
        angles1: Option<(F2, F2)>,
        end: (f64, f64),
    ) -> (f64, f64, f64) {
        let StatisticsMark::Slide {
            s,
            displacement,
            velocity,
            sin,
            cos,
        } = self.state.statistics_mark
        else {
            return (0.0, 0.0, 0.0);
        };
        if s1 == s {
            return (0.0, 0.0, 0.0);
        }
        let start = (displacement, velocity);
        let angles0 = (F2::load(&sin), F2::load(&cos));
        let add = |seg: &SlideSegment, st: &SlideStatistics| {
            let angles1 = angles1.unwrap_or_else(|| angles_at(seg, &self.state.trig, s1));
            st.increments((s, s1), (angles0, angles1), start, end)
        };
        match (&self.active, &self.slide_stats) {
            (
                Some(Active::Slide {
                    anchor, dir, seg, ..
                }),
                Some(st),
            ) if *anchor == self.state.anchor.time && self.state.mode == Mode::Slide(*dir) => {
                add(seg, st)
            }
            // Not cached (a restored state): derived again from the state.
            _ => match self.slide_closed_form(true) {
                Some((seg, _, _, Some(st))) => add(&seg, &st),
                _ => (0.0, 0.0, 0.0),
            },
        }
    }

    /// The current slide's closed form from its anchor: segment, base acceleration, external
    /// force and, `with_statistics`, the statistics' closed form (None where it does not apply).
    #[inline(always)]
    pub(super) fn slide_closed_form(
        &self,
        with_statistics: bool,
    ) -> Option<(SlideSegment, Signal, Signal, Option<SlideStatistics>)> {
        let Mode::Slide(dir) = self.state.mode else {
            return None;
        };
        let anchor = self.state.anchor;
        let m = self.coefficients.mode(dir);
        let (r, acc, force) = self.mode_forcing(dir, anchor.time);
        let seg = SlideSegment::new(m.f, r, anchor.displacement, anchor.velocity);
        let stats = if with_statistics {
            SlideStatistics::new(
                &seg,
                &acc,
                &force,
                m.l,
                &m.friction_power_per_speed,
                self.params.gravity,
                dir.sign(),
            )
        } else {
            None
        };
        Some((seg, acc, force, stats))
    }

    /// Adds the integrals since the mark to the state's values; the mark is then settled.
    pub(super) fn settle_statistics(&mut self) {
        if self.state.statistics_mark != StatisticsMark::Settled {
            let (e, iy, iy2) = self.pending_statistics();
            self.add_statistics(e, iy, iy2);
            self.state.statistics_mark = StatisticsMark::Settled;
        }
    }

    /// [`Simulator::settle_statistics`] for a slide ending at local time `s1` with the motion
    /// `end` and the angles `angles1` there (a velocity zero: the state is not yet there).
    pub(super) fn settle_slide_statistics_at(
        &mut self,
        s1: f64,
        angles1: (F2, F2),
        end: (f64, f64),
    ) {
        if self.state.statistics_mark != StatisticsMark::Settled {
            let (e, iy, iy2) = self.slide_statistics_to(s1, Some(angles1), end);
            self.add_statistics(e, iy, iy2);
            self.state.statistics_mark = StatisticsMark::Settled;
        }
    }

    /// True when the current slide's statistics may be deferred: their closed form applies,
    /// and whatever it adds keeps the friction energy (an output) within the state's bound.
    /// Otherwise each piece adds its own integrals, and the state's bound checks each sum.
    pub(super) fn slide_statistics_deferrable(&self) -> bool {
        self.slide_stats.as_ref().is_some_and(|st| {
            self.state.friction_energy.abs() + st.energy_bound() <= limits::MAX_STATE
        })
    }

    /// Marks the slide at local time `s` (motion `at`, angles `angles` there) unless marked.
    pub(super) fn mark_slide(&mut self, s: f64, at: (f64, f64), angles: (F2, F2)) {
        if self.state.statistics_mark == StatisticsMark::Settled {
            let (mut sin, mut cos) = ([0.0; 2], [0.0; 2]);
            angles.0.store(&mut sin);
            angles.1.store(&mut cos);
            self.state.statistics_mark = StatisticsMark::Slide {
                s,
                displacement: at.0,
                velocity: at.1,
                sin,
                cos,
            };
        }
    }

    /// Adds a piece's friction energy, ∫Y_b and ∫Y_b².
    #[inline(always)]
    pub(super) fn add_statistics(&mut self, energy: f64, int_y: f64, int_y2: f64) {
        self.state.friction_energy += energy;
        self.state.integral_displacement += int_y;
        self.state.integral_displacement_squared += int_y2;
    }

    /// True when the mark can be continued: bounded, and settled, a stick's while stuck or a
    /// slide's while sliding with the statistics' closed form, deferrable (checked for a
    /// restored state).
    pub(super) fn statistics_mark_fits(&self) -> bool {
        if !self.state.statistics_mark.is_bounded() {
            return false;
        }
        match self.state.statistics_mark {
            StatisticsMark::Settled => true,
            StatisticsMark::Stick { .. } => self.state.mode == Mode::Stick,
            StatisticsMark::Slide { .. } => match self.slide_closed_form(true) {
                Some((_, _, _, Some(st))) => {
                    self.state.friction_energy.abs() + st.energy_bound() <= limits::MAX_STATE
                }
                _ => false,
            },
        }
    }
}
