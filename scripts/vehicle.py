"""Vehicle-level co-simulation of a loaded freight wagon: one CarBody FMU, four FrictionWedge
FMUs (two bogies x two side frames) and one TrackIrregularity FMU, coupled by a master of
ours on fmpy's FMU2Slave (scripts/fmudriver.py), or packed as an SSP for fmpy.ssp.

Wiring (all + up, SI; see docs/vehicle.md):
  track  -> fw[k]: side_frame_displacement / _velocity / _acceleration (+ exact derivatives of
                   the acceleration, orders 1..3, as input derivatives)
  fw[k]  -> car:   <side>_bolster_displacement / _velocity <- bolster_absolute_displacement / _velocity
  car    -> fw[k]: bolster_external_force <- <front|rear>_bolster_force_per_side
                   (the deviation from the static load; bolster_static_load = M_c g / 4)

Masters (all fixed step h):
  jacobi        all FMUs step in parallel from the values at t_k (zero-order hold)
  jacobi-ext    as jacobi, plus first-order extrapolation through input derivatives
  gauss-seidel  the wedges step first (force extrapolated), then the car body with the wedges'
                motion over the step as cubic Hermite input polynomials
  iterative     as gauss-seidel, then the force over the step is rebuilt as a cubic Hermite
                from its values and slopes at both ends; the step is rolled back with
                fmi2GetFMUstate / fmi2SetFMUstate and repeated until the force at t_k+1
                changes by less than `tolerance` (relative to the static load)
"""

from __future__ import annotations

import math
import os
import time as wallclock
from dataclasses import dataclass, field

import numpy as np

import fmudriver
from fmudriver import FMICallException

ROOT = str(fmudriver.ROOT)
FMU_DIR = str(fmudriver.FMU_DIR)
SIDES = ("front_left", "front_right", "rear_left", "rear_right")
SHORT = ("FL", "FR", "RL", "RR")
MASTERS = ("jacobi", "jacobi-ext", "gauss-seidel", "iterative")
G = 9.81
#: A bolster this far from its equilibrium [m] means the coupling has diverged.
DIVERGED = 1.0

# -- the loaded wagon (sources in docs/vehicle.md) ---------------------------------------------

#: Car body and center plates (Baruffaldi, mbsim-wagons, input2.in / system.cpp).
CAR_BODY = {
    "car_body_mass": 138_547.5,
    "car_body_pitch_inertia": 942_567.5,
    "bogie_half_spacing": 2.705,
    "center_plate_stiffness": 875.634e6,
    "center_plate_damping": 0.0,
    "gravity": G,
}

#: One side frame's suspension: half the bolster, two wedges (barbertruck.cpp; friction: Lyu).
SUSPENSION = {
    "wedge_mass": 12.0,
    "bolster_mass": 911.0 / 2,
    "wedge_spring_stiffness": 393_046.0,
    "bolster_spring_stiffness": 7 * 572_410.86,
    "wedge_angle": math.radians(36.3),
    "side_frame_angle": math.radians(1.0),
    "friction_coefficient_wedge_side_frame": 0.29,
    "friction_coefficient_wedge_bolster": 0.29,
    "gravity": G,
}

#: Track: FRA class 4 at 60 km/h, 1-100 m (axle layout from the same wagon).
TRACK = {
    "speed": 60.0 / 3.6,
    "bogie_half_spacing": 2.705,
    "half_wheelbase": 1.828 / 2,
    "shortest_wavelength": 1.0,
    "longest_wavelength": 100.0,
    "fade_in_distance": 20.0,
    "track_class": 4,
    "seed": 1,
    "component_count": 512,
}


def gamma_ratio(p: dict) -> float:
    """Wedge-to-bolster displacement ratio tan(a) / (tan(a) + tan(g)) (constraints 1a, 1b)."""
    ta = math.tan(p["wedge_angle"])
    return ta / (ta + math.tan(p["side_frame_angle"]))


def loaded_suspension(car: dict = CAR_BODY, susp: dict = SUSPENSION) -> dict:
    """FrictionWedge parameters of one side frame under a quarter of the car body, with the
    spring offsets chosen so that Y_b = 0 is the frictionless static equilibrium: both spring
    groups compressed from their free state by the same bolster travel delta (wedge springs by
    Gamma delta), delta = (L + (M_b + 2 Gamma M_w) g) / (K_b + 2 Gamma^2 K_w)."""
    p = dict(susp)
    load = car["car_body_mass"] * car["gravity"] / 4
    gam = gamma_ratio(p)
    delta = (load + (p["bolster_mass"] + 2 * gam * p["wedge_mass"]) * p["gravity"]) / (
        p["bolster_spring_stiffness"] + 2 * gam ** 2 * p["wedge_spring_stiffness"])
    p.update(bolster_spring_offset=-delta, wedge_spring_offset=-gam * delta,
             bolster_static_load=load, excitation_source=1)
    return p


def total_weight(car: dict = CAR_BODY, susp: dict = SUSPENSION) -> float:
    """Weight carried by the four side frames [N]: car body, two bolsters, eight wedges."""
    return (car["car_body_mass"] + 4 * (susp["bolster_mass"] + 2 * susp["wedge_mass"])) * G


# -- FMU plumbing -------------------------------------------------------------------------------

def extracted(fmu_dir: str = FMU_DIR) -> dict:
    """Extracts the three FMUs once; returns {id: fmudriver.ExtractedFMU}."""
    return {ident: fmudriver.extract(os.path.join(fmu_dir, ident + ".fmu"))
            for ident in ("FrictionWedge", "CarBody", "TrackIrregularity")}


def unit(fmus: dict, ident: str, name: str) -> fmudriver.Slave:
    """A new instance of FMU ``ident`` of ``fmus`` (see extracted); its log messages are
    printed as fmpy's default logger prints them."""
    return fmus[ident].instantiate(name, log="print")


def hermite(y0, d0, y1, d1, h):
    """Derivatives 1..3 at the start of the cubic through (y0, d0) and (y1, d1) over h."""
    a2 = (3 * (y1 - y0) / h - 2 * d0 - d1) / h
    a3 = (2 * (y0 - y1) / h + d0 + d1) / (h * h)
    return d0, 2 * a2, 6 * a3


@dataclass
class Result:
    """Recorded signals (one row per communication point) and cost figures."""
    master: str
    step: float
    columns: dict = field(default_factory=dict)
    wall_time: float = 0.0
    do_steps: int = 0
    iterations: list = field(default_factory=list)
    #: Time at which the run was stopped because the coupling diverged (None: it did not).
    diverged_at: float | None = None

    def __getitem__(self, k):
        return self.columns[k]


RECORD_FW = ["bolster_displacement", "bolster_velocity", "bolster_acceleration",
             "excitation_displacement", "excitation_velocity", "excitation_acceleration",
             "bolster_absolute_displacement", "bolster_absolute_velocity",
             "force_on_side_frame", "bolster_external_force", "friction_energy",
             "normal_force_wedge_side_frame", "normal_force_wedge_bolster"]
RECORD_FW_INT = ["stick_count", "sliding_direction"]
RECORD_CB = ["bounce_displacement", "bounce_velocity", "bounce_acceleration", "pitch_angle",
             "pitch_velocity", "pitch_acceleration", "front_acceleration", "rear_acceleration",
             "front_center_plate_force", "rear_center_plate_force", "kinetic_energy",
             "potential_energy", "center_plate_work", "damping_energy"]


class Wagon:
    """The six FMU instances of the wagon, wired as in the module docstring."""

    def __init__(self, fmus=None, car: dict = CAR_BODY, susp: dict = SUSPENSION,
                 track: dict = TRACK, contact_loss_action: int = 0):
        self.fmus = fmus or extracted()
        self.car, self.track_params = dict(car), dict(track)
        self.susp = loaded_suspension(self.car, susp)
        self.susp["contact_loss_action"] = contact_loss_action
        self.fw = [unit(self.fmus, "FrictionWedge", "fw" + s) for s in SHORT]
        self.cb = unit(self.fmus, "CarBody", "cb")
        self.tr = unit(self.fmus, "TrackIrregularity", "track")
        for u in self.fw:
            u.init(**self.susp)
        self.cb.init(**self.car)
        self.tr.init(**self.track_params)
        self._prepare_refs()

    def _prepare_refs(self):
        tr = self.tr
        self.tr_values = [tr.vrs([f"{s}_side_frame_{q}" for q in
                                  ("displacement", "velocity", "acceleration")]) for s in SIDES]
        fw = self.fw[0]
        self.fw_in = fw.vrs(["side_frame_displacement", "side_frame_velocity",
                             "side_frame_acceleration", "bolster_external_force"])
        self.fw_abs = fw.vrs(["bolster_absolute_displacement", "bolster_absolute_velocity",
                              "bolster_absolute_acceleration"])
        self.fw_rec = fw.vrs(RECORD_FW)
        self.fw_rec_int = fw.vrs(RECORD_FW_INT)
        self.cb_in = [self.cb.vrs([f"{s}_bolster_displacement", f"{s}_bolster_velocity"])
                      for s in SIDES]
        self.cb_force = self.cb.vrs(["front_bolster_force_per_side",
                                     "rear_bolster_force_per_side"])
        self.cb_body = self.cb.vrs(["bounce_velocity", "pitch_velocity"])
        self.cb_rec = self.cb.vrs(RECORD_CB)

    def free(self):
        for u in self.fw + [self.cb, self.tr]:
            u.close()

    # -- exchange pieces ----------------------------------------------------------------------

    def track_jets(self):
        """Per side frame: [y, v, a] and the acceleration's derivatives 1..3."""
        tr = self.tr.fmu
        vals = tr.getReal([r for refs in self.tr_values for r in refs])
        acc = [refs[2] for refs in self.tr_values]
        ders = tr.getRealOutputDerivatives(acc * 3, [1] * 4 + [2] * 4 + [3] * 4)
        return [(vals[3 * k:3 * k + 3], [ders[k], ders[4 + k], ders[8 + k]]) for k in range(4)]

    def set_track(self, jets):
        for u, (v, d) in zip(self.fw, jets):
            u.fmu.setReal(self.fw_in[:3], list(v))
            acc = self.fw_in[2]
            u.fmu.setRealInputDerivatives([acc] * 3, [1, 2, 3], list(d))

    def bolster_motion(self):
        """Per side: absolute displacement, velocity, acceleration of the bolster end."""
        return [u.fmu.getReal(self.fw_abs) for u in self.fw]

    def set_car_inputs(self, motion, derivatives=None):
        """Car-body inputs from the bolster motion; `derivatives` per side: (d-derivs, v-derivs)."""
        refs, vals = [], []
        for k, m in enumerate(motion):
            refs += self.cb_in[k]
            vals += [m[0], m[1]]
        self.cb.fmu.setReal(refs, vals)
        if derivatives is not None:
            r, o, v = [], [], []
            for k, (dd, dv) in enumerate(derivatives):
                for slot, jet in ((0, dd), (1, dv)):
                    for order, x in enumerate(jet, 1):
                        r.append(self.cb_in[k][slot])
                        o.append(order)
                        v.append(x)
            self.cb.fmu.setRealInputDerivatives(r, o, v)

    def car_forces(self):
        return self.cb.fmu.getReal(self.cb_force)

    def force_slopes(self, motion):
        """d/dt of the per-side forces: -k/2 (v_center - (zd +- l thd)) (c = 0 exactly; with
        damping the acceleration term is left out)."""
        zd, thd = self.cb.fmu.getReal(self.cb_body)
        k, l = self.car["center_plate_stiffness"], self.car["bogie_half_spacing"]
        vf = 0.5 * (motion[0][1] + motion[1][1])
        vr = 0.5 * (motion[2][1] + motion[3][1])
        return [-0.5 * k * (vf - (zd + l * thd)), -0.5 * k * (vr - (zd - l * thd))]

    def set_forces(self, forces, derivatives=None):
        for k, u in enumerate(self.fw):
            f = forces[k // 2]
            u.fmu.setReal([self.fw_in[3]], [f])
            if derivatives is not None:
                d = derivatives[k // 2]
                u.fmu.setRealInputDerivatives([self.fw_in[3]] * len(d),
                                              list(range(1, len(d) + 1)), list(d))

    def record(self, t, columns):
        columns.setdefault("time", []).append(t)
        for k, u in enumerate(self.fw):
            for n, x in zip(RECORD_FW, u.fmu.getReal(self.fw_rec)):
                columns.setdefault(f"{SHORT[k]}.{n}", []).append(x)
            for n, x in zip(RECORD_FW_INT, u.fmu.getInteger(self.fw_rec_int)):
                columns.setdefault(f"{SHORT[k]}.{n}", []).append(x)
        for n, x in zip(RECORD_CB, self.cb.fmu.getReal(self.cb_rec)):
            columns.setdefault(f"car.{n}", []).append(x)

    def consistent_point(self):
        """Sets all inputs from the current outputs (track -> wedges -> car -> wedges):
        every output is then that of the coupled system at this instant."""
        jets = self.track_jets()
        self.set_track(jets)
        motion = self.bolster_motion()
        self.set_car_inputs(motion)
        forces = self.car_forces()
        self.set_forces(forces)
        return jets, motion, forces

    def step_all(self, t, h, units):
        for u in units:
            u.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    # -- masters ------------------------------------------------------------------------------

    def run(self, stop_time: float, h: float, master: str = "jacobi", tolerance: float = 1e-9,
            max_iterations: int = 20, progress=None) -> Result:
        if master not in MASTERS:
            raise ValueError(f"unknown master {master!r}: choose from {MASTERS}")
        res = Result(master=master, step=h)
        cols = res.columns
        n = int(round(stop_time / h))
        start = wallclock.perf_counter()
        load = self.car["car_body_mass"] * G / 2
        for i in range(n):
            t = i * h
            try:
                jets, motion, forces = self.consistent_point()
            except FMICallException:
                res.diverged_at = t
                break
            self.record(t, cols)
            if any(abs(m[0]) > DIVERGED for m in motion):
                res.diverged_at = t
                break
            if master == "jacobi":
                self.step_all(t, h, self.fw + [self.cb, self.tr])
                res.do_steps += 6
            elif master == "jacobi-ext":
                self.set_car_inputs(motion, [((m[1],), (m[2],)) for m in motion])
                self.set_forces(forces, [(s,) for s in self.force_slopes(motion)])
                self.step_all(t, h, self.fw + [self.cb, self.tr])
                res.do_steps += 6
            else:
                slopes = self.force_slopes(motion)
                self.set_forces(forces, [(x,) for x in slopes])
                self.step_all(t, h, [self.tr])
                res.do_steps += 1
                jets1 = self.track_jets()
                units = self.fw + [self.cb]
                # The FMU states hold the inputs just set: a restore brings them back too.
                saved = ([u.fmu.getFMUstate() for u in units] if master == "iterative"
                         else None)
                previous = None
                for it in range(max_iterations):
                    self.step_all(t, h, self.fw)
                    self.set_track(jets1)  # the side frames at t + h (next step's inputs)
                    m1 = self.bolster_motion()
                    ders = [(hermite(m0[0], m0[1], e[0], e[1], h),
                             hermite(m0[1], m0[2], e[1], e[2], h)) for m0, e in zip(motion, m1)]
                    self.set_car_inputs(motion, ders)
                    self.step_all(t, h, [self.cb])
                    res.do_steps += 5
                    if saved is None:
                        break
                    # The coupled force at t + h and its slope, from the end state.
                    self.set_car_inputs(m1)
                    f1 = self.car_forces()
                    s1 = self.force_slopes(m1)
                    change = (math.inf if previous is None else
                              max(abs(x - y) for x, y in zip(f1, previous)) / load)
                    previous = f1
                    if change < tolerance or it + 1 == max_iterations:
                        res.iterations.append(it + 1)
                        break
                    for u, st in zip(units, saved):
                        u.fmu.setFMUstate(st)
                    self.set_forces(forces, [hermite(f0, d0, fe, de, h)
                                             for f0, d0, fe, de in zip(forces, slopes, f1, s1)])
                if saved is not None:
                    for u, st in zip(units, saved):
                        u.fmu.freeFMUstate(st)
            if progress is not None:
                progress(i + 1, n)
        if res.diverged_at is None:
            self.consistent_point()
            self.record(n * h, cols)
        res.wall_time = wallclock.perf_counter() - start
        res.columns = {k: np.asarray(v) for k, v in cols.items()}
        return res


def simulate(stop_time: float, h: float, master: str = "jacobi", fmus=None, progress=None,
             track: dict = TRACK, car: dict = CAR_BODY, **kw) -> Result:
    """Builds a wagon, runs it, frees it."""
    w = Wagon(fmus=fmus, track=track, car=car)
    try:
        return w.run(stop_time, h, master, progress=progress, **kw)
    finally:
        w.free()
