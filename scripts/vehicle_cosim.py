"""scripts/vehicle-cosim: the loaded wagon (car body + 4 friction-wedge side frames + track)
co-simulated by our four masters and by fmpy.ssp (--engine fmpy, the default); writes
out/vehicle/ (CSV + plots) and a master comparison against a fine-step iterative reference.
--engine libcosim|ecos runs the wagon in that engine instead, at --ssp-step, and compares it
with fmpy.ssp at the same step (out/vehicle/engines.csv)."""

from __future__ import annotations

import argparse
import csv
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vehicle as v  # noqa: E402
import vehicle_engines  # noqa: E402
import vehicle_ssp  # noqa: E402
from fwsweep import Progress  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--stop-time", type=float, default=10.0)
    ap.add_argument("--step", type=float, default=1e-3, help="communication step of the masters")
    ap.add_argument("--reference-refinement", type=int, default=2,
                    help="the reference is the iterative master at step / this")
    ap.add_argument("--ssp-step", type=float, default=1e-4,
                    help="communication step of fmpy.ssp and of --engine libcosim|ecos")
    ap.add_argument("--no-ssp", action="store_true")
    ap.add_argument("--engine", choices=vehicle_engines.ENGINES, default="fmpy",
                    help="fmpy: our masters and fmpy.ssp; libcosim / ecos: that engine")
    ap.add_argument("--proxyfmu", action="store_true",
                    help="with --engine ecos: every FMU in its own proxyfmu process")
    ap.add_argument("--out", default=os.path.join(v.ROOT, "out", "vehicle"))
    a = ap.parse_args(argv)
    if a.proxyfmu and a.engine != "ecos":
        ap.error("--proxyfmu needs --engine ecos")
    os.makedirs(a.out, exist_ok=True)
    if a.engine != "fmpy":
        return engine_main(a)
    fmus = v.extracted()
    T, h = a.stop_time, a.step
    href = h / a.reference_refinement
    n_ref = int(round(T / href))
    n = int(round(T / h))
    total = n_ref + len(v.MASTERS) * n + (0 if a.no_ssp else int(round(T / a.ssp_step)))
    bar = Progress(total, "steps")

    def tick(i, _n):
        bar.update(1)

    def finish(r, expected):
        # A diverged run stops early: count its remaining steps as done.
        bar.update(expected - len(r["time"]) + 1 if r.diverged_at is not None else 0)

    ref = v.simulate(T, href, "iterative", fmus=fmus, progress=tick)
    runs = {}
    for m in v.MASTERS:
        runs[m] = v.simulate(T, h, m, fmus=fmus, progress=tick)
        finish(runs[m], n)
    ssp = None
    if not a.no_ssp:
        import time
        path = vehicle_ssp.write_ssp()
        t0 = time.perf_counter()
        try:
            ts, rs = vehicle_ssp.run_ssp(path, T, a.ssp_step)
            ssp = (ts, rs, time.perf_counter() - t0)
        except Exception as exc:  # fmpy.ssp aborts on an FMU error (e.g. a non-finite input)
            print(f"\nfmpy.ssp failed at h = {a.ssp_step} s: {exc}", file=sys.stderr)
        bar.update(int(round(T / a.ssp_step)))

    # -- comparison on the master grid -------------------------------------------------------
    stride = a.reference_refinement
    acc_ref = ref["car.front_acceleration"][::stride]
    y_ref = ref["FL.bolster_displacement"][::stride]
    rows = []
    for m, r in list(runs.items()) + [("iterative (reference)", ref)]:
        acc = r["car.front_acceleration"]
        k = min(len(acc), len(acc_ref))
        if r is ref:
            err_a = err_y = 0.0
        else:
            err_a = float(np.sqrt(np.mean((acc[:k] - acc_ref[:k]) ** 2)) /
                          np.sqrt(np.mean(acc_ref[:k] ** 2)))
            err_y = float(np.max(np.abs(r["FL.bolster_displacement"][:k] - y_ref[:k])))
        if r.diverged_at is not None:
            rows.append(dict(master=m, step_s=r.step, wall_s=round(r.wall_time, 3),
                             do_steps=r.do_steps, mean_iterations="",
                             rms_front_acceleration=float("nan"),
                             rel_rms_error_front_acceleration=float("nan"),
                             max_error_FL_bolster_displacement_m=float("nan"),
                             stick_intervals=f"diverged at t = {r.diverged_at:.3f} s",
                             friction_energy_J=float("nan")))
            continue
        rows.append(dict(master=m, step_s=r.step, wall_s=round(r.wall_time, 3),
                         do_steps=r.do_steps,
                         mean_iterations=(round(float(np.mean(r.iterations)), 3)
                                          if r.iterations else ""),
                         rms_front_acceleration=float(np.sqrt(np.mean(acc ** 2))),
                         rel_rms_error_front_acceleration=err_a,
                         max_error_FL_bolster_displacement_m=err_y,
                         stick_intervals=int(sum(r[f"{s}.stick_count"][-1] for s in v.SHORT)),
                         friction_energy_J=float(sum(r[f"{s}.friction_energy"][-1]
                                                     for s in v.SHORT))))
    if ssp is not None:
        ts, rs, wall = ssp
        acc = np.asarray(rs["cb.front_acceleration"])
        # Compare at the reference's points nearest to the SSP rows' (end-of-step) times.
        idx = np.clip(np.round(ts / href).astype(int), 0, len(ref["time"]) - 1)
        keep = ts <= T + 1e-12
        err = float(np.sqrt(np.mean((acc[keep] - ref["car.front_acceleration"][idx[keep]]) ** 2)) /
                    np.sqrt(np.mean(ref["car.front_acceleration"][idx[keep]] ** 2)))
        err_y = float(np.max(np.abs(np.asarray(rs["fwFL.bolster_displacement"])[keep] -
                                    ref["FL.bolster_displacement"][idx[keep]])))
        rows.append(dict(master="fmpy.ssp (Jacobi, delayed)", step_s=a.ssp_step, wall_s=round(wall, 3),
                         do_steps=6 * len(ts), mean_iterations="",
                         rms_front_acceleration=float(np.sqrt(np.mean(acc[keep] ** 2))),
                         rel_rms_error_front_acceleration=err,
                         max_error_FL_bolster_displacement_m=err_y,
                         stick_intervals="", friction_energy_J=float(sum(
                             np.asarray(rs[f"fw{s}.friction_energy"])[keep][-1] for s in v.SHORT))))
    with open(os.path.join(a.out, "masters.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)

    # -- time series of the reference master at the master grid ------------------------------
    main_run = runs["iterative"]
    write_series(main_run, a.out)
    plots(main_run, a.out)

    print(f"\nwagon: car body {v.CAR_BODY['car_body_mass'] / 1e3:.1f} t, FRA class "
          f"{v.TRACK['track_class']} at {v.TRACK['speed'] * 3.6:.0f} km/h, {T:g} s")
    print(f"{'master':28s} {'h [ms]':>7s} {'wall [s]':>8s} {'doSteps':>8s} {'iter':>5s} "
          f"{'rms a_front':>11s} {'rel err':>9s} {'max dY_b [m]':>12s} {'sticks':>6s}")
    for r in rows:
        print(f"{r['master']:28s} {r['step_s'] * 1e3:7.3f} {r['wall_s']:8.2f} {r['do_steps']:8d} "
              f"{str(r['mean_iterations']):>5s} {r['rms_front_acceleration']:11.4f} "
              f"{r['rel_rms_error_front_acceleration']:9.2e} "
              f"{r['max_error_FL_bolster_displacement_m']:12.2e} {str(r['stick_intervals']):>6s}")
    print(f"wrote {a.out}/vehicle.csv, masters.csv and the plots")


def write_series(r, out):
    """out/vehicle.csv: every recorded column of the run `r`, one row per communication point."""
    cols = r.columns
    names = ["time"] + [k for k in cols if k != "time"]
    with open(os.path.join(out, "vehicle.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        w.writerows(zip(*[cols[k] for k in names]))


def engine_main(a):
    """--engine libcosim|ecos: the wagon in that engine, compared with fmpy.ssp at its step."""
    import time
    T, h = a.stop_time, a.ssp_step
    r = vehicle_engines.run(a.engine, T, h, proxy=a.proxyfmu)
    row = dict(engine=r.master, step_s=h, stop_time_s=T, wall_s=round(r.wall_time, 3),
               do_steps=r.do_steps, diverged_at_s="" if r.diverged_at is None else r.diverged_at,
               stick_counts=" ".join(str(int(r[f"{s}.stick_count"][-1])) for s in v.SHORT))
    if not a.no_ssp:
        t0 = time.perf_counter()
        try:
            ts, rs = vehicle_ssp.run_ssp(vehicle_ssp.write_ssp(), T, h)
            c = vehicle_engines.compare_with_ssp(r, ts, rs)
            row.update(fmpy_ssp_wall_s=round(time.perf_counter() - t0, 3),
                       fmpy_ssp_stick_counts=" ".join(map(str, c["sticks_fmpy_ssp"])),
                       compared_until_s=c["until_s"], max_dY_b_vs_fmpy_ssp_m=c["max_dY_b_m"])
        except Exception as exc:  # fmpy.ssp aborts on an FMU error (e.g. a non-finite input)
            print(f"fmpy.ssp failed at h = {h} s: {exc}", file=sys.stderr)
    with open(os.path.join(a.out, "engines.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(row))
        w.writeheader()
        w.writerow(row)
    write_series(r, a.out)
    plots(r, a.out)
    for k, x in row.items():
        print(f"{k:28s} {x}")
    print(f"wrote {a.out}/vehicle.csv, engines.csv and the plots")


def plots(r, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy.signal import welch

    t = r["time"]
    fig, ax = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    ax[0].plot(t, r["car.front_acceleration"], lw=0.6, label="above front bogie")
    ax[0].plot(t, r["car.rear_acceleration"], lw=0.6, label="above rear bogie")
    ax[0].set_ylabel("car-body acceleration [m/s²]")
    ax[0].legend(loc="upper right")
    ax[1].plot(t, r["car.bounce_displacement"] * 1e3, lw=0.8, label="bounce z [mm]")
    ax[1].plot(t, r["car.pitch_angle"] * 1e3, lw=0.8, label="pitch θ [mrad]")
    ax[1].set_xlabel("time [s]")
    ax[1].legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "car_body_acceleration.png"), dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(4, 1, figsize=(10, 9), sharex=True)
    for ax, s, name in zip(axes, v.SHORT, v.SIDES):
        y = r[f"{s}.bolster_displacement"] * 1e3
        stuck = r[f"{s}.sliding_direction"] == 0
        ax.plot(t, y, lw=0.7, color="C0")
        ax.fill_between(t, y.min(), y.max(), where=stuck, color="C3", alpha=0.25, lw=0,
                        label="stuck")
        ax.set_ylabel(f"{name}\nY_b [mm]")
    axes[0].legend(loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("suspension displacement (bolster relative to side frame), stick intervals shaded")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "suspension_displacement.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    frac = [float(np.mean(r[f"{s}.sliding_direction"] == 0)) for s in v.SHORT]
    count = [int(r[f"{s}.stick_count"][-1]) for s in v.SHORT]
    ax[0].bar(v.SHORT, frac)
    ax[0].set_ylabel("fraction of time stuck")
    ax[1].bar(v.SHORT, count, color="C1")
    ax[1].set_ylabel("stick intervals")
    fig.suptitle("stick statistics per side frame")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "stick_statistics.png"), dpi=110)
    plt.close(fig)

    dt = t[1] - t[0]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for k, label in (("car.front_acceleration", "front"), ("car.rear_acceleration", "rear"),
                     ("car.bounce_acceleration", "bounce (center of mass)")):
        f, p = welch(r[k], fs=1 / dt, nperseg=min(len(t), 2048))
        ax.semilogy(f, p, lw=0.9, label=label)
    ax.set_xlim(0, 30)
    top = max(line.get_ydata()[1:].max() for line in ax.get_lines())
    ax.set_ylim(top * 1e-4, top * 3)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("PSD [(m/s²)²/Hz]")
    ax.set_title("car-body acceleration spectrum")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "car_body_acceleration_spectrum.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
