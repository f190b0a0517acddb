#!/usr/bin/python3
"""Plots of one `exo sim` run, mirroring the paper's figures.

Usage: /usr/bin/python3 apps/plots/plot_sim.py OUT_DIR
Reads OUT_DIR/{ticks,cycles,updates}.csv and writes
  cost.png      cost per gait cycle (Fig. 3 / 7 / 11)
  latent.png    latent parameters per update (Fig. 4 / 8 / 12)
  tracking.png  desired vs human vs exo knee angle (Fig. 5 / 9 / 13)
  force.png     interaction force (Fig. 10 / 14)
Only Debian's matplotlib (/usr/bin/python3) is assumed.
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head = [h.split(" [")[0] for h in rows[0]]
    cols = {h: [] for h in head}
    for r in rows[1:]:
        for h, v in zip(head, r):
            cols[h].append(float(v) if v not in ("", "nan") else math.nan)
    return cols


def time_series(out, name, t, y, ylabel, title, band=None):
    """One whole-run signal against time, saved as OUT/NAME; band draws ±band lines."""
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(t, y, lw=0.6)
    if band is not None:
        ax.axhline(band, color="r", ls=":", lw=1)
        ax.axhline(-band, color="r", ls=":", lw=1)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, name), dpi=120)
    plt.close(fig)


def main(out):
    ticks = read(os.path.join(out, "ticks.csv"))
    cycles = read(os.path.join(out, "cycles.csv"))
    up_path = os.path.join(out, "updates.csv")
    updates = read(up_path) if os.path.exists(up_path) else None
    deg = 180.0 / math.pi

    fig, ax = plt.subplots(figsize=(7, 3.5))
    modes = cycles["mode"]
    for m, lab, col in ((1, "rollout (zero-force)", "tab:blue"), (2, "assist", "tab:green")):
        xs = [c for c, mm in zip(cycles["cycle"], modes) if mm == m]
        ys = [v for v, mm in zip(cycles["cost"], modes) if mm == m]
        if xs:
            ax.semilogy(xs, ys, ".", color=col, label=lab, ms=4)
    if updates:
        ax.semilogy(updates["cycle"], updates["batch_cost"], "-", color="k", lw=1,
                    label="batch mean (per update)")
    ax.set_xlabel("gait cycle")
    ax.set_ylabel("cycle cost R [rad²]")
    ax.set_title("Cost per gait cycle")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "cost.png"), dpi=120)
    plt.close(fig)

    if updates:
        fig, ax = plt.subplots(figsize=(7, 3.5))
        keys = [k for k in updates if k.startswith("z")]
        for k in keys[:10]:
            ax.plot(updates["update"], updates[k], "-o", ms=3, label=k)
        ax.set_xlabel("update")
        ax.set_ylabel("latent parameter")
        ax.set_title("Latent policy parameters per update")
        ax.grid(True, alpha=0.3)
        ax.legend(ncol=5, fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "latent.png"), dpi=120)
        plt.close(fig)

    t = ticks["t"]
    # Last ~3 gait cycles of the run for the tracking/force figures.
    f = [v for v in ticks["freq"] if v > 0]
    span = 3.0 / f[-1] if f else 30.0
    i0 = next((i for i, v in enumerate(t) if v >= t[-1] - span), 0)
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(t[i0:], [v * deg for v in ticks["theta_d"][i0:]], "--", label="desired θd (DMP)")
    ax.plot(t[i0:], [v * deg for v in ticks["theta_h"][i0:]], "-", label="human θh")
    ax.plot(t[i0:], [v * deg for v in ticks["theta_e"][i0:]], "-", label="exo θe", lw=1)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("knee angle [deg]")
    ax.set_title("Tracking performance (end of run)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "tracking.png"), dpi=120)
    plt.close(fig)

    # The paper's Fig. 10 band: F_int within [-2, 2] N after convergence.
    time_series(out, "force.png", t, ticks["force"], "F_int [N]", "Interaction force",
                band=2.0)
    if "amp_scale" in ticks:
        # The tracked amplitude scale r of the DMP cycle (θd = g + r (y − g)).
        time_series(out, "amplitude.png", t, ticks["amp_scale"], "amplitude scale r [1]",
                    "Amplitude tracking of the DMP cycle")
    print(f"plots written to {out}")


if __name__ == "__main__":
    main(sys.argv[1])
