"""The solver benchmark's references, timed on this machine beside the native solver: the same
10 s at A = 15 mm, f = 7 Hz (Table 1, 1 ms output grid) integrated

- piecewise-exactly in NumPy/SciPy: each mode's closed form, events by sampling the velocity
  (or the stick guards) every 0.1 ms and refining the first sign change with brentq to 1e-15 s;
- with scipy's LSODA (solve_ivp, rtol 1e-12, atol 1e-15) and its event location, restarted at
  every mode switch.

Both use the paper's band rule (eqs 20-21) and the coefficients f, h, l the FMU reports for the
parameters (so all three integrate the same ODE); both are compared with the FMU's own grid
values (fmpy, 1 ms steps). `--native BENCH` (the `cargo bench --bench solver` binary) times the
native solver in turn with each reference run (its median over 51 runs each time), so that the
speed ratios are taken pair by pair and hold when the machine's speed drifts.
"""

import argparse
import math
import os
import statistics
import subprocess
import time

import fmpy
import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import fmudriver

FMU = str(fmudriver.fmu_path("FrictionWedge"))
STOP, DT = 10.0, 1e-3


class Case:
    """Ÿ_b + f Y_b = -h - l (g + Ÿ_s) per sliding direction, Ÿ_s = -A ν² cos νt."""

    def __init__(self, values):
        w0 = 2 * np.pi * values["natural_frequency"]
        self.g = values["gravity"]
        self.amp = values["excitation_amplitude"]
        self.nu = 2 * np.pi * values["excitation_frequency"]
        self.law = {
            d: (values[f"coefficient_f_{n}"] * w0**2, values[f"coefficient_h_{n}"] * self.g,
                values[f"coefficient_l_{n}"])
            for d, n in ((1, "up"), (-1, "down"))
        }

    def forcing(self, d, t):
        f, h, l = self.law[d]
        return -h - l * self.g + l * self.amp * self.nu**2 * np.cos(self.nu * t)

    def rest_acceleration(self, d, y, t):
        return self.forcing(d, t) - self.law[d][0] * y

    def band(self, y, t):
        """The mode at rest: +1/-1 slide up/down, 0 stick."""
        up = self.rest_acceleration(1, y, t) > 0
        down = self.rest_acceleration(-1, y, t) < 0
        if up and down:
            return 1 if abs(self.rest_acceleration(1, y, t)) >= abs(self.rest_acceleration(-1, y, t)) else -1
        return 1 if up else -1 if down else 0


def first_sign_change(vec, scalar, t0, t_max, spacing=5e-4):
    """First t in (t0, t_max] with fun(t) <= 0 (fun > 0 just after t0): the first sign change
    of samples every `spacing` (`vec` evaluates an array), refined by brentq on `scalar`."""
    ts = t0 + spacing * np.arange(1, int((t_max - t0) / spacing) + 2)
    ts[-1] = min(ts[-1], t_max)
    idx = np.flatnonzero(vec(ts) <= 0.0)
    if idx.size == 0:
        return None
    k = idx[0]
    lo = ts[k - 1] if k > 0 else t0 + 1e-12
    return brentq(scalar, lo, ts[k], xtol=1e-15, rtol=4 * np.finfo(float).eps)


def stick_exit(alpha, beta, nu, t0, t_max):
    """First t in (t0, t_max] with alpha + beta cos(nu t) <= 0, in closed form (None: none)."""
    if beta == 0.0 or abs(alpha) >= abs(beta):
        return None if alpha > 0.0 else t0
    r = abs(beta)
    phase0 = 0.0 if beta > 0 else math.pi
    # alpha + r cos(nu t - phase0) = 0 at nu t - phase0 = ±acos(-alpha/r) + 2 pi n.
    theta = math.acos(-alpha / r)
    best = None
    for root in (theta, 2 * math.pi - theta):
        n = math.ceil((nu * t0 - phase0 - root) / (2 * math.pi))
        t = (root + phase0 + 2 * math.pi * n) / nu
        if t <= t0:
            t += 2 * math.pi / nu
        # falling through zero: the derivative -r nu sin(...) < 0
        if math.sin(nu * t - phase0) > 0 and (best is None or t < best):
            best = t
    return best if best is not None and best <= t_max else None


def piecewise_exact(case):
    grid = DT * np.arange(1, round(STOP / DT) + 1)
    out = np.empty_like(grid)
    t, y, v = 0.0, 0.0, 0.0
    mode = case.band(y, t)
    nu, amp = case.nu, case.amp
    filled = 0
    while t < STOP:
        horizon = min(t + 0.2, STOP)
        if mode != 0:
            f, h, l = case.law[mode]
            w = math.sqrt(f)
            yc = (-h - l * case.g) / f
            k = l * amp * nu**2 / (f - nu**2)
            p = y - yc - k * math.cos(nu * t)
            q = (v + k * nu * math.sin(nu * t)) / w
            t_a, sg = t, mode

            def pos(s, p=p, q=q, w=w, k=k, yc=yc, t_a=t_a):
                return p * np.cos(w * (s - t_a)) + q * np.sin(w * (s - t_a)) + k * np.cos(nu * s) + yc

            def guard_vec(s, p=p, q=q, w=w, k=k, t_a=t_a, sg=sg):
                return sg * (w * (q * np.cos(w * (s - t_a)) - p * np.sin(w * (s - t_a))) - k * nu * np.sin(nu * s))

            def guard(s, p=p, q=q, w=w, k=k, t_a=t_a, sg=sg):
                return sg * (w * (q * math.cos(w * (s - t_a)) - p * math.sin(w * (s - t_a)))
                             - k * nu * math.sin(nu * s))

            te = first_sign_change(guard_vec, guard, t, horizon)
        else:
            y_s = y
            # -a_up >= 0 and a_down >= 0 while stuck; a = -h - l g - f y + l A nu^2 cos(nu t).
            exits = []
            for d, sign in ((1, -1.0), (-1, 1.0)):
                f, h, l = case.law[d]
                exits.append(stick_exit(sign * (-h - l * case.g - f * y_s), sign * l * amp * nu**2, nu, t, horizon))
            te = min((e for e in exits if e is not None), default=None)

            def pos(s, y_s=y_s):
                return np.full(np.shape(s), y_s)
        end = te if te is not None else horizon
        n = np.searchsorted(grid, end, side="right")
        out[filled:n] = pos(grid[filled:n])
        filled = n
        if te is None:
            if mode != 0:
                y = float(pos(np.array(end)))
                v = sg * guard(end)
            t = end
            continue
        if mode != 0:
            y, v = float(pos(np.array(te))), 0.0
            mode = case.band(y, te)
        else:
            mode = 1 if exits[0] == te else -1
        t = te
    return grid, out


def lsoda(case):
    grid = DT * np.arange(1, round(STOP / DT) + 1)
    out = np.empty_like(grid)
    t, y, v = 0.0, 0.0, 0.0
    mode = case.band(y, t)
    filled = 0
    while t < STOP - 1e-15:
        if mode != 0:
            f = case.law[mode][0]
            d = mode

            def rhs(s, x, d=d, f=f):  # bound now: solve_ivp calls it within this pass
                return [x[1], case.forcing(d, s) - f * x[0]]

            def stop(s, x):
                return x[1]

            stop.terminal, stop.direction = True, -float(mode)
            events = [stop]
        else:
            y_s = y

            def rhs(s, x):
                return [0.0, 0.0]

            def up(s, x, y_s=y_s):
                return -case.rest_acceleration(1, y_s, s)

            def down(s, x, y_s=y_s):
                return case.rest_acceleration(-1, y_s, s)

            up.terminal = down.terminal = True
            up.direction = down.direction = -1.0
            events = [up, down]
        t_eval = grid[filled:]
        t_eval = t_eval[t_eval > t]
        sol = solve_ivp(rhs, (t, STOP), [y, v], method="LSODA", rtol=1e-12, atol=1e-15,
                        events=events, t_eval=t_eval, first_step=1e-9)
        n = filled + sol.t.size
        out[filled:n] = sol.y[0]
        filled = n
        hit = [k for k, te in enumerate(sol.t_events) if te.size]
        if not hit:
            break
        k = min(hit, key=lambda k: sol.t_events[k][0])
        t = float(sol.t_events[k][0])
        y = float(sol.y_events[k][0][0])
        v = 0.0
        mode = case.band(y, t) if mode != 0 else (1 if k == 0 else -1)
        # the restart skips a grid point that coincides with the event
        if filled < grid.size and grid[filled] <= t:
            out[filled] = y
            filled += 1
    return grid, out


def fmu_grid():
    names = ["bolster_displacement"]
    res = fmpy.simulate_fmu(FMU, stop_time=STOP, output_interval=DT, step_size=DT, output=names)
    t = res["time"]
    return t[1:], res["bolster_displacement"][1:]


def fmu_values():
    wanted = ["natural_frequency", "gravity", "excitation_amplitude", "excitation_frequency"]
    wanted += [f"coefficient_{c}_{d}" for c in "fhl" for d in ("up", "down")]
    res = fmpy.simulate_fmu(FMU, stop_time=DT, output_interval=DT, output=wanted)
    return {n: float(res[n][-1]) for n in wanted}


def native_ms(bench):
    """The native solver's median [ms] over 51 runs (one call of the bench binary)."""
    out = subprocess.run([bench], env={**os.environ, "SOLVER_BENCH_MEDIAN": "51"},
                         capture_output=True, text=True, check=True).stdout
    return float(out.strip().splitlines()[-1])


def timed(fun, runs, bench=None):
    """Median wall time [s] of `runs` calls, the last result, and (with `bench`) the median of
    the ratios to the native median measured right after each call."""
    walls, ratios = [], []
    result = None
    for _ in range(runs):
        t0 = time.perf_counter()
        result = fun()
        walls.append(time.perf_counter() - t0)
        if bench:
            ratios.append(walls[-1] * 1e3 / native_ms(bench))
    return statistics.median(walls), result, (statistics.median(ratios) if ratios else None)


def main():
    global FMU
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--native", help="the native solver bench binary, for paired speed ratios")
    ap.add_argument("--runs", type=int, default=11, help="runs of the piecewise-exact reference")
    ap.add_argument("--fmu", default=FMU, help="the FrictionWedge FMU (default: the built one)")
    args = ap.parse_args()
    FMU = args.fmu

    case = Case(fmu_values())
    t_fmu, y_fmu = fmu_grid()
    pw_s, (t_pw, y_pw), pw_ratio = timed(lambda: piecewise_exact(case), args.runs, args.native)
    ls_s, (t_ls, y_ls), ls_ratio = timed(lambda: lsoda(case), 3, args.native)
    scale = np.max(np.abs(y_fmu))
    for name, s, t_ref, y_ref, ratio in (
            ("piecewise-exact NumPy/SciPy", pw_s, t_pw, y_pw, pw_ratio),
            ("scipy LSODA with events (rtol 1e-12)", ls_s, t_ls, y_ls, ls_ratio)):
        assert np.allclose(t_ref, t_fmu, rtol=0, atol=1e-12), "grids differ"
        err = np.max(np.abs(y_ref - y_fmu))
        line = f"{name}: median {s*1e3:.1f} ms, max |Y_b - Y_b(FMU)| = {err:.2e} m ({err/scale:.1e} of max |Y_b|)"
        if ratio:
            line += f"; the native solver is {ratio:.0f}x faster (median of paired ratios)"
        print(line)


if __name__ == "__main__":
    main()
