"""Benchmark of the study runner (scripts/study.py; docs/studies.md §Scaling): never a timed
assertion, it prints and writes what it measured.

* Scaling: the same 400-point study (examples/stick_map.toml: 20 x 20 periodic steady
  states) on a LocalCluster of 1 and 2 worker processes and of 1 and 2 worker threads (in
  this process); runs per second and the speed-up over one worker. The cluster's start is
  timed apart; every configuration writes a fresh study directory.
* Overhead: a 400-point transient study (the same grid, 1 s from rest at 1 ms each) on one
  worker process against a bare fmpy loop of the same runs in this process (a fresh
  FMU2Slave per run, the same fmi2DoStep and fmi2Get calls per step, the metrics computed
  with numpy), and the steady study on one worker against fwsweep.steady_state called in a
  plain loop. Overhead = runner time / bare time - 1 (target: at most 10 %).

Usage: .venv/bin/python scripts/bench_study.py [--repeat 3] [--csv docs/figures/study_bench.csv]
[--png docs/figures/study_bench.png]
"""

from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fmudriver  # noqa: E402
import fwsweep as fw  # noqa: E402
import study as st  # noqa: E402

STEADY = fmudriver.ROOT / "examples" / "stick_map.toml"


def transient_study() -> st.Study:
    spec = dict(st.Study.load(STEADY).spec)
    spec["name"] = "bench_transient"
    spec["run"] = {"kind": "transient", "stop_time": 1.0, "step": 1e-3}
    spec.pop("plot", None)
    return st.Study(spec)


def bare_transient(study: st.Study) -> float:
    """The transient study's runs in a bare fmpy loop: seconds."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    path = fmudriver.fmu_path("FrictionWedge")
    md = read_model_description(str(path))
    with tempfile.TemporaryDirectory() as tmp:
        unzip = extract(str(path), tmp)
        v = {x.name: x.valueReference for x in md.modelVariables}
        reals = [v[n] for n in ("bolster_displacement", "friction_energy",
                                "normal_force_wedge_side_frame", "normal_force_wedge_bolster")]
        ints, bools = [v["stick_count"]], [v["sticking"], v["contact_lost"]]
        quiet = fmudriver.callbacks()  # its logger drops the messages of unknown instances
        t0 = time.perf_counter()
        for point in study.points:
            params = study.parameters(point)
            fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                            modelIdentifier=md.coSimulation.modelIdentifier,
                            instanceName="bare")
            fmu.instantiate(callbacks=quiet)
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            for k, x in params.items():
                fmu.setReal([v[k]], [x])
            fmu.exitInitializationMode()
            n = int(round(study.run["stop_time"] / study.run["step"]))
            h = study.run["stop_time"] / n
            R, I, B = np.empty((n, 4)), np.empty((n, 1), np.int64), np.empty((n, 2), bool)
            t = 0.0
            for k in range(n):
                tn = h * (k + 1)
                fmu.doStep(t, tn - t)
                t = tn
                R[k], I[k], B[k] = fmu.getReal(reals), fmu.getInteger(ints), fmu.getBoolean(bools)
            y = R[:, 0]
            _ = (np.mean(B[:, 0]), y.max() - y.min(), np.std(y), B[:, 1].any(), R[:, 2].min())
            fmu.terminate()
            fmu.freeInstance()
        return time.perf_counter() - t0


def bare_steady(study: st.Study) -> float:
    """fwsweep.steady_state over the study's points in a plain loop: seconds."""
    t0 = time.perf_counter()
    for point in study.points:
        fw.steady_state(study.parameters(point), samples=study.run["samples"],
                        max_periods=study.run["max_periods"], tol=study.run["tol"])
    return time.perf_counter() - t0


class Cluster:
    """A LocalCluster kept for several timed studies; ``run`` gives (wall, CPU) seconds of
    one study in a fresh directory, CPU = the workers' plus this process' (the scheduler's
    and the client's) process time."""

    def __init__(self, workers: int, processes: bool):
        t0 = time.perf_counter()
        self.client = st.make_client(workers=workers, processes=processes, quiet=True)
        self.client.wait_for_workers(workers)
        self.processes = processes
        self.start = time.perf_counter() - t0

    def cpu(self) -> float:
        here = time.process_time()
        if not self.processes:
            return here
        return here + sum(self.client.run(time.process_time).values())

    def run(self, study: st.Study):
        with tempfile.TemporaryDirectory() as out:
            c0, t0 = self.cpu(), time.perf_counter()
            st.run_study(study, self.client, out, progress=False, plots=False)
            return time.perf_counter() - t0, self.cpu() - c0

    def close(self):
        st.close_client(self.client)


def timed(which: str):
    """(wall, CPU) seconds of a bare loop (``transient`` or ``steady``) in a new process
    without Dask (the driver holds the scheduler's thread, which would compete for the GIL)."""
    code = ("import sys, time; sys.path.insert(0, %r); import bench_study as b; "
            "s = b.transient_study() if %r == 'transient' else b.st.Study.load(b.STEADY); "
            "f = b.bare_transient if %r == 'transient' else b.bare_steady; "
            "b.fw.runtime(); c0, t0 = time.process_time(), time.perf_counter(); f(s); "
            "print(time.perf_counter() - t0, time.process_time() - c0)"
            % (str(Path(__file__).resolve().parent), which, which))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    return float(out[-2]), float(out[-1])


def best(pairs):
    """The best wall time and the best CPU time of repeated measurements."""
    return min(p[0] for p in pairs), min(p[1] for p in pairs)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs per configuration (best kept)")
    ap.add_argument("--csv", type=Path)
    ap.add_argument("--png", type=Path)
    args = ap.parse_args(argv)
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True, cwd=fmudriver.ROOT).stdout.strip()
    steady, trans = st.Study.load(STEADY), transient_study()
    n = len(steady.points)
    rows = []

    def report(what, config, wall_cpu, start=None, ref=None):
        wall, cpu = wall_cpu
        line = {"study": what, "config": config, "points": n, "wall_s": wall, "cpu_s": cpu,
                "runs_per_second": n / wall, "cluster_start_s": start,
                "load_average_1min": os.getloadavg()[0]}
        if ref is not None:
            line["overhead_wall_percent"] = 100 * (wall / ref[0] - 1)
            line["overhead_cpu_percent"] = 100 * (cpu / ref[1] - 1)
        rows.append(line)
        extra = f", cluster start {start:.1f} s" if start is not None else ""
        rel = (f"; overhead {line['overhead_wall_percent']:+.1f} % wall, "
               f"{line['overhead_cpu_percent']:+.1f} % CPU" if ref is not None else "")
        print(f"{what:10s} {config:28s} {wall:7.2f} s wall {cpu:7.2f} s CPU "
              f"{n / wall:6.1f} runs/s{extra}{rel} (load {os.getloadavg()[0]:.1f})", flush=True)

    print(f"400-point studies at {commit}, best of {args.repeat}", flush=True)
    one = Cluster(1, True)
    m = {"bare_t": [], "run_t": [], "bare_s": [], "run_s": []}
    try:
        for _ in range(args.repeat):  # interleaved, so that a load change hits both
            m["bare_t"].append(timed("transient"))
            m["run_t"].append(one.run(trans))
            m["bare_s"].append(timed("steady"))
            m["run_s"].append(one.run(steady))
    finally:
        one.close()
    report("transient", "bare fmpy loop (reference)", best(m["bare_t"]))
    report("transient", "1 worker process", best(m["run_t"]), one.start, best(m["bare_t"]))
    report("steady", "plain steady_state loop", best(m["bare_s"]))
    report("steady", "1 worker process", best(m["run_s"]), one.start, best(m["bare_s"]))
    rows[-1]["speedup_over_1_process"] = 1.0
    t_one = best(m["run_s"])[0]
    for workers, processes, label in ((2, True, "2 worker processes"),
                                      (1, False, "1 worker thread"),
                                      (2, False, "2 worker threads")):
        c = Cluster(workers, processes)
        try:
            got = best([c.run(steady) for _ in range(args.repeat)])
        finally:
            c.close()
        report("steady", label, got, c.start)
        rows[-1]["speedup_over_1_process"] = t_one / got[0]
        print(f"{'':10s} speed-up over 1 worker process: {t_one / got[0]:.2f}", flush=True)
    if args.csv:
        keys = list(dict.fromkeys(k for r in rows for k in r))
        with open(args.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, keys)
            w.writeheader()
            for r in rows:
                w.writerow({k: (f"{v:.4g}" if isinstance(v, float) else v)
                            for k, v in r.items()})
    if args.png:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(8, 4))
        labels = [f"{r['study']}: {r['config']}" for r in rows]
        ax.barh(labels, [r["runs_per_second"] for r in rows],
                color=["tab:grey" if "loop" in r["config"] else "tab:blue" for r in rows])
        for i, r in enumerate(rows):
            ax.text(r["runs_per_second"], i, f" {r['runs_per_second']:.0f}/s", va="center",
                    fontsize=8)
        ax.invert_yaxis()
        ax.set_xlabel("runs per second (400-point studies; grey: without the runner)")
        ax.set_title(f"Study runner on a shared 2-core machine at {commit} (best of "
                     f"{args.repeat}; load average {os.getloadavg()[0]:.1f})", fontsize=10)
        ax.tick_params(axis="y", labelsize=8)
        fig.tight_layout()
        fig.savefig(args.png, dpi=110)
        plt.close(fig)


if __name__ == "__main__":
    main()
