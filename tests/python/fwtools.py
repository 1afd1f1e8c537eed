"""The FrictionWedge instance of the test suite (``Slave``: scripts/fmudriver.py, the shared
driver of the FMUs, plus the ``logEvents`` parser), plus independent reference formulas
(Table 1 of Lyu et al. 2021, rigid-body mechanics).

Also a tiny command-line program for the cross-process FMU-state test:
``python fwtools.py continue UNZIPDIR BLOB T_HEX H N OUT``.
"""

from __future__ import annotations

import math
import re
import sys
from pathlib import Path

import numpy as np

# The shared FMU driver lives in scripts/ (also when this file runs as a program).
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))
import fmudriver  # noqa: E402
from fmudriver import FMICallException  # noqa: E402

__all__ = ["FMICallException", "Slave", "Reference", "SlidingLaw", "Slide", "PiecewiseExact",
           "first_root", "trace_hex", "DEFAULTS", "PAPER_COEFFICIENTS", "REAL_PARAMETERS",
           "FRICTIONLESS", "MODE_NAMES"]

#: Table 1 of Lyu et al. (2021), SI units: the documented defaults of the parameters.
DEFAULTS = {
    "wedge_mass": 0.17,
    "bolster_mass": 0.7,
    "wedge_spring_stiffness": 2550.6,
    "bolster_spring_stiffness": 5101.2,
    "wedge_angle": math.radians(37.5),
    "side_frame_angle": math.radians(4.0),
    "friction_coefficient_wedge_side_frame": 0.29,
    "friction_coefficient_wedge_bolster": 0.29,
    "wedge_spring_offset": -0.00346,
    "bolster_spring_offset": 0.00304,
    "gravity": 9.81,
    "excitation_amplitude": 0.015,
    "excitation_frequency": 7.0,
}

#: Nondimensional coefficients of eq (12) as printed in the paper (h and l labels swapped
#: there): the published, independent reference.
PAPER_COEFFICIENTS = {
    "coefficient_f_up": 1.1918,
    "coefficient_f_down": 1.3735,
    "coefficient_l_up": 1.0122,
    "coefficient_l_down": 1.0369,
    "coefficient_h_up": 0.7561,
    "coefficient_h_down": -0.5237,
}

#: Names of the Real parameters (causality parameter, type Real).
REAL_PARAMETERS = [
    "wedge_mass", "bolster_mass", "wedge_spring_stiffness", "bolster_spring_stiffness",
    "wedge_angle", "side_frame_angle", "friction_coefficient_wedge_side_frame",
    "friction_coefficient_wedge_bolster", "wedge_spring_offset", "bolster_spring_offset",
    "gravity", "initial_bolster_displacement", "initial_bolster_velocity",
    "excitation_amplitude", "excitation_frequency", "bolster_static_load",
]

FRICTIONLESS = {
    "friction_coefficient_wedge_side_frame": 0.0,
    "friction_coefficient_wedge_bolster": 0.0,
}


class Reference:
    """Rigid-body mechanics of bolster + two wedges with the kinematic constraints
    Y_w = Gamma Y_b, X_w = tan(gamma) Y_w, derived here independently of the FMU.

    Frictionless, the constraint forces do no work and the system is conservative with
    one coordinate Y_b: kinetic energy 1/2 m0 Yb'^2 with
    m0 = M_b + 2 M_w Gamma^2 / cos^2(gamma) and potential
    V(Y_b) = K_w (Gamma Y_b + Y_w0)^2 + 1/2 K_b (Y_b + Y_b0)^2 + (M_b + 2 M_w Gamma) q Y_b - F Y_b
    (q = g + side-frame acceleration, F the external force on the bolster, + up).
    """

    def __init__(self, **overrides):
        p = dict(DEFAULTS)
        p.update(overrides)
        self.p = p
        ta = math.tan(p["wedge_angle"])
        self.gamma = ta / (ta + math.tan(p["side_frame_angle"]))
        G = self.gamma
        Mb, Mw = p["bolster_mass"], p["wedge_mass"]
        Kb, Kw = p["bolster_spring_stiffness"], p["wedge_spring_stiffness"]
        self.total_mass = Mb + 2 * Mw
        self.m0 = Mb + 2 * Mw * G * G / math.cos(p["side_frame_angle"]) ** 2
        self.stiffness = Kb + 2 * Kw * G * G
        self.gravity_mass = Mb + 2 * Mw * G  # generalised mass of the (apparent) gravity
        self.omega = math.sqrt(self.stiffness / self.m0)  # frictionless natural frequency
        self.omega0 = math.sqrt(Kb / Mb)  # eq 9

    def equilibrium(self, force=0.0, base_acceleration=0.0):
        """Frictionless static equilibrium dV/dY_b = 0 [m]."""
        p, G = self.p, self.gamma
        q = p["gravity"] + base_acceleration
        return (force - self.gravity_mass * q - p["bolster_spring_stiffness"]
                * p["bolster_spring_offset"] - 2 * p["wedge_spring_stiffness"] * G
                * p["wedge_spring_offset"]) / self.stiffness

    def potential(self, y, force=0.0):
        p, G = self.p, self.gamma
        return (p["wedge_spring_stiffness"] * (G * y + p["wedge_spring_offset"]) ** 2
                + 0.5 * p["bolster_spring_stiffness"] * (y + p["bolster_spring_offset"]) ** 2
                + self.gravity_mass * p["gravity"] * y - force * y)

    def frictionless_coefficients(self):
        """Nondimensional f, h, l of eq (12) without friction (both modes equal)."""
        p, G = self.p, self.gamma
        f = self.stiffness / self.m0 / self.omega0 ** 2
        h = (p["bolster_spring_stiffness"] * p["bolster_spring_offset"]
             + 2 * G * p["wedge_spring_stiffness"] * p["wedge_spring_offset"]) \
            / (self.m0 * p["gravity"])
        l = self.gravity_mass / self.m0
        return f, h, l

    def sliding_law(self, direction):
        """The sliding law of the mode with sgn(dY_b/dt) = ``direction`` (+1 up, -1 down),
        written here from the closed form printed in docs/model.md §2 (eq 4a corrected, 4b,
        7b, the denominator of eq 6), with Coulomb friction opposing the actual sliding
        (docs/model.md §1): Y_b'' = -f Y_b - h - l q + e F (physical units, q = g + Y_s'').
        The normal forces per wedge follow from the corrected eq 3; see SlidingLaw."""
        return SlidingLaw(self, direction)

    def side_frame_force(self, bolster_acceleration, base_acceleration, force=0.0):
        """Newton for the whole suspension, vertical: the force on the side frame (+ down)."""
        p, G = self.p, self.gamma
        ab, a_s = np.asarray(bolster_acceleration), np.asarray(base_acceleration)
        return (self.total_mass * p["gravity"] - force + p["bolster_mass"] * (ab + a_s)
                + 2 * p["wedge_mass"] * (G * ab + a_s))


class SlidingLaw:
    """One sliding mode of the half model, from the closed form of docs/model.md §2:

    r = (sin g + mu_s cos g)/(cos g - mu_s sin g), R_wb = r (cos a - mu_b sin a) + sin a
    + mu_b cos a, rho = (sin a + mu_b cos a)/R_wb, kappa = 1 + r tan g,
    m_eff = M_b + 2 rho M_w Gamma kappa, f = (K_b + 2 rho K_w Gamma)/m_eff,
    h = (K_b Y_b0 + 2 rho K_w Y_w0)/m_eff, l = (M_b + 2 rho M_w)/m_eff, e = 1/m_eff,

    with mu_s = lambda_s mu_ws, mu_b = lambda_b mu_wb, lambda_s = direction and
    lambda_b = lambda_s sgn(Gamma - 1) (a = alpha, g = gamma). ``balance_residuals`` checks
    the result against the three force balances of docs/model.md §2 written out again."""

    def __init__(self, ref: Reference, direction: int):
        p = ref.p
        self.direction = direction
        self.p = p
        G = ref.gamma
        al, ga = p["wedge_angle"], p["side_frame_angle"]
        ls = float(direction)
        lb = ls * math.copysign(1.0, G - 1.0)
        self.mu_s = ls * p["friction_coefficient_wedge_side_frame"]
        self.mu_b = lb * p["friction_coefficient_wedge_bolster"]
        r = (math.sin(ga) + self.mu_s * math.cos(ga)) / (math.cos(ga) - self.mu_s * math.sin(ga))
        self.r_wb = (r * (math.cos(al) - self.mu_b * math.sin(al)) + math.sin(al)
                     + self.mu_b * math.cos(al))
        rho = (math.sin(al) + self.mu_b * math.cos(al)) / self.r_wb
        self.kappa = 1.0 + r * math.tan(ga)
        Mb, Mw = p["bolster_mass"], p["wedge_mass"]
        Kb, Kw = p["bolster_spring_stiffness"], p["wedge_spring_stiffness"]
        m = Mb + 2 * rho * Mw * G * self.kappa
        self.gamma = G
        self.f = (Kb + 2 * rho * Kw * G) / m
        self.h = (Kb * p["bolster_spring_offset"] + 2 * rho * Kw * p["wedge_spring_offset"]) / m
        self.l = (Mb + 2 * rho * Mw) / m
        self.e = 1.0 / m

    def nondimensional(self, omega0):
        """(f~, h~, l) of eq (12): f/omega0^2, h/g, l (the FMU's coefficient_* outputs)."""
        return self.f / omega0 ** 2, self.h / self.p["gravity"], self.l

    def acceleration(self, y, q, force=0.0):
        return -self.f * y - self.h - self.l * q + self.e * force

    def normal_forces(self, y, acceleration, q):
        """(N_s, N_b) per wedge while sliding (corrected eq 3 and the wedge x balance)."""
        p, G = self.p, self.gamma
        al, ga = p["wedge_angle"], p["side_frame_angle"]
        Mw, Kw = p["wedge_mass"], p["wedge_spring_stiffness"]
        nb = -(Kw * (G * y + p["wedge_spring_offset"])
               + Mw * (G * self.kappa * acceleration + q)) / self.r_wb
        ns = ((Mw * math.tan(ga) * G * acceleration
               + nb * (math.cos(al) - self.mu_b * math.sin(al)))
              / (math.cos(ga) - self.mu_s * math.sin(ga)))
        return ns, nb

    def balance_residuals(self, y, q, force=0.0):
        """The three balances of docs/model.md §2 (wedge x, wedge y, half bolster y) at the
        law's acceleration and normal forces: all zero to rounding if the law is right."""
        p, G = self.p, self.gamma
        al, ga = p["wedge_angle"], p["side_frame_angle"]
        Mw, Mb = p["wedge_mass"], p["bolster_mass"]
        Kw, Kb = p["wedge_spring_stiffness"], p["bolster_spring_stiffness"]
        a = self.acceleration(y, q, force)
        ns, nb = self.normal_forces(y, a, q)
        mus, mub = self.mu_s, self.mu_b
        wx = (ns * (math.cos(ga) - mus * math.sin(ga)) + nb * (-math.cos(al) + mub * math.sin(al))
              - Mw * math.tan(ga) * G * a)
        wy = (ns * (-math.sin(ga) - mus * math.cos(ga)) + nb * (-math.sin(al) - mub * math.cos(al))
              - Kw * (G * y + p["wedge_spring_offset"]) - Mw * (G * a + q))
        by = (nb * (math.sin(al) + mub * math.cos(al)) - Kb / 2 * (y + p["bolster_spring_offset"])
              - Mb / 2 * (a + q) + force / 2)
        return wx, wy, by


MODE_NAMES = {1: "slide up", -1: "slide down", 0: "stick"}


class Slide:
    """Closed form of one slide: Y'' + W^2 Y = P + Q cos(nu t) from (t0, y0, v0), W^2 = f,
    Y = P/W^2 + C cos(nu t) + a1 cos(W s) + b1 sin(W s), s = t - t0, C = Q/(W^2 - nu^2)."""

    def __init__(self, law: SlidingLaw, P, Q, nu, t0, y0, v0):
        self.law, self.t0 = law, t0
        self.W = math.sqrt(law.f)
        self.nu = nu
        w2 = law.f
        if Q != 0.0:
            assert abs(w2 - nu * nu) > 1e-2 * w2, "too close to resonance for this closed form"
            self.C = Q / (w2 - nu * nu)
        else:
            self.C = 0.0
        self.P = P / w2
        self.a1 = y0 - self.P - self.C * math.cos(nu * t0)
        self.b1 = (v0 + self.C * nu * math.sin(nu * t0)) / self.W

    def y(self, t):
        s = t - self.t0
        return (self.P + self.C * np.cos(self.nu * t) + self.a1 * np.cos(self.W * s)
                + self.b1 * np.sin(self.W * s))

    def v(self, t):
        s, W = t - self.t0, self.W
        return (-self.C * self.nu * np.sin(self.nu * t) - self.a1 * W * np.sin(W * s)
                + self.b1 * W * np.cos(W * s))

    def a(self, t):
        s, W = t - self.t0, self.W
        return (-self.C * self.nu ** 2 * np.cos(self.nu * t) - W * W * (
            self.a1 * np.cos(W * s) + self.b1 * np.sin(W * s)))

    def integral(self, ta, tb):
        """The integral of Y over [ta, tb]."""
        W, nu = self.W, self.nu
        sa, sb = ta - self.t0, tb - self.t0
        out = self.P * (tb - ta) + (self.a1 * (math.sin(W * sb) - math.sin(W * sa))
                                    - self.b1 * (math.cos(W * sb) - math.cos(W * sa))) / W
        if self.C:
            out += self.C * (math.sin(nu * tb) - math.sin(nu * ta)) / nu
        return out


def first_root(fun, dfun, t0, t_end, spacing):
    """First t in (t0, t_end] where ``fun`` (vectorized, > 0 just after t0) reaches <= 0:
    the first sign change on a grid of ``spacing`` from t0, brentq on that cell, then Newton
    steps with ``dfun`` kept inside the cell. None when there is none on the grid."""
    from scipy.optimize import brentq

    def scalar(x):
        return float(fun(np.array([x]))[0])

    ts = np.append(t0 + spacing * np.arange(1, int((t_end - t0) / spacing) + 1), t_end)
    bad = np.flatnonzero(fun(ts) <= 0.0)
    if bad.size == 0:
        return None
    k = bad[0]
    lo, hi = (ts[k - 1] if k > 0 else t0 + 1e-3 * spacing), ts[k]
    t = brentq(scalar, lo, hi, xtol=1e-16, rtol=4 * np.finfo(float).eps, maxiter=200)
    for _ in range(3):  # brentq stops at 4 eps relative; Newton reaches rounding
        d = float(dfun(np.array([t]))[0])
        tn = t - scalar(t) / d if d else t
        if not lo < tn <= hi:
            break
        t = tn
    return t


class PiecewiseExact:
    """The paper's stick-slip model integrated piece by piece in closed form, written here
    from docs/model.md (§2 sliding laws, §6 band rule), independently of the FMU's code.

    Side-frame acceleration Y_s'' = a0 - A nu^2 cos(nu t) (the internal excitation
    A cos(nu t) with a0 = 0, or constant inputs with A = 0) and a constant external force F.
    In a slide of direction d: Y'' + f_d Y = -h_d - l_d (g + Y_s'') + e_d F; the slide ends at
    the first velocity zero, located on the closed form (grid, brentq, Newton). At rest the
    band rule decides: slide up if a+ > 0, down if a- < 0 (both: the larger |a|), else stick;
    a stick ends where a+ or a- (harmonic in t at the frozen Y) crosses zero, in closed
    form with arccos. Contact loss is not modelled (use cases where contact holds)."""

    def __init__(self, ref: Reference, amplitude=0.0, frequency=0.0, base_acceleration=0.0,
                 force=0.0):
        self.ref = ref
        self.laws = {d: ref.sliding_law(d) for d in (1, -1)}
        self.nu = 2 * math.pi * frequency
        q0 = ref.p["gravity"] + base_acceleration
        self.P = {d: -law.h - law.l * q0 + law.e * force for d, law in self.laws.items()}
        self.Q = {d: law.l * amplitude * self.nu ** 2 for d, law in self.laws.items()}

    def rest_acceleration(self, d, y, t):
        return self.P[d] + self.Q[d] * math.cos(self.nu * t) - self.laws[d].f * y

    def decide(self, y, t):
        up, down = self.rest_acceleration(1, y, t), self.rest_acceleration(-1, y, t)
        if up > 0 and down < 0:
            return 1 if abs(up) >= abs(down) else -1
        return 1 if up > 0 else -1 if down < 0 else 0

    def slide(self, d, t0, y0, v0=0.0):
        return Slide(self.laws[d], self.P[d], self.Q[d], self.nu, t0, y0, v0)

    def stick_exit(self, y, t0):
        """(time, direction) of the first exit after t0 from a stick at y, or None."""
        best = None
        for d in (1, -1):
            # exit when d * (alpha + beta cos(nu t)) turns positive
            alpha = d * (self.P[d] - self.laws[d].f * y)
            beta = d * self.Q[d]
            if beta == 0.0 or abs(alpha) >= abs(beta):
                continue  # constant sign (at the start of a stick: not positive)
            phi = -math.copysign(1.0, beta) * math.acos(-alpha / beta)  # rising crossing
            k = math.ceil((self.nu * t0 - phi) / (2 * math.pi))
            t = (phi + 2 * math.pi * k) / self.nu
            while t <= t0:
                k += 1
                t = (phi + 2 * math.pi * k) / self.nu
            if best is None or t < best[0]:
                best = (t, d)
        return best

    def run(self, t_end, y0, v0=0.0, t0=0.0):
        """Pieces (mode, t_start, t_stop, Slide or frozen y) and events (t, from, to, kind, y)
        from (t0, y0, v0) to t_end; modes are the FMU's names ("slide up", "stick", ...)."""
        pieces, events = [], []
        mode = 1 if v0 > 0 else -1 if v0 < 0 else self.decide(y0, t0)
        t, y, v = t0, y0, v0
        while t < t_end:
            if mode == 0:
                exit_ = self.stick_exit(y, t)
                if exit_ is None or exit_[0] > t_end:
                    pieces.append((0, t, t_end, y))
                    break
                te, d = exit_
                pieces.append((0, t, te, y))
                events.append((te, MODE_NAMES[0], MODE_NAMES[d], "StickExit", y))
                t, v, mode = te, 0.0, d
                continue
            seg = self.slide(mode, t, y, v)
            W = seg.W
            spacing = min(math.pi / W, math.pi / self.nu if self.nu else math.inf) / 200
            d = mode
            tz = first_root(lambda ts, s=seg, d=d: d * s.v(ts),
                            lambda ts, s=seg, d=d: d * s.a(ts), t, t_end, spacing)
            if tz is None:
                pieces.append((mode, t, t_end, seg))
                break
            pieces.append((mode, t, tz, seg))
            yz = float(seg.y(np.array([tz]))[0])
            nxt = self.decide(yz, tz)
            events.append((tz, MODE_NAMES[mode], MODE_NAMES[nxt], "VelocityZero", yz))
            t, y, v, mode = tz, yz, 0.0, nxt
        return pieces, events

    @staticmethod
    def _piece_at(pieces, t):
        for p in pieces:
            if p[1] <= t < p[2] or (t == p[2] and p is pieces[-1]):
                return p
        raise ValueError(f"t = {t} outside the pieces")

    def displacement(self, pieces, times):
        out = []
        for t in np.atleast_1d(times):
            mode, _, _, x = self._piece_at(pieces, t)
            out.append(x if mode == 0 else float(x.y(np.array([t]))[0]))
        return np.array(out)

    def sticking(self, pieces, times):
        return np.array([self._piece_at(pieces, t)[0] == 0 for t in np.atleast_1d(times)])

    @staticmethod
    def mean_and_stick_time(pieces, ta, tb):
        """Time mean of Y_b over [ta, tb] (exact integrals) and the time spent stuck."""
        total, stuck = 0.0, 0.0
        for mode, t0, t1, x in pieces:
            lo, hi = max(t0, ta), min(t1, tb)
            if hi <= lo:
                continue
            if mode == 0:
                total += x * (hi - lo)
                stuck += hi - lo
            else:
                total += x.integral(lo, hi)
        return total / (tb - ta), stuck


_EVENT = re.compile(r"t = (\S+) s: (slide up|slide down|stick) -> (slide up|slide down|stick) "
                    r"\((\w+)\) at bolster_displacement = (\S+) m")


class Slave(fmudriver.Slave):
    """One FrictionWedge instance (:class:`fmudriver.Slave`: name-based access, a
    message-capturing logger, a clock) that also parses the ``logEvents`` messages."""

    def __init__(self, unzipdir, model_description=None, name="fw", **kwargs):
        super().__init__(unzipdir, model_description, name=name, **kwargs)

    def events(self):
        """The ``logEvents`` messages (``describe`` in src/fmu/mod.rs: "t = <15 decimals> s:
        <from> -> <to> (<kind>) at bolster_displacement = <10 digits> m") parsed into
        tuples (time, from, to, kind, bolster_displacement); needs logEvents switched on."""
        out = []
        for _, category, text in self.messages:
            if category == "logEvents":
                m = _EVENT.fullmatch(text)
                assert m, f"unexpected event message {text!r}"
                t, a, b, kind, y = m.groups()
                out.append((float(t), a, b, kind, float(y)))
        return out


TRACE = ["bolster_displacement", "bolster_velocity", "friction_energy", "force_on_side_frame"]


def trace_hex(slave: Slave, t: float, h: float, n: int) -> list[str]:
    """Steps ``n`` times by ``h`` from ``t``; after each step a line of float.hex of TRACE."""
    lines = []
    for k in range(n):
        slave.fmu.doStep(t + k * h, h)
        vals = slave.fmu.getReal([slave.vr(x) for x in TRACE])
        lines.append(" ".join(float(x).hex() for x in vals))
    return lines


def _continue_main(unzipdir, blob_path, t_hex, h, n, out_path):
    s = Slave(unzipdir, name="second_process")
    blob = Path(blob_path).read_bytes()
    state = s.fmu.deSerializeFMUstate(blob)
    s.fmu.setFMUstate(state)
    s.fmu.freeFMUstate(state)
    lines = trace_hex(s, float.fromhex(t_hex), float(h), int(n))
    s.close()
    Path(out_path).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    if len(sys.argv) == 8 and sys.argv[1] == "continue":
        _continue_main(*sys.argv[2:])
    else:
        sys.exit("usage: fwtools.py continue UNZIPDIR BLOB T_HEX H N OUT")
