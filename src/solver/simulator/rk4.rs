//! The paper's fixed-step RK4 (solver_method = 1).

use super::*;

impl Simulator {
    /// The paper's fixed RK4 step, 0.001 in τ = ω0 t [s].
    pub(super) fn rk4_step(&self) -> f64 {
        0.001 / self.params.natural_angular_frequency()
    }

    /// The paper's method: classical RK4 with a fixed step of 0.001 in τ = ω0 t; a mode switch
    /// when ẏ changes sign within a step, applied at its end (first order at events).
    pub(super) fn rk4_piece(&mut self, t_a: f64, t_b: f64) -> Piece {
        let dt = self.rk4_step();
        let steps = ((t_b - t_a) / dt).ceil().max(1.0) as u64;
        let h = (t_b - t_a) / steps as f64;
        for k in 0..steps {
            let t0 = t_a + k as f64 * h;
            let t1 = if k + 1 == steps {
                t_b
            } else {
                t_a + (k + 1) as f64 * h
            };
            let y0 = self.state.bolster_displacement;
            let dir = match self.state.mode {
                Mode::Slide(dir) => dir,
                Mode::Stick => match self.decide(y0, t0) {
                    Mode::Slide(dir) => {
                        self.state.time = t0;
                        return Piece::Event(self.switch(
                            EventKind::StickExit,
                            Mode::Slide(dir),
                            t0,
                            y0,
                        ));
                    }
                    Mode::Stick => {
                        if self.options.track_statistics {
                            self.state.integral_displacement += y0 * (t1 - t0);
                            self.state.integral_displacement_squared += y0 * y0 * (t1 - t0);
                        }
                        self.state.time = t1;
                        continue;
                    }
                },
            };
            let m = *self.coefficients.mode(dir);
            let (r, acc, force) = self.mode_forcing(dir, t0);
            let hk = t1 - t0;
            let f = |s: f64, y: f64| r.value(s) - m.f * y;
            let v0 = self.state.bolster_velocity;
            let k1 = (v0, f(0.0, y0));
            let k2 = (v0 + 0.5 * hk * k1.1, f(0.5 * hk, y0 + 0.5 * hk * k1.0));
            let k3 = (v0 + 0.5 * hk * k2.1, f(0.5 * hk, y0 + 0.5 * hk * k2.0));
            let k4 = (v0 + hk * k3.1, f(hk, y0 + hk * k3.0));
            let y1 = y0 + hk / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            let v1 = v0 + hk / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
            if self.options.track_statistics {
                let g = self.params.gravity;
                let law = m.friction_power_per_speed;
                let power = |s: f64, y: f64, v: f64| {
                    v.abs() * ModeCoefficients::eval(&law, y, g + acc.value(s), force.value(s))
                };
                self.state.friction_energy += 0.5 * hk * (power(0.0, y0, v0) + power(hk, y1, v1));
                self.state.integral_displacement += 0.5 * hk * (y0 + y1);
                self.state.integral_displacement_squared += 0.5 * hk * (y0 * y0 + y1 * y1);
            }
            self.state.bolster_displacement = y1;
            self.state.time = t1;
            self.state.fresh_start = false;
            if self.options.stop_at_contact_loss {
                // First order, like the method: checked at the end of each step.
                let q = self.params.gravity + acc.value(hk);
                let fe = force.value(hk);
                let lost = [m.normal_side_frame, m.normal_bolster]
                    .iter()
                    .any(|law| ModeCoefficients::eval(law, y1, q, fe) < 0.0);
                if lost {
                    self.state.bolster_velocity = v1;
                    return Piece::ContactLost(t1);
                }
            }
            if dir.sign() * v1 > 0.0 {
                self.state.bolster_velocity = v1;
                continue;
            }
            self.state.bolster_velocity = 0.0;
            let to = self.decide(y1, t1);
            if to != Mode::Slide(dir) {
                return Piece::Event(self.switch(EventKind::VelocityZero, to, t1, y1));
            }
        }
        self.state.time = t_b;
        Piece::ToEnd
    }
}
