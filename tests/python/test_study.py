"""The study runner (scripts/study.py, docs/studies.md) against independent references: the
points of a study file against numpy's generators, the runner's results (Dask workers, one
instance per thread reset with fmi2Reset, Parquet parts) against a bare fmpy loop over the
same points (a fresh FMU2Slave per run, metrics computed here), including after a worker was
killed in the middle of the study and after an interrupted study was resumed."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

import fwsweep as fw
import study as st

SCRIPTS = Path(st.__file__).resolve().parent

#: A short transient study: 2 s from rest at 1 ms, 4 x 5 points and one the FMU refuses.
SPEC = {
    "name": "kill_test",
    "fixed": {"friction_coefficient_wedge_side_frame": 0.29},
    "vary": {"excitation_amplitude": {"values": [5, 15, 25, 35], "unit": "mm"},
             "excitation_frequency": {"linspace": [3, 11, 5], "unit": "Hz"}},
    "run": {"kind": "transient", "stop_time": 2.0, "step": 1e-3},
}


def with_refused(spec):
    """The spec plus a wedge_mass axis whose second value (-1 kg) the FMU must refuse."""
    s = {**spec, "vary": {**spec["vary"], "wedge_mass": {"values": [0.17, -1.0]}}}
    return s


# -- the independent reference: a bare fmpy loop ------------------------------------------------

class Bare:
    """fmpy's FMU2Slave, a fresh instance per run, nothing of scripts/ used."""

    def __init__(self, fmu_path, tmp):
        self.md = read_model_description(str(fmu_path))
        self.dir = extract(str(fmu_path), str(tmp))
        self.vars = {v.name: v for v in self.md.modelVariables}

    def transient(self, params, stop_time, step):
        fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                        modelIdentifier=self.md.coSimulation.modelIdentifier,
                        instanceName="bare")
        fmu.instantiate()
        try:
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            for k, v in params.items():
                fmu.setReal([self.vars[k].valueReference], [v])
            try:
                fmu.exitInitializationMode()
            except Exception:
                return {"status": "refused"}
            vr = lambda n: self.vars[n].valueReference  # noqa: E731
            reals = [vr("bolster_displacement"), vr("friction_energy")]
            n = int(round(stop_time / step))
            h = stop_time / n
            y, stick, count, energy = [], [], 0, 0.0
            t = 0.0
            for k in range(1, n + 1):
                tn = stop_time if k == n else h * k
                fmu.doStep(t, tn - t)
                t = tn
                yb, energy = fmu.getReal(reals)
                y.append(yb)
                stick.append(fmu.getBoolean([vr("sticking")])[0])
                count = fmu.getInteger([vr("stick_count")])[0]
            y = np.array(y)
            return {"status": "ok", "stick_fraction": float(np.mean(stick)), "stick_count": count,
                    "peak_to_peak": float(y.max() - y.min()), "y_final": float(y[-1]),
                    "friction_energy": float(energy)}
        finally:
            fmu.freeInstance()


@pytest.fixture(scope="module")
def bare(fmu_path, tmp_path_factory):
    return Bare(fmu_path, tmp_path_factory.mktemp("bare"))


@pytest.fixture(scope="module")
def reference(bare):
    study = st.Study(with_refused(SPEC))
    return [bare.transient(study.parameters(p), 2.0, 1e-3) for p in study.points]


def check_against(df, study, reference):
    assert len(df) == len(study.points) == len(reference)
    assert df["point_id"].tolist() == list(range(len(study.points)))
    for row, ref in zip(st.row_dicts(df), reference):
        assert row["status"] == ref["status"], (row, ref)
        if ref["status"] != "ok":
            assert "wedge_mass" in row["error"]  # the FMU's message names the parameter
            continue
        for k in ("stick_fraction", "stick_count", "peak_to_peak", "y_final", "friction_energy"):
            assert row[k] == ref[k], (row["point_id"], k)  # bit-identical, not approximately


@pytest.fixture(scope="module")
def client():
    c = st.make_client(workers=2, processes=True, quiet=True)
    yield c
    st.close_client(c)


# -- the study file ----------------------------------------------------------------------------

def test_points_grid_units_and_targets():
    s = st.Study({"vary": {"A": {"linspace": [2, 40, 3], "unit": "mm",
                                 "set": "excitation_amplitude"},
                           "mu": {"values": [0.1, 0.2],
                                  "set": ["friction_coefficient_wedge_side_frame",
                                          "friction_coefficient_wedge_bolster"]}},
                  "fixed": {"excitation_frequency": 7.0}})
    assert s.points == [{"A": a, "mu": m} for a in (2.0, 21.0, 40.0) for m in (0.1, 0.2)]
    p = s.parameters(s.points[3])
    assert p == {"excitation_frequency": 7.0, "excitation_amplitude": 21.0 * 1e-3,
                 "friction_coefficient_wedge_side_frame": 0.2,
                 "friction_coefficient_wedge_bolster": 0.2}


def test_random_points_follow_the_seed():
    spec = {"vary": {"mu": {"uniform": [0.1, 0.4]}, "alpha": {"normal": [37.5, 2.0],
                                                               "unit": "deg"}},
            "sample": {"n": 50, "seed": 7}}
    s = st.Study(spec)
    rng = np.random.default_rng(7)
    mu, alpha = rng.uniform(0.1, 0.4, 50), rng.normal(37.5, 2.0, 50)
    assert [p["mu"] for p in s.points] == mu.tolist()
    assert [p["alpha"] for p in s.points] == alpha.tolist()
    other = st.Study({**spec, "sample": {"n": 50, "seed": 8}})
    assert other.points != s.points


def test_the_hash_follows_what_the_results_depend_on(fmu_path):
    fmus = {"FrictionWedge": fmu_path}
    h = st.Study(SPEC).digest(fmus)
    assert st.Study({**SPEC, "name": "renamed", "plot": {"metric": "rms"}}).digest(fmus) == h
    assert st.Study({**SPEC, "fixed": {"friction_coefficient_wedge_side_frame": 0.3}}
                    ).digest(fmus) != h
    assert st.Study({**SPEC, "run": {**SPEC["run"], "step": 2e-3}}).digest(fmus) != h


def test_bad_study_files_say_what_is_wrong():
    with pytest.raises(st.StudyError, match="exactly one of"):
        st.Study({"vary": {"mu": {"values": [1], "linspace": [0, 1, 2]}}})
    with pytest.raises(st.StudyError, match="unknown keys"):
        st.Study({"vary": {"mu": {"values": [1]}}, "run": {"kind": "steady", "stop": 1}})
    with pytest.raises(st.StudyError, match="seed"):
        st.Study({"vary": {"mu": {"uniform": [0, 1]}}})


# -- instance reuse ----------------------------------------------------------------------------

def test_reset_instances_give_what_fresh_ones_give(monkeypatch):
    """fmi2Reset between cases (also after a refused initialization and after a run that
    lost contact) gives bit-identical results to a fresh instance per case."""
    cases = [{"excitation_amplitude": 0.04, "excitation_frequency": 12.0},
             {"wedge_mass": -1.0},
             {"excitation_amplitude": 0.015, "excitation_frequency": 7.0},
             {"excitation_amplitude": 0.005, "excitation_frequency": 4.0}]

    def run_all():
        out = []
        for c in cases:
            r = fw.steady_state(c, samples=100)
            r.pop("period", None)
            out.append(r)
        return out

    monkeypatch.setattr(fw, "REUSE", True)
    reused = run_all()
    assert len(fw._LOCAL.free) == 1  # the one instance went back to the pool
    monkeypatch.setattr(fw, "REUSE", False)
    fresh = run_all()
    assert reused == fresh
    assert "wedge_mass" in reused[1]["error"]


# -- the runner on a cluster -------------------------------------------------------------------

def test_a_killed_worker_changes_nothing(client, reference, tmp_path):
    """A worker process is killed (SIGKILL) in the middle of the study; Dask runs its tasks
    again on the others and the finished result is the bare loop's, bit for bit."""
    study = st.Study(with_refused(SPEC))
    before = client.run(os.getpid)
    killed = {}

    def kill_one(n_done):
        if not killed and n_done >= 4:
            addr, pid = sorted(before.items())[0]
            os.kill(pid, signal.SIGKILL)
            killed.update(n_done=n_done, pid=pid)

    df, store, n_run = st.run_study(study, client, tmp_path, batch=1, progress=False,
                                    on_progress=kill_one, plots=False)
    assert killed and killed["n_done"] < len(study.points)  # killed mid-study
    client.wait_for_workers(2, timeout=30)
    assert killed["pid"] not in client.run(os.getpid).values()
    assert n_run == len(study.points)
    assert (df["status"] != "lost").all()
    check_against(df, study, reference)


def test_interrupted_study_resumes_only_what_is_missing(client, reference, tmp_path):
    study = st.Study(with_refused(SPEC))
    df, store, n_first = st.run_study(study, client, tmp_path, batch=2, progress=False,
                                      flush_seconds=0, plots=False, stop_after=10)
    assert df is None and 10 <= n_first < len(study.points)
    saved = store.read()
    assert len(saved) == n_first  # every finished run was written before the stop
    df, store2, n_second = st.run_study(study, client, tmp_path, batch=2, progress=False,
                                        plots=True)
    assert store2.dir == store.dir and n_second == len(study.points) - n_first
    check_against(df, study, reference)
    assert (store.dir / "map_excitation_frequency_excitation_amplitude.png").is_file()
    # a rerun from scratch gives the same files, byte for byte
    df3, store3, _ = st.run_study(study, client, tmp_path / "again", progress=False,
                                  plots=False)
    for name in ("results.parquet", "results.csv"):
        assert (store3.dir / name).read_bytes() == (store.dir / name).read_bytes()
    back = pd.read_parquet(store.dir / "results.parquet")
    assert back.equals(df)


def test_the_command_line_is_interrupted_and_resumed(reference, tmp_path):
    """scripts/study.py on a thread cluster: SIGINT once the first part is written (exit 130,
    the runs so far kept), then the same command finishes the study."""
    path = tmp_path / "kill_test.toml"
    path.write_text("""name = "kill_test"
[fixed]
friction_coefficient_wedge_side_frame = 0.29
[vary.excitation_amplitude]
values = [5, 15, 25, 35]
unit = "mm"
[vary.excitation_frequency]
linspace = [3, 11, 5]
unit = "Hz"
[vary.wedge_mass]
values = [0.17, -1.0]
[run]
kind = "transient"
stop_time = 2.0
step = 1e-3
""")
    cmd = [sys.executable, str(SCRIPTS / "study.py"), str(path), "--out", str(tmp_path / "o"),
           "--threads", "--workers", "1", "--batch", "1", "--flush-seconds", "0",
           "--no-plots"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not list((tmp_path / "o").glob("*/parts/part-*.parquet")):
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    _out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "resume" in err
    first = st.Study.load(path)
    done = pd.concat(pd.read_parquet(p) for p in (tmp_path / "o").glob("*/parts/*.parquet"))
    assert 0 < len(done) < len(first.points)
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert f"{len(first.points) - len(done)} to run" in res.stderr
    df = pd.read_parquet(next((tmp_path / "o").glob("*/results.parquet")))
    check_against(df, first, reference)


def test_tasks_that_die_become_lost_rows_and_run_again(monkeypatch, tmp_path, reference):
    """A task that ends in an exception (as KilledWorker does after three dead workers) is
    rows with status "lost" and the message, and the next resume runs exactly those."""
    study = st.Study(with_refused(SPEC))
    real = st.run_batch

    def dying(kind, run, metrics, batch):
        if any(pid in (3, 17) for pid, _ in batch):
            raise RuntimeError("worker died")
        return real(kind, run, metrics, batch)

    c = st.make_client(workers=1, processes=False, quiet=True)
    try:
        monkeypatch.setattr(st, "run_batch", dying)
        df, _store, n = st.run_study(study, c, tmp_path, batch=2, progress=False, plots=False)
        lost = df.loc[df["status"] == "lost", "point_id"].tolist()
        assert lost == [2, 3, 16, 17] and n == len(study.points)
        assert df.loc[df["status"] == "lost", "error"].str.contains("worker died").all()
        monkeypatch.setattr(st, "run_batch", real)
        df, _store, n = st.run_study(study, c, tmp_path, batch=2, progress=False, plots=False)
        assert n == 4
    finally:
        st.close_client(c)
    check_against(df, study, reference)


def test_a_worker_without_the_files_runs_from_its_copies(fmu_path, tmp_path):
    """FMUCopies on a worker that does not see the driver's FMU (another machine): it writes
    the copy to its local directory and its cases run from there, with the same results."""
    case = {"excitation_amplitude": 0.015, "excitation_frequency": 7.0}
    here = fw.steady_state(case, samples=100)
    plugin = st.FMUCopies({"FrictionWedge": fmu_path})
    plugin.paths = {"FrictionWedge": str(tmp_path / "elsewhere" / "FrictionWedge.fmu")}

    class Worker:
        local_directory = str(tmp_path / "worker")

    try:
        plugin.setup(Worker())
        assert Path(fw.FMU_PATH).parent.parent == tmp_path / "worker"
        assert Path(fw.FMU_PATH).read_bytes() == Path(fmu_path).read_bytes()
        there = fw.steady_state(case, samples=100)
    finally:
        fw.use_fmu(fmu_path)
    assert Path(fw.FMU_PATH) == Path(fmu_path)
    for k in ("stick_fraction", "mean", "rms", "periods", "friction_energy_per_period"):
        assert there[k] == here[k]


def test_wagon_runs_route_their_parameters(tmp_path):
    """A wagon study's axes reach the wagon's dictionaries (track.speed in km/h, the Integer
    track class, a suspension parameter): its metrics are those of vehicle.simulate with the
    same dictionaries; a suspension the FMU refuses is a row with the FMU's message."""
    import vehicle as v

    spec = {"vary": {"speed": {"set": "track.speed", "values": [35, 80], "unit": "km/h"},
                     "mass": {"set": "suspension.wedge_mass", "values": [12.0, -1.0]}},
            "fixed": {"track.track_class": 5},
            "run": {"kind": "wagon", "stop_time": 0.05, "step": 1e-3}}
    study = st.Study(spec)
    c = st.make_client(workers=1, processes=False, quiet=True)
    try:
        df, _s, _n = st.run_study(study, c, tmp_path, progress=False, plots=False)
    finally:
        st.close_client(c)
    rows = st.row_dicts(df)
    assert [r["status"] for r in rows] == ["ok", "refused", "ok", "refused"]
    assert "wedge_mass" in rows[1]["error"]
    for r in (rows[0], rows[2]):
        ref = v.simulate(0.05, 1e-3, "gauss-seidel",
                         track={**v.TRACK, "speed": r["speed"] / 3.6, "track_class": 5})
        acc = np.asarray(ref["car.front_acceleration"])
        assert r["rms_front_acceleration"] == float(np.sqrt(np.mean(acc ** 2)))
        assert r["stick_count"] == sum(int(ref[f"{s}.stick_count"][-1]) for s in v.SHORT)
