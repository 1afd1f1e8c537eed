"""The vehicle-level companions (CarBody, TrackIrregularity FMUs) against closed forms, and the
coupled wagon (4 FrictionWedge + CarBody + track) against its force and energy balances."""

from __future__ import annotations

import math
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "scripts"))
import vehicle as v  # noqa: E402
import vehicle_ssp  # noqa: E402


@pytest.fixture(scope="module")
def fmus():
    return v.extracted()


def unit(fmus, ident, params, name="u"):
    return v.unit(fmus, ident, name).init(**params)


def getr(u, name):
    return u.fmu.getReal([u.vr(name)])[0]


# -- car body -------------------------------------------------------------------------------

def test_car_body_free_bounce_and_pitch_are_the_closed_form(fmus):
    """On bolsters held at 0, z0 and theta0 oscillate as z0 cos(w_b t), theta0 cos(w_p t),
    w_b^2 = 2k/M, w_p^2 = 2 k l^2 / J, with kinetic + potential energy constant."""
    p = dict(v.CAR_BODY, center_plate_stiffness=2.0e6, initial_bounce_displacement=0.01,
             initial_pitch_angle=0.002)
    u = unit(fmus, "CarBody", p)
    wb = math.sqrt(2 * 2.0e6 / p["car_body_mass"])
    wp = math.sqrt(2 * 2.0e6 * p["bogie_half_spacing"] ** 2 / p["car_body_pitch_inertia"])
    assert getr(u, "bounce_frequency") == pytest.approx(wb / (2 * math.pi), rel=1e-15)
    e0 = getr(u, "kinetic_energy") + getr(u, "potential_energy")
    h, worst, worst_e = 7e-3, 0.0, 0.0
    for i in range(1, 400):
        u.fmu.doStep(currentCommunicationPoint=(i - 1) * h, communicationStepSize=h)
        t = i * h
        worst = max(worst, abs(getr(u, "bounce_displacement") - 0.01 * math.cos(wb * t)),
                    abs(getr(u, "pitch_angle") - 0.002 * math.cos(wp * t)) * 3)
        worst_e = max(worst_e, abs(getr(u, "kinetic_energy") + getr(u, "potential_energy") - e0))
    print(f"\nmax deviation from the closed form {worst:.1e} m, energy drift {worst_e:.1e} J")
    assert worst < 1e-13
    assert worst_e < 1e-9 * abs(e0) + 1e-9


def test_car_body_energy_identity_with_polynomial_bolster_motion_and_damping(fmus):
    """Bolster ends moving as exact cubics in time (values and derivatives set every step):
    kinetic + potential energy change = center_plate_work - damping_energy to rounding, and
    the work equals an independent Simpson quadrature of sum F_i v_i."""
    p = dict(v.CAR_BODY, center_plate_damping=2.0e5, center_plate_stiffness=5.0e7)
    u = unit(fmus, "CarBody", p)
    coef = np.array([[0.0, 0.01, -0.2, 0.9], [0.0, -0.02, 0.1, 0.5],
                     [0.0, 0.015, 0.3, -1.2], [0.0, 0.005, -0.25, 0.4]])

    def motion(k, t):
        c = coef[k]
        return (c[0] + c[1] * t + c[2] * t * t + c[3] * t ** 3,
                c[1] + 2 * c[2] * t + 3 * c[3] * t * t, 2 * c[2] + 6 * c[3] * t, 6 * c[3])

    def set_inputs(t):
        refs, vals, dr, do, dv = [], [], [], [], []
        for k, s in enumerate(v.SIDES):
            y, yd, ydd, yddd = motion(k, t)
            rd, rv = u.vr(f"{s}_bolster_displacement"), u.vr(f"{s}_bolster_velocity")
            refs += [rd, rv]
            vals += [y, yd]
            dr += [rd] * 3 + [rv] * 2
            do += [1, 2, 3, 1, 2]
            dv += [yd, ydd, yddd, ydd, yddd]
        u.fmu.setReal(refs, vals)
        u.fmu.setRealInputDerivatives(dr, do, dv)

    def power():
        ff, fr = getr(u, "front_center_plate_force"), getr(u, "rear_center_plate_force")
        vel = [getr(u, f"{s}_bolster_velocity") for s in v.SIDES]
        return ff * 0.5 * (vel[0] + vel[1]) + fr * 0.5 * (vel[2] + vel[3])

    h, n = 1e-3, 500
    set_inputs(0.0)
    e0 = getr(u, "kinetic_energy") + getr(u, "potential_energy")
    pw = [power()]
    for i in range(n):
        u.fmu.doStep(currentCommunicationPoint=i * h, communicationStepSize=h)
        set_inputs((i + 1) * h)
        pw.append(power())
    e1 = getr(u, "kinetic_energy") + getr(u, "potential_energy")
    w, d = getr(u, "center_plate_work"), getr(u, "damping_energy")
    pw = np.array(pw)
    simpson = h / 3 * (pw[0] + pw[-1] + 4 * pw[1:-1:2].sum() + 2 * pw[2:-1:2].sum())
    print(f"\ndE = {e1 - e0:.9e} J, W - D = {w - d:.9e} J (W = {w:.6e}, D = {d:.6e}), "
          f"Simpson W = {simpson:.9e} J")
    assert d > 0
    assert abs((e1 - e0) - (w - d)) <= 1e-9 * max(abs(w), abs(d), abs(e1 - e0))
    assert abs(w - simpson) <= 1e-4 * abs(w)


# -- track ----------------------------------------------------------------------------------

def fra_variance(p):
    """Closed-form integral of the FRA PSD over the band: k A [1/W1 - 1/W2 - (atan(W2/Wc) -
    atan(W1/Wc))/Wc] (m^2, from cm^2)."""
    A = [1.2107, 1.0181, 0.6816, 0.5376, 0.2095, 0.0339][p["track_class"] - 1]
    wc = 0.8245
    w1, w2 = 2 * math.pi / p["longest_wavelength"], 2 * math.pi / p["shortest_wavelength"]
    return 1e-4 * 0.25 * A * (1 / w1 - 1 / w2 - (math.atan(w2 / wc) - math.atan(w1 / wc)) / wc)


@pytest.mark.parametrize("track_class", [4, 6])
def test_track_profile_variance_is_the_integral_of_the_fra_psd(fmus, track_class):
    p = dict(v.TRACK, track_class=track_class, component_count=4096)
    u = unit(fmus, "TrackIrregularity", p)
    sd = getr(u, "profile_standard_deviation")
    ref = math.sqrt(fra_variance(p))
    print(f"\nclass {track_class}: sigma = {sd * 1e3:.4f} mm, closed form {ref * 1e3:.4f} mm")
    assert sd == pytest.approx(ref, rel=5e-3)


def test_track_outputs_do_not_depend_on_how_or_when_they_are_read(fmus):
    """The track evaluates each side frame's jet once per instant: reading the outputs one by
    one, in a random order, twice, equals reading all in one call and equals a second instance
    that reads only at the end; after fmi2SetFMUstate back to an earlier instant the values are
    those of that instant again, and a new draw (another seed) gives other values."""
    import random
    p = dict(v.TRACK, fade_in_distance=0.0)
    names = [f"{s}_side_frame_{q}" for s in v.SIDES for q in ("displacement", "velocity",
                                                              "acceleration")]
    a, b = unit(fmus, "TrackIrregularity", p, "a"), unit(fmus, "TrackIrregularity", p, "b")
    refs = a.vrs(names)
    rng = random.Random(3)
    early = None
    for i in range(40):
        if i == 10:
            state, early = a.fmu.getFMUstate(), a.fmu.getReal(refs)
        one_by_one = {r: a.fmu.getReal([r])[0] for r in rng.sample(refs, len(refs))}
        again = {r: a.fmu.getReal([r])[0] for r in rng.sample(refs, len(refs))}
        assert [one_by_one[r] for r in refs] == [again[r] for r in refs] == a.fmu.getReal(refs)
        for u in (a, b):
            u.fmu.doStep(currentCommunicationPoint=i * 1e-3, communicationStepSize=1e-3)
    assert a.fmu.getReal(refs) == b.fmu.getReal(refs)
    assert max(map(abs, a.fmu.getReal(refs))) > 0
    a.fmu.setFMUstate(state)
    assert a.fmu.getReal(refs) == early
    c = unit(fmus, "TrackIrregularity", dict(p, seed=p.get("seed", 1) + 1), "c")
    for i in range(10):
        c.fmu.doStep(currentCommunicationPoint=i * 1e-3, communicationStepSize=1e-3)
    assert c.fmu.getReal(refs) != early


def test_track_sample_statistics_delay_and_derivatives(fmus):
    """Sampled over 1.2 km the side-frame displacement has the variance of the two-axle
    average sum a^2/2 cos^2(Omega a) (within the sampling error of the long waves), the rear
    bogie repeats the front one 2l/V later, and velocity/acceleration are the time
    derivatives of the displacement."""
    p = dict(v.TRACK, fade_in_distance=0.0, longest_wavelength=30.0)
    u = unit(fmus, "TrackIrregularity", p)
    names = [f"{s}_side_frame_{q}" for s in v.SIDES for q in ("displacement", "velocity",
                                                              "acceleration")]
    refs = u.vrs(names)
    h, n = 2e-3, 36_000
    rows = []
    for i in range(n):
        rows.append(u.fmu.getReal(refs))
        u.fmu.doStep(currentCommunicationPoint=i * h, communicationStepSize=h)
    x = np.array(rows)
    lag = int(round(2 * p["bogie_half_spacing"] / p["speed"] / h))
    # The lag is not a whole number of steps: compare through the velocity.
    dt = 2 * p["bogie_half_spacing"] / p["speed"] - lag * h
    front, rear = x[:-lag - 1, 0], x[lag:-1, 6]
    pred = rear + dt * x[lag:-1, 7] + 0.5 * dt * dt * x[lag:-1, 8]
    settled = slice(lag, None)  # after the rear axles have reached the profile's start
    assert np.max(np.abs(front - pred)[settled]) < 1e-6 * np.max(np.abs(front))
    # Derivatives: central differences of the sampled outputs.
    x = x[2 * lag:]  # all axles on the profile (no fade-in here: it starts with a jump)
    fd = (x[2:, 0] - x[:-2, 0]) / (2 * h)
    assert np.max(np.abs(fd - x[1:-1, 1])) < 1e-2 * np.max(np.abs(x[:, 1]))  # (w h)^2/6
    fd = (x[2:, 1] - x[:-2, 1]) / (2 * h)
    assert np.max(np.abs(fd - x[1:-1, 2])) < 2e-2 * np.max(np.abs(x[:, 2]))
    # Variance of the two-axle average, from an independent draw-free formula: the expected
    # variance is int S cos^2(Omega a) dOmega; evaluate it by quadrature of the PSD.
    A = 0.5376
    om = np.linspace(2 * math.pi / p["longest_wavelength"], 2 * math.pi, 200_001)
    s = 1e-4 * 0.25 * A * 0.8245 ** 2 / (om ** 2 * (om ** 2 + 0.8245 ** 2))
    expected = np.trapezoid(s * np.cos(om * p["half_wheelbase"]) ** 2, om)
    var = float(np.var(x[:, 0]))
    print(f"\nside-frame variance {var:.4e} m^2, expected {expected:.4e} m^2")
    assert var == pytest.approx(expected, rel=0.15)


# -- the coupled wagon ----------------------------------------------------------------------

def suspension_energy(r, s, p):
    """Kinetic + spring + gravity energy of one side frame's bolster half and two wedges, from
    its outputs (independent of the FMU's internals)."""
    gam = v.gamma_ratio(p)
    yb, vb = r[f"{s}.bolster_displacement"], r[f"{s}.bolster_velocity"]
    ys, vs = r[f"{s}.excitation_displacement"], r[f"{s}.excitation_velocity"]
    mb, mw, g = p["bolster_mass"], p["wedge_mass"], p["gravity"]
    vw, vx = vs + gam * vb, math.tan(p["side_frame_angle"]) * gam * vb
    kin = 0.5 * mb * (vs + vb) ** 2 + mw * (vw ** 2 + vx ** 2)
    springs = (0.5 * p["bolster_spring_stiffness"] * (yb + p["bolster_spring_offset"]) ** 2
               + p["wedge_spring_stiffness"] * (gam * yb + p["wedge_spring_offset"]) ** 2)
    grav = mb * g * (ys + yb) + 2 * mw * g * (ys + gam * yb)
    return kin + springs + grav


def track_work(r, s, p, h):
    """Work of the side frame on the suspension, int R dY_s with R = (M_b + 2M_w)g - F +
    M_b a_b + 2 M_w a_w, the inertia part integrated by parts so every integrand is
    continuous: [m v Y_s'] - int m v Y_s''. Trapezoid on the communication grid."""
    gam = v.gamma_ratio(p)
    mb, mw, g = p["bolster_mass"], p["wedge_mass"], p["gravity"]
    vs, acs = r[f"{s}.excitation_velocity"], r[f"{s}.excitation_acceleration"]
    vb = r[f"{s}.bolster_velocity"]
    force = r[f"{s}.bolster_external_force"] - p["bolster_static_load"]
    momentum = mb * (vs + vb) + 2 * mw * (vs + gam * vb)
    static = ((mb + 2 * mw) * g - force) * vs
    inertia = momentum * vs
    integrand = static - momentum * acs
    return np.concatenate([[0.0], np.cumsum(0.5 * h * (integrand[1:] + integrand[:-1]))]) + \
        (inertia - inertia[0])


def balances(r, h):
    p = v.loaded_suspension()
    e = r["car.kinetic_energy"] + r["car.potential_energy"]
    w = np.zeros_like(e)
    d = r["car.damping_energy"].copy()
    for s in v.SHORT:
        e = e + suspension_energy(r, s, p)
        w = w + track_work(r, s, p, h)
        d = d + r[f"{s}.friction_energy"]
    defect = (e - e[0]) + d - w
    throughput = max(np.max(np.abs(w)), np.max(d))
    return defect, throughput, d


@pytest.fixture(scope="module")
def wagon_runs(fmus):
    return {(m, h): v.simulate(1.0, h, m, fmus=fmus)
            for m, h in [("iterative", 5e-4), ("jacobi-ext", 1e-3), ("jacobi-ext", 5e-4),
                         ("gauss-seidel", 5e-4), ("iterative", 2.5e-4)]}


def test_wagon_at_rest_carries_its_weight(fmus):
    """Without irregularity (fade-in far beyond the run) the wagon stays at rest at the loaded
    equilibrium and the four side frames carry car body + bolsters + wedges."""
    r = v.simulate(0.3, 1e-3, "jacobi", fmus=fmus, track=dict(v.TRACK, fade_in_distance=1e9))
    total = sum(r[f"{s}.force_on_side_frame"] for s in v.SHORT)
    np.testing.assert_allclose(total, v.total_weight(), rtol=1e-12)
    for s in v.SHORT:
        assert np.max(np.abs(r[f"{s}.bolster_displacement"])) < 1e-12
    assert np.max(np.abs(r["car.bounce_displacement"])) < 1e-12


@pytest.mark.parametrize("master", v.MASTERS)
def test_wagon_momentum_balance_at_every_communication_point(fmus, master):
    """sum(force_on_side_frame) - weight = M_c z'' + sum(M_b a_b + 2 M_w a_w): the side
    frames' forces and all accelerations come from different FMUs; at a consistent
    communication point they must agree to rounding."""
    r = v.simulate(0.5, 1e-3, master, fmus=fmus)
    p = v.loaded_suspension()
    gam = v.gamma_ratio(p)
    lhs = sum(r[f"{s}.force_on_side_frame"] for s in v.SHORT) - v.total_weight()
    rhs = v.CAR_BODY["car_body_mass"] * r["car.bounce_acceleration"]
    for s in v.SHORT:
        ab, acs = r[f"{s}.bolster_acceleration"], r[f"{s}.excitation_acceleration"]
        rhs = rhs + p["bolster_mass"] * (acs + ab) + 2 * p["wedge_mass"] * (acs + gam * ab)
    err = np.max(np.abs(lhs - rhs))
    print(f"\n{master}: max |momentum defect| {err:.2e} N of {v.total_weight():.4e} N, "
          f"max dynamic force {np.max(np.abs(lhs)):.3e} N")
    assert np.max(np.abs(lhs)) > 1e3  # the track really excites the wagon
    assert err < 1e-9 * v.total_weight()


def test_wagon_energy_balance_closes_to_second_order_with_the_iterative_master(wagon_runs):
    """Energy of car body + four suspensions, plus friction and damping, equals the work of
    the side frames; with the converged coupling the defect shrinks like h^2 (as the
    trapezoidal work integral on the communication grid in track_work does): halving h
    divides it by about 4 (ratio > 3, order > 1.58). Measured (commit cfd4a0d, 2026-12-16, `pytest -s
    tests/python/test_vehicle.py -k energy_balance`): 6.96e-6 and 1.74e-6 of the throughput
    at 0.5 and 0.25 ms, ratio 4.0; the 1e-3 bound is a regression bound, not derived."""
    out = {}
    for h in (5e-4, 2.5e-4):
        defect, thr, d = balances(wagon_runs[("iterative", h)], h)
        out[h] = np.max(np.abs(defect)) / thr
        print(f"\niterative h = {h * 1e3:.2f} ms: max |energy defect| / throughput = "
              f"{out[h]:.2e} (throughput {thr:.4g} J, friction {d[-1]:.4g} J)")
    assert out[2.5e-4] < 1e-3
    assert out[5e-4] / out[2.5e-4] > 3.0


def test_masters_converge_to_the_same_wagon_motion(wagon_runs):
    """jacobi-ext and Gauss-Seidel at 0.5 ms agree with the iterative master at 0.25 ms, and
    jacobi-ext (first-order extrapolation through input derivatives: a coupling error of
    second order, docs/vehicle.md) improves by more than 2.5 (order > 1.3) when h halves.
    Measured (commit cfd4a0d, 2026-12-16, `pytest -s tests/python/test_vehicle.py -k
    masters_converge`), max |dY_b| of 1.57e-3 m: iterative 0.5 ms 2.7e-8 m, Gauss-Seidel
    0.5 ms 1.23e-5 m (0.8 %), jacobi-ext 1 ms 6.27e-5 m, 0.5 ms 1.29e-5 m (ratio 4.9). The
    5 % and 10 % bounds are regression bounds, not derived."""
    ref = wagon_runs[("iterative", 2.5e-4)]

    def err(r, stride):
        a = ref["FL.bolster_displacement"][::stride]
        b = r["FL.bolster_displacement"]
        k = min(len(a), len(b))
        return np.max(np.abs(a[:k] - b[:k]))

    scale = np.max(np.abs(ref["FL.bolster_displacement"]))
    e = {k: err(wagon_runs[k], int(round(k[1] / 2.5e-4))) for k in wagon_runs if k[1] > 2.5e-4}
    for k, x in e.items():
        print(f"\n{k}: max |dY_b| = {x:.2e} m of {scale:.2e} m")
    assert e[("iterative", 5e-4)] < 0.05 * scale
    assert e[("gauss-seidel", 5e-4)] < 0.1 * scale
    assert e[("jacobi-ext", 1e-3)] / e[("jacobi-ext", 5e-4)] > 2.5


def test_ssp_package_runs_in_fmpy_within_a_quarter_of_the_motion_of_the_iterative_master(
        fmus, wagon_runs, tmp_path):
    """Wagon.ssp is read by fmpy.ssp and simulated (its Jacobi master, one-step delay, no input
    derivatives) at 0.25 ms; it follows our iterative master to within a quarter of the
    motion. There is no independent reference for the size of that coupling error (first
    order in h; at 1 ms it diverges, docs/vehicle.md): the 25 % bound is a regression bound
    over the value measured at commit cfd4a0d (2026-12-16), max |dY_b| = 2.54e-4 m of
    1.57e-3 m (16.2 %), with `pytest -s tests/python/test_vehicle.py -k ssp`."""
    from fmpy.ssp.ssd import read_ssd

    path = vehicle_ssp.write_ssp(str(tmp_path / "Wagon.ssp"))
    ssd = read_ssd(path)
    assert len(ssd.system.elements) == 6 and len(ssd.system.connections) == 24
    ts, rs = vehicle_ssp.run_ssp(path, 1.0, 2.5e-4)
    ref = wagon_runs[("iterative", 2.5e-4)]
    keep = ts <= 1.0 + 1e-12
    idx = np.round(ts[keep] / 2.5e-4).astype(int)
    y = np.asarray(rs["fwFL.bolster_displacement"])[keep]
    yr = ref["FL.bolster_displacement"][idx]
    dev = np.max(np.abs(y - yr))
    print(f"\nfmpy.ssp vs iterative: max |dY_b| = {dev:.2e} m of {np.max(np.abs(yr)):.2e} m")
    assert np.max(np.abs(yr)) > 1e-4
    assert dev < 0.25 * np.max(np.abs(yr))


# -- the companions through the shared FMI layer: bad input is refused, state is portable -----

@pytest.mark.parametrize("ident, name, value", [
    ("CarBody", "car_body_mass", -1.0), ("CarBody", "center_plate_stiffness", float("nan")),
    ("CarBody", "center_plate_damping", -5.0), ("TrackIrregularity", "track_class", 7),
    ("TrackIrregularity", "shortest_wavelength", 200.0),
    ("TrackIrregularity", "half_wheelbase", 3.0)])
def test_companion_bad_parameters_are_refused_and_named(fmus, ident, name, value):
    from fmpy.fmi1 import FMICallException
    u = v.unit(fmus, ident, "bad")
    u.fmu.setupExperiment(startTime=0.0)
    u.fmu.enterInitializationMode()
    u.set(**{name: value})
    with pytest.raises(FMICallException) as e:
        u.fmu.exitInitializationMode()
    assert e.value.status == 3
    u.set(**{name: {"car_body_mass": 1e5, "center_plate_stiffness": 1e8,
                    "center_plate_damping": 0.0, "track_class": 4,
                    "shortest_wavelength": 1.0, "half_wheelbase": 0.9}[name]})
    u.fmu.exitInitializationMode()  # corrected, the same instance goes on
    u.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)


def test_companion_non_finite_input_and_bad_derivative_order_are_refused(fmus):
    from fmpy.fmi1 import FMICallException
    u = unit(fmus, "CarBody", v.CAR_BODY)
    r = u.vr("front_left_bolster_displacement")
    with pytest.raises(FMICallException):
        u.fmu.setReal([r], [float("nan")])
    with pytest.raises(FMICallException):
        u.fmu.setRealInputDerivatives([r], [4], [1.0])
    assert getr(u, "front_left_bolster_displacement") == 0.0
    t = unit(fmus, "TrackIrregularity", v.TRACK, "t")
    with pytest.raises(FMICallException):
        t.fmu.getRealOutputDerivatives([t.vr("front_left_side_frame_acceleration")], [4])
    u.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)


def test_companion_state_serializes_and_restores_in_another_instance(fmus):
    p = dict(v.CAR_BODY, initial_bounce_displacement=0.003, center_plate_damping=1e5)
    a = unit(fmus, "CarBody", p, "a")
    r = a.vr("front_left_bolster_displacement")
    for i in range(50):
        a.fmu.setReal([r], [1e-3 * math.sin(0.3 * i)])
        a.fmu.doStep(currentCommunicationPoint=i * 1e-3, communicationStepSize=1e-3)
    blob = a.fmu.serializeFMUstate(a.fmu.getFMUstate())
    b = unit(fmus, "CarBody", v.CAR_BODY, "b")
    b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(blob))
    names = ["bounce_displacement", "pitch_velocity", "center_plate_work", "damping_energy"]
    for u in (a, b):
        u.fmu.doStep(currentCommunicationPoint=0.05, communicationStepSize=1e-3)
    assert [getr(a, n) for n in names] == [getr(b, n) for n in names]
