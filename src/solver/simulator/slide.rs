//! The slide mode: its cached closed form, a slide piece and its certified event search.

use super::*;

/// The closed form of the current mode, derived from the anchor (a cache: never serialized,
/// rebuilt identically from the state).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Active {
    Slide {
        anchor: f64,
        dir: SlidingDirection,
        seg: SlideSegment,
        acc: Signal,
        force: Signal,
        /// Local time of the current state and, when known, the motion there.
        last: (f64, Option<Motion>),
    },
    Stick {
        anchor: f64,
        guards: StickGuards,
        acc: Signal,
        force: Signal,
    },
}

/// The base-acceleration jet at `s`, reusing the harmonic phase of the motion when the
/// segment's forcing carries the same harmonic.
pub(super) fn base_acceleration_at(
    acc: &Signal,
    seg: &SlideSegment,
    s: f64,
    mo: &Motion,
) -> crate::solver::Jet {
    if acc.has_harmonic() && seg.forcing.has_harmonic() && acc.omega == seg.forcing.omega {
        acc.jet_at_phase(s, mo.cos_nu, mo.sin_nu)
    } else {
        acc.jet(s)
    }
}

impl Simulator {
    pub(super) fn slide_piece(&mut self, dir: SlidingDirection, t_a: f64, t_b: f64) -> Piece {
        let h = t_b - t_a;
        let anchor = self.state.anchor;
        let cached = matches!(self.active, Some(Active::Slide { anchor: a, dir: d, .. }) if a == anchor.time && d == dir);
        if !cached {
            let track = self.options.track_statistics;
            let Some((seg, acc, force, stats)) = self.slide_closed_form(track) else {
                return Piece::ToEnd;
            };
            let last = (0.0, Some(seg.initial_motion()));
            self.active = Some(Active::Slide {
                anchor: anchor.time,
                dir,
                seg,
                acc,
                force,
                last,
            });
            // (`set_options` drops the segment, so this follows the option.)
            self.slide_stats = stats;
        }
        let s_a = t_a - anchor.time;
        let fresh = self.state.fresh_start;
        // Search (only when the certified horizon does not already cover this piece).
        let (zero, m_a, new_horizon) = {
            let Some(Active::Slide {
                seg,
                acc,
                force,
                last,
                ..
            }) = &self.active
            else {
                return Piece::ToEnd;
            };
            let m_a = match last {
                (s, Some(m)) if *s == s_a => *m,
                _ => seg
                    .motion_from_cache(&self.state.trig, s_a)
                    .unwrap_or_else(|| seg.motion(s_a)),
            };
            match self.state.horizon.lookup(s_a, s_a + h) {
                Some(known) => (known.map(|(z, k)| (z - s_a, k == 1)), m_a, None),
                None => {
                    let window = h.max(self.lookahead());
                    let found = self.slide_search(dir, seg, acc, force, s_a, &m_a, fresh, window);
                    let hz = match found {
                        Some((z, contact)) => Horizon::ZeroAt(s_a + z, u32::from(contact)),
                        None => Horizon::ClearUntil(s_a + window),
                    };
                    (found.filter(|(z, _)| *z <= h), m_a, Some(hz))
                }
            }
        };
        let end = zero.map_or(h, |(s, _)| s);
        let track = self.options.track_statistics;
        let g = self.params.gravity;
        let law = &self.coefficients.mode(dir).friction_power_per_speed;
        let Some(Active::Slide {
            seg,
            acc,
            force,
            last,
            ..
        }) = &mut self.active
        else {
            return Piece::ToEnd;
        };
        if let Some(hz) = new_horizon {
            self.state.horizon = hz;
        }
        // The piece ends at the zero or at t_b (in local time as the grid path computes it).
        let s_end = if zero.is_some() {
            s_a + end
        } else {
            t_b - anchor.time
        };
        // The closed-form statistics are marked at the piece's start (unless marked since an
        // earlier piece) and added where the slide ends; quadrature adds each piece.
        let closed = track && self.slide_stats.is_some();
        let quadrature = (track && !closed).then(|| {
            let caches = &mut self.state.quadrature_trig;
            slide_integrals(law, seg, acc, force, g, s_a, end, caches)
        });
        let unmarked = self.state.statistics_mark == StatisticsMark::Settled;
        let angles0 = (closed && unmarked).then(|| angles_at(seg, &self.state.trig, s_a));
        let velocity_zero = matches!(zero, Some((_, false)));
        let mut event_angles = None;
        let mo = if end == 0.0 {
            m_a
        } else if velocity_zero {
            // A velocity zero: the mode switches and the rotation cache is reset, so the
            // event point is evaluated without it (the same doubles), its angles kept for the
            // statistics.
            let (mo, angles) = motion_with_angles(seg, s_end);
            event_angles = Some(angles);
            mo
        } else {
            seg.motion_cached(&mut self.state.trig, s_end)
        };
        let angles1 = (closed && velocity_zero)
            .then(|| event_angles.unwrap_or_else(|| angles_at(seg, &self.state.trig, s_end)));
        *last = (s_end, Some(mo));
        if let Some((e, iy, iy2)) = quadrature {
            self.add_statistics(e, iy, iy2);
        }
        if let Some(angles0) = angles0 {
            self.mark_slide(s_a, (m_a.y, m_a.v), angles0);
        }
        if let Some(angles1) = angles1 {
            self.settle_slide_statistics_at(s_end, angles1, (mo.y, mo.v));
        } else if closed && !self.slide_statistics_deferrable() {
            // (The angles at the end are those the motion was evaluated with.)
            let (sn, cs) = self.state.trig.lanes();
            let angles = (F2::load(&sn), F2::load(&cs));
            self.settle_slide_statistics_at(s_end, angles, (mo.y, mo.v));
        }
        self.state.bolster_displacement = mo.y;
        self.state.fresh_start = fresh && end == 0.0;
        match zero {
            None => {
                self.state.bolster_velocity = mo.v;
                Piece::ToEnd
            }
            Some((s, true)) => {
                self.state.bolster_velocity = mo.v;
                self.state.time = t_a + s;
                Piece::ContactLost(t_a + s)
            }
            Some((s, false)) => {
                let t = t_a + s;
                self.state.bolster_velocity = 0.0;
                self.state.time = t;
                let to = self.decide(mo.y, t);
                Piece::Event(self.switch(EventKind::VelocityZero, to, t, mo.y))
            }
        }
    }

    /// How far ahead a search certifies: one period of the fastest oscillation, when the
    /// inputs are known beyond the current step (constant); else only the step.
    pub(super) fn lookahead(&self) -> f64 {
        let inputs = &self.state.inputs;
        let constant = |s: &Signal| s.poly[1..] == [0.0; 3];
        if !(constant(&inputs.side_frame_acceleration) && constant(&inputs.bolster_external_force))
        {
            return 0.0;
        }
        let fastest = limits::fastest_angular_frequency(
            &self.coefficients,
            self.excitation.angular_frequency(),
        );
        2.0 * std::f64::consts::PI / fastest
    }

    /// First zero (relative to `s_a`, within `window`) of the sliding velocity or, with
    /// `stop_at_contact_loss`, of a normal force; `true` marks a contact loss.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn slide_search(
        &self,
        dir: SlidingDirection,
        seg: &SlideSegment,
        acc: &Signal,
        force: &Signal,
        s_a: f64,
        m_a: &Motion,
        fresh: bool,
        window: f64,
    ) -> Option<(f64, bool)> {
        let sgn = dir.sign();
        let (amax, jmax, smax) = seg.motion_bounds_from(m_a, s_a, window);
        let start: GuardJet = if fresh {
            let a = self
                .acceleration_at_rest(dir, m_a.y, s_a + self.state.anchor.time)
                .jet(0.0);
            let g1 = (sgn * a[0]).max(0.0);
            let g2 = if g1 == 0.0 {
                (sgn * a[1]).max(0.0)
            } else {
                sgn * a[1]
            };
            [0.0, g1, g2]
        } else {
            [sgn * m_a.v, sgn * m_a.a, sgn * m_a.j]
        };
        let vel = |s: f64| {
            if s == 0.0 {
                start
            } else {
                let mo = seg.motion(s_a + s);
                [sgn * mo.v, sgn * mo.a, sgn * mo.j]
            }
        };
        let mut zero = first_zero(vel, window, jmax, smax).map(|s| (s, false));
        if self.options.stop_at_contact_loss {
            let m = self.coefficients.mode(dir);
            let g = self.params.gravity;
            // A normal force bounded away from zero for the whole slide needs no search.
            let laws = [m.normal_side_frame, m.normal_bolster];
            let searched = laws.map(|law| {
                !seg.affine_lower_bound(&law, g, acc, force)
                    .is_some_and(|b| b > 0.0)
            });
            if searched == [false; 2] {
                return zero;
            }
            let ab = acc.bounds_from(s_a, window, false);
            let fb = force.bounds_from(s_a, window, false);
            for (law, _) in laws.into_iter().zip(searched).filter(|(_, s)| *s) {
                let normal_at = |s: f64, mo: &Motion| {
                    let aj = base_acceleration_at(acc, seg, s, mo);
                    let fj = force.jet_at_phase(s, 1.0, 0.0);
                    [
                        law[0] * mo.y + law[1] * (g + aj[0]) + law[2] * fj[0] + law[3],
                        law[0] * mo.v + law[1] * aj[1] + law[2] * fj[1],
                        law[0] * mo.a + law[1] * aj[2] + law[2] * fj[2],
                    ]
                };
                let n0 = normal_at(s_a, m_a);
                let normal = |s: f64| {
                    if s == 0.0 {
                        n0
                    } else {
                        normal_at(s_a + s, &seg.motion(s_a + s))
                    }
                };
                let m2 = law[0].abs() * amax + law[1].abs() * ab[2] + law[2].abs() * fb[2];
                let m3 = law[0].abs() * jmax + law[1].abs() * ab[3] + law[2].abs() * fb[3];
                let limit = zero.map_or(window, |(z, _)| z);
                if let Some(s) = first_zero(normal, limit, m2, m3) {
                    if zero.is_none_or(|(z, _)| s < z) {
                        zero = Some((s, true));
                    }
                }
            }
        }
        zero
    }
}
