"""Regenerates the figures of the paper reproduction (docs/paper-reproduction.md) from the
built FrictionWedge FMU, driven through fmpy (scripts/fwsweep.py).

Writes docs/figures/*.png (matplotlib, Agg) and a CSV of the plotted data for each figure,
plus docs/figures/summary.csv (steady-state metrics of every case) and
docs/figures/coefficients.csv. Usage: scripts/reproduce-paper [--processes N] [--out DIR]
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fwsweep as fw  # noqa: E402
import study as st  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

DEG = math.pi / 180
F0 = fw.omega0(fw.TABLE1) / (2 * math.pi)  # 13.5865 Hz
SERIES_DT = 5e-4      # output step of the plotted time series [s]
SERIES_T = 1.0        # plotted window 0..1 s from rest
STEADY_SAMPLES = 1000  # samples per steady-state period (paper figures)
MAP_SAMPLES = 500      # samples per steady-state period (regime maps)

#: The paper's printed coefficients (text before eq 23), with its labels.
PRINTED = {"f_up": 1.1918, "h_up": 1.0122, "l_up": 0.7561,
           "f_down": 1.3735, "h_down": 1.0369, "l_down": -0.5237}
#: Eq 23 constants as printed.
EQ23 = {"c_l2": 1.0497, "c_delta2": 0.6384, "c_f": 1.2827, "c_theta": 0.7799}

# --------------------------------------------------------------------------------------
# Case definitions
# --------------------------------------------------------------------------------------

RK4_FREQUENCIES = (5.0, 7.0)  # 5 Hz as asked; 7 Hz where the difference is visible
PSI_FIG9 = np.round(np.linspace(0.2, 1.6, 21), 4)

SWEEPS = {
    # name: (parameter, values, to-FMU transform, label format, caption)
    "fig12": ("excitation_amplitude", [5, 10, 15, 20, 30, 40], lambda v: v * 1e-3,
              "A = {:g} mm", "Amplitude sweep at 7 Hz (paper Fig 12)"),
    "fig13": ("excitation_frequency", [2, 3, 4, 5, 6, 7, 8, 9, 10], float,
              "f = {:g} Hz", "Frequency sweep at A = 15 mm (paper Fig 13)"),
    "fig14": ("bolster_spring_stiffness", [2500, 3500, 4500, 5101.2, 5500, 6500], float,
              "$K_b$ = {:g} N/m", "Bolster stiffness at 15 mm / 7 Hz (paper Fig 14)"),
    "fig15": ("bolster_mass", [0.1, 0.3, 0.5, 0.7, 0.9, 1.1, 1.3], float,
              "$M_b$ = {:g} kg", "Bolster mass at 15 mm / 7 Hz (paper Fig 15)"),
    "fig16": ("friction_coefficient", [0.12, 0.20, 0.29, 0.36, 0.44], float,
              "μ = {:g}", "Friction coefficient (both faces) at 15 mm / 7 Hz (paper Fig 16)"),
    "fig17": ("side_frame_angle", ["-4", "-2", "0-", "0+", "2", "4", "6"], None,
              "γ = {}°", "Side-frame angle at 15 mm / 7 Hz (paper Fig 17); "
              "0± = ±1e-6 rad"),
    "fig18": ("wedge_angle", [20, 30, 37.5, 45, 55, 70], lambda v: v * DEG,
              "α = {:g}°", "Wedge angle at 15 mm / 7 Hz (paper Fig 18)"),
}

#: The two regime maps: studies of scripts/study (examples/*.toml), run by the same runner.
MAPS = {"map_af": fw.ROOT / "examples" / "map_amplitude_frequency.toml",
        "map_ma": fw.ROOT / "examples" / "map_friction_wedge_angle.toml"}


def gamma_value(v: str) -> float:
    if v == "0+":
        return 1e-6
    if v == "0-":
        return -1e-6
    return float(v) * DEG


def sweep_params(name: str, value) -> dict:
    par, _vals, tr, _lab, _cap = SWEEPS[name]
    p = {"excitation_amplitude": 0.015, "excitation_frequency": 7.0}
    if par == "friction_coefficient":
        p["friction_coefficient_wedge_side_frame"] = value
        p["friction_coefficient_wedge_bolster"] = value
    elif par == "side_frame_angle":
        p["side_frame_angle"] = gamma_value(value)
    else:
        p[par] = tr(value)
    return p


def build_tasks():
    """All cases: (key, function, kwargs); series first (they take longest)."""
    series, steady = [], []

    def add(key, params, with_series=True, samples=STEADY_SAMPLES, t_end=SERIES_T,
            dt=SERIES_DT):
        if with_series:
            series.append((("series",) + key, "simulate",
                           {"params": params, "t_end": t_end, "dt": dt}))
        steady.append((("steady",) + key, "steady_state",
                       {"params": params, "samples": samples}))

    # fig 10 (5 Hz): finely sampled steady period for the spectrum
    add(("fig10",), {"excitation_frequency": 5.0, "excitation_amplitude": 0.015},
        with_series=False, samples=4000)
    for f in (5.0, 7.0, 10.0):
        add(("fig11", f), {"excitation_frequency": f, "excitation_amplitude": 0.015})
    for name, (_par, vals, *_rest) in SWEEPS.items():
        for v in vals:
            add((name, v), sweep_params(name, v))
    # RK4 against the exact method: 5 Hz, 15 mm, 1 s
    for f in RK4_FREQUENCIES:
        for method in (0, 1):
            series.append((("series", "rk4", f, method), "simulate",
                           {"params": {"excitation_frequency": f, "excitation_amplitude": 0.015,
                                       "solver_method": method},
                            "t_end": 1.0, "dt": 2e-4}))
    for psi in PSI_FIG9:
        add(("fig09", float(psi)), {"excitation_amplitude": 0.015,
                                    "excitation_frequency": float(psi) * F0},
            with_series=False)
    calc = [(("calc", "table1"), "calculated", {"params": {"excitation_frequency": 5.0}}),
            (("calc", "gamma-4"), "calculated",
             {"params": {"side_frame_angle": -4 * DEG, "excitation_frequency": 5.0}})]
    return series + steady + calc


# --------------------------------------------------------------------------------------
# Output helpers
# --------------------------------------------------------------------------------------

SCALARS = ["frequency", "amplitude", "a", "psi", "converged", "periods", "max_dy",
           "stick_fraction", "stick_intervals_per_period", "pattern", "contact_lost",
           "min_normal_force_side_frame", "min_normal_force_bolster", "mean", "rms",
           "rms_with_offset", "y_min", "y_max", "peak_to_peak", "isolation_rate",
           "isolation_rate_with_offset", "harmonic_balance_amplitude",
           "harmonic_balance_phase", "harmonic_balance_isolation_rate", "error"]


def fmt(v):
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v))
    if isinstance(v, float):
        return f"{v:.7g}"
    return "" if v is None else str(v)


def write_csv(path: Path, header, rows):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for r in rows:
            w.writerow([fmt(x) for x in r])


def shade(ax, t, sticking, contact_lost=None, color="tab:blue"):
    for a, b in fw.stick_intervals(t, sticking):
        ax.axvspan(a, b, color=color, alpha=0.22, lw=0)
    if contact_lost is not None:
        for a, b in fw.stick_intervals(t, contact_lost):
            ax.axvspan(a, b, facecolor="none", edgecolor="tab:red", hatch="///", lw=0,
                       alpha=0.6)


LEGEND_SHADES = [Patch(color="tab:blue", alpha=0.22, label="sticking"),
                 Patch(facecolor="none", edgecolor="tab:red", hatch="///",
                       label="contact lost (N < 0)")]


def steady_note(r: dict) -> str:
    if "error" in r:
        return "rejected by the FMU: " + r["error"][:60]
    s = (f"steady: stick {100 * r['stick_fraction']:.1f} % of T ({r['pattern']}), "
         f"p-p {1e3 * r['peak_to_peak']:.2f} mm")
    if r["contact_lost"]:
        s += ", contact lost"
    if not r["converged"]:
        s += f", NOT converged (max dY {r['max_dy']:.1e} m)"
    return s


def series_figure(out: Path, name: str, title: str, labels, series, steady):
    n = len(labels)
    fig, axes = plt.subplots(n, 1, figsize=(11, 1.6 * n + 1.0), sharex=True)
    axes = np.atleast_1d(axes)
    cols, header = None, ["time_s"]
    for ax, lab, s, r in zip(axes, labels, series, steady):
        if s is None or "error" in s:
            ax.text(0.5, 0.5, f"{lab}: {steady_note(r)}", transform=ax.transAxes,
                    ha="center", va="center")
            ax.set_yticks([])
            continue
        t = s["time"]
        ax.plot(t, 1e3 * s["bolster_displacement"], color="k", lw=1.0)
        shade(ax, t, s["sticking"], s["contact_lost"])
        ax.set_ylabel("$Y_b$ [mm]")
        ax.set_title(lab, loc="left", fontsize=9, fontweight="bold", pad=2)
        ax.set_title(steady_note(r), loc="right", fontsize=8, pad=2)
        ax.grid(alpha=0.3)
        if cols is None:
            cols = [t]
        tag = lab.replace(" ", "").replace("$", "")
        header += [f"Yb_mm[{tag}]", f"sticking[{tag}]", f"contact_lost[{tag}]"]
        cols += [1e3 * s["bolster_displacement"], s["sticking"].astype(int),
                 s["contact_lost"].astype(int)]
    axes[-1].set_xlabel("t [s] (from rest, $Y_b(0) = 0$)")
    axes[-1].set_xlim(0, SERIES_T)
    fig.suptitle(title, fontsize=11)
    fig.legend(handles=LEGEND_SHADES, loc="upper right", fontsize=8, ncol=2)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    fig.savefig(out / f"{name}.png", dpi=110)
    plt.close(fig)
    if cols is not None:
        rows = zip(*[np.asarray(c) for c in cols])
        write_csv(out / f"{name}.csv", header, rows)


def summary_rows(results):
    rows = []
    for key, r in sorted(results.items(), key=lambda kv: str(kv[0])):
        if key[0] != "steady":
            continue
        rows.append(["/".join(str(k) for k in key[1:])] + [r.get(c) for c in SCALARS])
    return rows


# --------------------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------------------

def hb_eq19(psi, a, c):
    """Eq 19 from the FMU's coefficients: amplitude y and T_s (dB); NaN without solution."""
    lsum = c["coefficient_l_up"] + c["coefficient_l_down"]
    fm = 0.5 * (c["coefficient_f_up"] + c["coefficient_f_down"])
    delta = (c["coefficient_l_up"] - c["coefficient_l_down"]
             + c["coefficient_h_up"] - c["coefficient_h_down"])
    num = (a * psi ** 2 * lsum / 2) ** 2 - 4 * delta ** 2 / math.pi ** 2
    if num <= 0 or fm == psi ** 2:
        return math.nan, math.nan
    y = math.sqrt(num) / abs(fm - psi ** 2)
    return y, 20 * math.log10(y / (a * psi ** 2))


def hb_eq23_printed(psi, a):
    num = -EQ23["c_delta2"] + EQ23["c_l2"] * a ** 2 * psi ** 4
    if num <= 0:
        return math.nan
    y = math.sqrt(num / (EQ23["c_f"] - psi ** 2) ** 2)
    return 20 * math.log10(y / (a * psi ** 2))


def fig09(out, results, calc):
    rows = []
    for psi in PSI_FIG9:
        r = results[("steady", "fig09", float(psi))]
        a = r["a"]
        hb_fmu = r["harmonic_balance_isolation_rate"] if r["harmonic_balance_amplitude"] > 0 \
            else math.nan
        _, hb19 = hb_eq19(r["psi"], a, calc)
        rows.append([float(psi), r["frequency"], a, hb_fmu, hb19, hb_eq23_printed(r["psi"], a),
                     r["isolation_rate"], r["isolation_rate_with_offset"],
                     r["stick_fraction"], r["pattern"], r["contact_lost"], r["converged"],
                     r["max_dy"], r["mean"], r["rms"]])
    header = ["psi", "frequency_hz", "a", "Ts_hb_fmu_db", "Ts_hb_eq19_db",
              "Ts_hb_eq23_printed_db", "Ts_num_about_mean_db", "Ts_num_with_offset_db",
              "stick_fraction", "pattern", "contact_lost", "converged", "max_dy_m",
              "mean_m", "rms_about_mean_m"]
    write_csv(out / "fig09.csv", header, rows)
    R = np.array([[x if not isinstance(x, str) else np.nan for x in r[:9]] for r in rows],
                 dtype=float)
    psi, hb, num, numoff = R[:, 0], R[:, 3], R[:, 6], R[:, 7]
    cl = np.array([r[10] for r in rows])
    conv = np.array([r[11] for r in rows])
    perm = np.array([r[9] == "permanent" for r in rows])
    fig, ax = plt.subplots(figsize=(9, 5.2))
    fine = np.linspace(0.2, 1.6, 600)
    ax.plot(fine, [hb_eq19(p, R[0, 2], calc)[1] for p in fine], color="tab:orange", lw=1.6,
            label="harmonic balance, eq 19 with the FMU's coefficients")
    ax.plot(fine, [hb_eq23_printed(p, R[0, 2]) for p in fine], color="tab:brown", lw=1,
            ls=":", label="eq 23 with the printed constants")
    ax.plot(psi, hb, "s", mfc="none", color="tab:orange", ms=7,
            label="FMU harmonic_balance_isolation_rate")
    num_plot = np.where(perm, np.nan, num)
    ax.plot(psi, num_plot, "o-", color="tab:blue", ms=5, lw=1,
            label="numerical (exact solver), RMS about the mean")
    ax.plot(psi, numoff, "^--", color="tab:green", ms=5, lw=1,
            label="numerical, RMS including the static offset")
    ylo = -25
    if perm.any():
        ax.plot(psi[perm], np.full(perm.sum(), ylo + 1.5), "v", color="tab:blue", ms=8,
                label="numerical permanently stuck (RMS about mean = 0, $-\\infty$ dB)")
    ax.plot(psi[cl], numoff[cl], "x", color="tab:red", ms=9, mew=1.5,
            label="contact lost in the steady state (model invalid)")
    if (~conv).any():
        ax.plot(psi[~conv], num[~conv], "D", mfc="none", color="k", ms=10,
                label="not converged to a period-1 steady state")
    ax.axvline(math.sqrt(0.5 * (calc["coefficient_f_up"] + calc["coefficient_f_down"])),
               color="grey", lw=0.8, ls="--",
               label="HB resonance $\\psi^2 = (f^+ + f^-)/2$")
    ax.set_ylim(ylo, 32)
    ax.set_xlim(0.18, 1.62)
    ax.set_xlabel("$\\psi = \\omega/\\omega_0$")
    ax.set_ylabel("isolation rate $T_s$ [dB] (eq 22)")
    ax.set_title("Fig 9: isolation rate at a = 11.14 (A = 15 mm), HB vs numerical")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5, loc="upper left")
    fig.tight_layout()
    fig.savefig(out / "fig09.png", dpi=110)
    plt.close(fig)


def fig10(out, results):
    r = results[("steady", "fig10")]
    P = r["period"]
    f = r["frequency"]
    T = 1 / f
    w = 2 * math.pi * f
    A_hb, th = r["harmonic_balance_amplitude"], r["harmonic_balance_phase"]
    n = len(P["time"])
    # the period sampled at t_k = k T/n (k = 1..n); roll to k = 0..n-1 (periodic)
    y = np.roll(P["bolster_displacement"], 1)
    s = np.roll(P["sticking"], 1)
    t1 = np.arange(n) * T / n
    reps = 3
    t = np.concatenate([t1 + k * T for k in range(reps)])
    yy, ss = np.tile(y, reps), np.tile(s, reps)
    y_hb = r["mean"] + A_hb * np.cos(w * t + th)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(10, 7.5))
    ax1.plot(t, 1e3 * yy, "k", lw=1.2, label="numerical (exact solver), steady state")
    ax1.plot(t, 1e3 * y_hb, color="tab:orange", lw=1.2,
             label="HB: mean(numerical) + harmonic_balance_amplitude·cos(ωt + θ)")
    shade(ax1, t, ss)
    ax1.set_xlabel("t − t₀ [s] (three steady-state periods; phase of $Y_s = A\\cos\\omega t$)")
    ax1.set_ylabel("$Y_b$ [mm]")
    ax1.set_title(f"Fig 10(a): a = {r['a']:.2f}, ψ = {r['psi']:.3f} (A = 15 mm, 5 Hz); "
                  f"HB offset = numerical mean {1e3 * r['mean']:.3f} mm (HB has no constant term)",
                  fontsize=9)
    ax1.legend(handles=ax1.get_legend_handles_labels()[0] + LEGEND_SHADES[:1], fontsize=8,
               loc="lower right")
    ax1.grid(alpha=0.3)
    # line spectrum of the periodic response (harmonics of f)
    X = np.fft.rfft(y) / n
    amp = np.abs(X)
    amp[1:] *= 2
    freqs = np.arange(len(X)) * f
    kmax = 30
    ax2.vlines(freqs[1:kmax + 1], 0, 1e3 * amp[1:kmax + 1], color="k", lw=2.2,
               label="numerical: harmonics of the steady-state period")
    ax2.plot([f], [1e3 * A_hb], "o", color="tab:orange", ms=8,
             label=f"HB: single line, {1e3 * A_hb:.3f} mm at {f:g} Hz")
    ax2.set_xlim(0, (kmax + 0.5) * f)
    ax2.set_xlabel("frequency [Hz]")
    ax2.set_ylabel("amplitude of $Y_b$ [mm]")
    ax2.set_yscale("log")
    ax2.set_ylim(1e-4, 5)
    ax2.set_title(f"Fig 10(b): amplitude spectrum (DC = mean = {1e3 * r['mean']:.3f} mm not shown)",
                  fontsize=9)
    ax2.legend(fontsize=8)
    ax2.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(out / "fig10.png", dpi=110)
    plt.close(fig)
    write_csv(out / "fig10_time.csv", ["t_s", "Yb_num_mm", "Yb_hb_mm", "sticking"],
              zip(t, 1e3 * yy, 1e3 * y_hb, ss.astype(int)))
    write_csv(out / "fig10_spectrum.csv", ["harmonic", "frequency_hz", "amplitude_num_mm",
                                           "amplitude_hb_mm"],
              [[k, freqs[k], 1e3 * amp[k], 1e3 * A_hb if k == 1 else 0.0]
               for k in range(0, kmax + 1)])
    return {"harmonics_mm": 1e3 * amp[:8]}


def fig11(out, results):
    fs = (10.0, 7.0, 5.0)  # the paper's panel order (a) 10 Hz, (b) 7 Hz, (c) 5 Hz
    series_figure(out, "fig11", "Fig 11: A = 15 mm at (a) 10 Hz, (b) 7 Hz, (c) 5 Hz",
                  [f"({c}) f = {f:g} Hz" for c, f in zip("abc", fs)],
                  [results[("series", "fig11", f)] for f in fs],
                  [results[("steady", "fig11", f)] for f in fs])


def sweep_figures(out, results):
    for name, (_par, vals, _tr, lab, cap) in SWEEPS.items():
        shown = [lab.format({"0-": "0⁻", "0+": "0⁺"}.get(v, v)) if isinstance(v, str)
                 else lab.format(v) for v in vals]
        series_figure(out, name, cap, shown,
                      [results.get(("series", name, v)) for v in vals],
                      [results[("steady", name, v)] for v in vals])
        rows = []
        for v in vals:
            r = results[("steady", name, v)]
            rows.append([v] + [r.get(c) for c in SCALARS])
        write_csv(out / f"{name}_steady.csv", ["value"] + SCALARS, rows)


def fig_rk4(out, results):
    fig, axes = plt.subplots(2 * len(RK4_FREQUENCIES), 1, figsize=(10, 10), sharex=True)
    stats, cols, header = {}, None, ["t_s"]
    for i, f in enumerate(RK4_FREQUENCIES):
        ex, rk = results[("series", "rk4", f, 0)], results[("series", "rk4", f, 1)]
        t = ex["time"]
        d = rk["bolster_displacement"] - ex["bolster_displacement"]
        ax1, ax2 = axes[2 * i], axes[2 * i + 1]
        ax1.plot(t, 1e3 * ex["bolster_displacement"], "k", lw=1.4,
                 label="exact (solver_method = 0)")
        ax1.plot(t, 1e3 * rk["bolster_displacement"], color="tab:orange", lw=1, ls="--",
                 label="paper's RK4, Δτ = 0.001 (solver_method = 1)")
        shade(ax1, t, ex["sticking"])
        ax1.set_ylabel("$Y_b$ [mm]")
        ax1.legend(fontsize=8, loc="lower right")
        ax1.grid(alpha=0.3)
        ax1.set_title(f"A = 15 mm, {f:g} Hz, 1 s from rest (stick intervals of the exact run "
                      "shaded)", fontsize=9, loc="left")
        ax2.plot(t, 1e9 * d, color="tab:red", lw=1)
        ax2.set_ylabel("RK4 − exact [nm]")
        ax2.grid(alpha=0.3)
        mism = float(np.mean(ex["sticking"] != rk["sticking"]))
        stats[f] = {"max_abs_diff_nm": float(1e9 * np.max(np.abs(d))),
                    "final_diff_nm": float(1e9 * d[-1]), "stick_flag_mismatch": mism}
        ax2.set_title(f"{f:g} Hz: max |RK4 − exact| = {stats[f]['max_abs_diff_nm']:.3g} nm; "
                      f"stick flag differs at {100 * mism:.2f} % of the samples",
                      fontsize=9, loc="left")
        if cols is None:
            cols = [t]
        header += [f"Yb_exact_mm[{f:g}Hz]", f"Yb_rk4_mm[{f:g}Hz]", f"diff_nm[{f:g}Hz]",
                   f"sticking_exact[{f:g}Hz]", f"sticking_rk4[{f:g}Hz]"]
        cols += [1e3 * ex["bolster_displacement"], 1e3 * rk["bolster_displacement"], 1e9 * d,
                 ex["sticking"].astype(int), rk["sticking"].astype(int)]
    axes[-1].set_xlabel("t [s]")
    fig.suptitle("The paper's RK4 (solver_method = 1) against the exact solver", fontsize=11)
    fig.tight_layout()
    fig.savefig(out / "rk4.png", dpi=110)
    plt.close(fig)
    write_csv(out / "rk4.csv", header, zip(*cols))
    return stats


def regime_map(out, name, results, xkey, xs, ykey, ys, xlabel, ylabel, title, keyfn):
    """The map (study.regime_map, the one drawn by scripts/study too) and its CSV."""
    st.regime_map(out / f"{name}.png", xs, ys, lambda x, y: results[keyfn(x, y)], xlabel,
                  ylabel, title)
    rows = [[xv, yv] + [results[keyfn(xv, yv)].get(c) for c in SCALARS]
            for yv in ys for xv in xs]
    write_csv(out / f"{name}.csv", [xkey, ykey] + SCALARS, rows)


def run_maps(client, results, out_studies=None):
    """The regime maps as studies (resumable, in out/studies): their rows into ``results``
    under ("steady", map, y, x) as fwsweep.steady_state gives them; returns the grids."""
    grids = {}
    for tag, path in MAPS.items():
        study = st.Study.load(path)
        df, _store, _n = st.run_study(study, client, out_studies, plots=False)
        y, x = list(study.axes)
        for r in st.row_dicts(df):
            results[("steady", tag, float(r[y]), float(r[x]))] = r
        grids[tag] = (sorted(df[x].unique().tolist()), sorted(df[y].unique().tolist()))
    return grids


def coefficients_csv(out, calc, calc_m4):
    names = ["f_up", "h_up", "l_up", "f_down", "h_down", "l_down"]
    ours = {n: calc[f"coefficient_{n}"] for n in names}
    rows = [["ours (FMU)"] + [ours[n] for n in names],
            ["printed (paper, its labels)"] + [PRINTED[n] for n in names],
            ["FMU at gamma = -4 deg"] + [calc_m4[f"coefficient_{n}"] for n in names]]
    lsum = ours["l_up"] + ours["l_down"]
    delta = ours["l_up"] - ours["l_down"] + ours["h_up"] - ours["h_down"]
    eq23 = [(lsum / 2) ** 2, 4 * delta ** 2 / math.pi ** 2,
            (ours["f_up"] + ours["f_down"]) / 2, 4 * delta / (math.pi * lsum)]
    rows.append(["eq 23 constants from FMU coefficients (1.0497, 0.6384, 1.2827, 0.7799)"]
                + eq23 + ["", ""])
    rows.append(["FMU HB at 5 Hz / 15 mm: amplitude_m, phase_rad, Ts_db",
                 calc["harmonic_balance_amplitude"], calc["harmonic_balance_phase"],
                 calc["harmonic_balance_isolation_rate"], "", "", ""])
    write_csv(out / "coefficients.csv", ["row"] + names, rows)


# --------------------------------------------------------------------------------------

def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--processes", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--out", type=Path, default=fw.ROOT / "docs" / "figures")
    ap.add_argument("--studies", type=Path, default=fw.ROOT / "out" / "studies",
                    help="where the maps' study results go (resumed from there)")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    tasks = build_tasks()
    client = st.make_client(workers=args.processes, quiet=True)
    try:
        link = st.dashboard(client)
        print(f"{len(tasks)} cases and two maps on {args.processes} Dask workers"
              + (f" (dashboard {link})" if link else ""), file=sys.stderr)
        results = st.run_tasks(tasks, client)
        grids = run_maps(client, results, args.studies)
    finally:
        st.close_client(client)
    t_sim = time.perf_counter() - t0
    calc, calc_m4 = results[("calc", "table1")], results[("calc", "gamma-4")]
    print("plotting ...", file=sys.stderr)
    fig09(out=args.out, results=results, calc=calc)
    h10 = fig10(args.out, results)
    fig11(args.out, results)
    sweep_figures(args.out, results)
    rk = fig_rk4(args.out, results)
    (f_af, a_af), (al_ma, mu_ma) = grids["map_af"], grids["map_ma"]
    regime_map(args.out, "map_amplitude_frequency", results, "frequency_hz",
               f_af, "amplitude_mm", a_af,
               "excitation frequency f [Hz]", "excitation amplitude A [mm]",
               "Stick regime over amplitude × frequency (Table 1; steady state from rest)",
               lambda x, y: ("steady", "map_af", float(y), float(x)))
    regime_map(args.out, "map_friction_wedge_angle", results, "alpha_deg",
               al_ma, "mu", mu_ma, "wedge angle α [°]",
               "friction coefficient μ (both faces)",
               "Stick regime over friction coefficient × wedge angle (15 mm, 7 Hz)",
               lambda x, y: ("steady", "map_ma", float(y), float(x)))
    coefficients_csv(args.out, calc, calc_m4)
    write_csv(args.out / "summary.csv", ["case"] + SCALARS, summary_rows(results))
    steady = [r for k, r in results.items() if k[0] == "steady" and "error" not in r]
    n_nc = sum(not r["converged"] for r in steady)
    wall = time.perf_counter() - t0
    print(f"simulation {t_sim:.1f} s, total {wall:.1f} s; {len(steady)} steady states "
          f"({n_nc} not converged); fig10 harmonics [mm] "
          f"{np.array2string(h10['harmonics_mm'], precision=4)}; RK4 max |diff| [nm] "
          f"{ {f: round(v['max_abs_diff_nm'], 3) for f, v in rk.items()} }; "
          f"figures in {args.out}")


if __name__ == "__main__":
    main()
