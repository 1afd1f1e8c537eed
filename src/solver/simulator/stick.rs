//! The stick mode: the stick rules at rest, the guards of a stick, a stick piece.

use super::*;

/// Guards of the stick mode: each must stay ≥ 0; at most 8 (Coulomb pairs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct StickGuards {
    pub(super) signals: [Signal; 8],
    pub(super) exit: [Option<SlidingDirection>; 8],
    pub(super) len: usize,
}

impl Simulator {
    /// The band decision at rest (eqs 20–21): slide where the direction's own law accelerates
    /// the bolster that way, else stick; ties by the one-sided sign of the Taylor jet.
    pub(super) fn band_choice(&self, y: f64, t: f64) -> Mode {
        let (acc, force) = self.forcing_signals(t);
        let up = self
            .acceleration_at_rest_from(SlidingDirection::Up, y, &acc, &force)
            .jet(0.0);
        let down = self
            .acceleration_at_rest_from(SlidingDirection::Down, y, &acc, &force)
            .jet(0.0);
        let up_ok = sign_after([up[0], up[1], up[2]]) > 0.0;
        let down_ok = sign_after([down[0], down[1], down[2]]) < 0.0;
        match (up_ok, down_ok) {
            (true, true) => {
                // Only possible with a tensile normal force (contact lost): take the stronger.
                if up[0].abs() >= down[0].abs() {
                    Mode::Slide(SlidingDirection::Up)
                } else {
                    Mode::Slide(SlidingDirection::Down)
                }
            }
            (true, false) => Mode::Slide(SlidingDirection::Up),
            (false, true) => Mode::Slide(SlidingDirection::Down),
            (false, false) => Mode::Stick,
        }
    }

    /// The direction to slide in when the stick is left at `t`.
    pub(super) fn exit_direction(&self, y: f64, t: f64) -> SlidingDirection {
        match self.band_choice(y, t) {
            Mode::Slide(d) => d,
            Mode::Stick => {
                let up = self
                    .acceleration_at_rest(SlidingDirection::Up, y, t)
                    .value(0.0);
                let down = self
                    .acceleration_at_rest(SlidingDirection::Down, y, t)
                    .value(0.0);
                if up + down > 0.0 {
                    SlidingDirection::Up
                } else {
                    SlidingDirection::Down
                }
            }
        }
    }

    /// The mode after ẏ = 0 at (y, t).
    pub(super) fn decide(&self, y: f64, t: f64) -> Mode {
        let band = self.band_choice(y, t);
        match self.options.stick_rule {
            StickRule::Band => band,
            StickRule::Coulomb => {
                let g = self.stick_guards(y, t);
                let admissible = g.signals[..g.len].iter().all(|s| {
                    let j = s.jet(0.0);
                    sign_after([j[0], j[1], j[2]]) >= 0.0
                });
                if admissible {
                    Mode::Stick
                } else {
                    Mode::Slide(self.exit_direction(y, t))
                }
            }
        }
    }

    /// The functions that must stay ≥ 0 while stuck at `y`, as signals from `t`.
    pub(super) fn stick_guards(&self, y: f64, t: f64) -> StickGuards {
        let mut g = StickGuards {
            signals: [Signal::default(); 8],
            exit: [None; 8],
            len: 0,
        };
        match self.options.stick_rule {
            StickRule::Band => {
                let up = self.acceleration_at_rest(SlidingDirection::Up, y, t);
                let down = self.acceleration_at_rest(SlidingDirection::Down, y, t);
                g.signals[0] = Signal::combine(-1.0, &up, 0.0, &Signal::default());
                g.exit[0] = Some(SlidingDirection::Up);
                g.signals[1] = down;
                g.exit[1] = Some(SlidingDirection::Down);
                g.len = 2;
            }
            StickRule::Coulomb => {
                // Each inequality a + b F_b ≤ 0 has a affine in (Ÿ_s, F), b constant.
                let load = |acc: f64, force: f64| Loading {
                    bolster_displacement: y,
                    side_frame_acceleration: acc,
                    bolster_external_force: force,
                };
                let inequalities = |acc: f64, force: f64| {
                    StaticLine::with_angles(&self.params, &self.wedge_angles, &load(acc, force))
                        .coulomb_inequalities()
                };
                let base = inequalities(0.0, 0.0);
                let d_acc = inequalities(1.0, 0.0);
                let d_force = inequalities(0.0, 1.0);
                let acc = self.base_acceleration(t);
                let force = self.external_force(t);
                // a_k(s) as a signal: k0 + kA Ÿ_s(s) + kF F(s); dividing by b gives the bound.
                let bound = |k: usize, scale: f64| {
                    let mut s = Signal::combine(
                        scale * (d_acc[k][0] - base[k][0]),
                        &acc,
                        scale * (d_force[k][0] - base[k][0]),
                        &force,
                    );
                    s.poly[0] += scale * base[k][0];
                    s
                };
                let mut push = |s: Signal| {
                    if g.len < g.signals.len() {
                        g.signals[g.len] = s;
                        g.len += 1;
                    }
                };
                for i in 0..4 {
                    let bi = base[i][1];
                    if bi == 0.0 {
                        push(bound(i, -1.0));
                        continue;
                    }
                    if bi > 0.0 {
                        continue;
                    }
                    // lower bound F_b ≥ -a_i/b_i; pair with every upper bound F_b ≤ -a_j/b_j
                    for (j, bj) in base.iter().map(|b| b[1]).enumerate() {
                        if bj > 0.0 {
                            let upper = bound(j, -1.0 / bj);
                            let lower = bound(i, -1.0 / bi);
                            push(Signal::combine(1.0, &upper, -1.0, &lower));
                        }
                    }
                }
            }
        }
        g
    }

    pub(super) fn stick_piece(&mut self, t_a: f64, h: f64) -> Piece {
        let y = self.state.bolster_displacement;
        let anchor = self.state.anchor.time;
        let cached = matches!(self.active, Some(Active::Stick { anchor: a, .. }) if a == anchor);
        if !cached {
            let guards = self.stick_guards(y, anchor);
            let acc = self.base_acceleration(anchor);
            let force = self.external_force(anchor);
            self.active = Some(Active::Stick {
                anchor,
                guards,
                acc,
                force,
            });
        }
        // By reference: the guards are large.
        let Some(Active::Stick {
            guards, acc, force, ..
        }) = &self.active
        else {
            return Piece::ToEnd;
        };
        let s_a = t_a - anchor;
        let first = match self.state.horizon.lookup(s_a, s_a + h) {
            Some(known) => known.map(|(z, k)| (z - s_a, k as usize)),
            None => {
                let (sin, cos) = if acc.has_harmonic() {
                    sin_cos(acc.omega * s_a)
                } else {
                    (0.0, 1.0)
                };
                if self.options.stop_at_contact_loss {
                    // With the band rule a stuck state may lack admissible forces; checked
                    // at every search (the Coulomb rule's guards exclude it).
                    let load = Loading {
                        bolster_displacement: y,
                        side_frame_acceleration: acc.jet_at_phase(s_a, cos, sin)[0],
                        bolster_external_force: force.value(s_a),
                    };
                    if StaticLine::with_angles(&self.params, &self.wedge_angles, &load)
                        .stuck_forces()
                        .contact_lost()
                    {
                        return Piece::ContactLost(t_a);
                    }
                }
                let window = h.max(self.lookahead());
                let mut first: Option<(f64, usize)> = None;
                for (k, sig) in guards.signals[..guards.len].iter().enumerate() {
                    let b = sig.bounds_from(s_a, window, false);
                    let j0 = sig.jet_at_phase(s_a, cos, sin);
                    let jet = |s: f64| {
                        let j = if s == 0.0 { j0 } else { sig.jet(s_a + s) };
                        [j[0], j[1], j[2]]
                    };
                    let limit = first.map_or(window, |(z, _)| z);
                    let closed = if sign_after([j0[0], j0[1], j0[2]]) < 0.0 {
                        Some(Some(0.0))
                    } else {
                        sig.harmonic_first_zero(s_a, limit)
                    };
                    let zero = closed.unwrap_or_else(|| first_zero(jet, limit, b[2], b[3]));
                    if let Some(s) = zero {
                        if first.is_none_or(|(z, _)| s < z) {
                            first = Some((s, k));
                        }
                    }
                }
                self.state.horizon = match first {
                    Some((z, k)) => Horizon::ZeroAt(s_a + z, k as u32),
                    None => Horizon::ClearUntil(s_a + window),
                };
                first.filter(|(z, _)| *z <= h)
            }
        };
        let unmarked = self.state.statistics_mark == StatisticsMark::Settled;
        if self.options.track_statistics && unmarked {
            // Y_b is constant: ∫Y_b and ∫Y_b² are added where the stick ends (or read).
            self.state.statistics_mark = StatisticsMark::Stick { time: t_a };
        }
        match first {
            None => Piece::ToEnd,
            Some((s, k)) => {
                let t = t_a + s;
                self.state.time = t;
                let dir = guards.exit[k].unwrap_or_else(|| self.exit_direction(y, t));
                Piece::Event(self.switch(EventKind::StickExit, Mode::Slide(dir), t, y))
            }
        }
    }
}
