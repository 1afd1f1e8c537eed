"""Simulate the FrictionWedge FMU with fmpy, write a CSV and a plot, print a summary."""

import argparse
import csv
import os
import time

import fmpy
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import fmudriver  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FMU = str(fmudriver.fmu_path("FrictionWedge"))
OUTPUTS = [
    "bolster_displacement", "bolster_velocity", "bolster_acceleration",
    "excitation_displacement", "excitation_acceleration",
    "normal_force_wedge_side_frame", "friction_force_wedge_side_frame",
    "normal_force_wedge_bolster", "friction_force_wedge_bolster",
    "force_on_side_frame", "friction_energy", "sticking", "stick_count",
    "sliding_direction", "contact_lost",
]


def stick_intervals(t, sticking):
    """(start, end) pairs of the intervals where `sticking` is true."""
    out, start = [], None
    for ti, s in zip(t, sticking):
        if s and start is None:
            start = ti
        elif not s and start is not None:
            out.append((start, ti))
            start = None
    if start is not None:
        out.append((start, t[-1]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--amplitude", type=float, default=0.015, help="excitation amplitude [m]")
    ap.add_argument("--frequency", type=float, default=7.0, help="excitation frequency [Hz]")
    ap.add_argument("--stop-time", type=float, default=2.0, help="[s]")
    ap.add_argument("--step", type=float, default=1e-3, help="communication step [s]")
    ap.add_argument("--out", default=os.path.join(ROOT, "out"), help="output folder")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)

    t0 = time.perf_counter()
    r = fmpy.simulate_fmu(
        FMU, stop_time=a.stop_time, step_size=a.step, output_interval=a.step,
        start_values={"excitation_amplitude": a.amplitude, "excitation_frequency": a.frequency},
        output=OUTPUTS,
    )
    wall = time.perf_counter() - t0

    name = "default" if (a.amplitude, a.frequency) == (0.015, 7.0) else f"A{a.amplitude*1e3:g}mm_f{a.frequency:g}Hz"
    csv_path = os.path.join(a.out, f"{name}.csv")
    with open(csv_path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time"] + OUTPUTS)
        for row in r:
            w.writerow([repr(float(x)) if isinstance(x, (float, np.floating)) else int(x) for x in row])

    t = r["time"]
    y = r["bolster_displacement"] * 1e3
    ys = r["excitation_displacement"] * 1e3
    sticks = stick_intervals(t, r["sticking"])
    fig, ax = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    ax[0].plot(t, y, lw=1.2, label="bolster displacement $Y_b$ (relative)")
    for k, (s, e) in enumerate(sticks):
        ax[0].axvspan(s, e, color="tab:red", alpha=0.25, lw=0, label="stuck" if k == 0 else None)
    ax[0].set_ylabel("$Y_b$ [mm]")
    ax[0].legend(loc="upper right")
    ax[0].set_title(f"FrictionWedge FMU (fmpy): A = {a.amplitude*1e3:g} mm, f = {a.frequency:g} Hz")
    ax[1].plot(t, ys, color="gray", lw=1, label="side frame $Y_s$")
    ax[1].set_ylabel("$Y_s$ [mm]")
    ax[1].set_xlabel("time [s]")
    ax[1].legend(loc="upper right")
    fig.tight_layout()
    png_path = os.path.join(a.out, f"{name}.png")
    fig.savefig(png_path, dpi=120)

    steady = t >= t[-1] - max(1.0 / a.frequency, 0.0) * 5 if a.frequency > 0 else t >= 0
    print(f"simulated {a.stop_time:g} s in {len(t) - 1} steps of {a.step:g} s with fmpy: {wall:.3f} s wall")
    print(f"Y_b range [mm]: {y.min():.4f} .. {y.max():.4f} (last 5 periods: {y[steady].min():.4f} .. {y[steady].max():.4f})")
    print(f"stick intervals: {int(r['stick_count'][-1])}, time stuck: {sum(e - s for s, e in sticks):.4f} s "
          f"({100 * np.mean(r['sticking'][steady]):.1f} % of the last 5 periods)")
    print(f"friction energy: {r['friction_energy'][-1]:.6g} J; contact lost at {int(np.sum(r['contact_lost']))} output points")
    print(f"wrote {os.path.relpath(csv_path)} and {os.path.relpath(png_path)}")


if __name__ == "__main__":
    main()
