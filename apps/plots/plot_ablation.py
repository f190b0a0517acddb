#!/usr/bin/python3
"""Bar plot of `exo ablation` results: OUT/ablation.csv -> OUT/ablation.png."""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(out):
    rows = list(csv.DictReader(open(os.path.join(out, "ablation.csv"))))
    names = []
    for r in rows:
        if r["variant"] not in names:
            names.append(r["variant"])
    # Every metric exists only for converged seeds (tracking and force are measured over the
    # ASSIST cycles after convergence), as in ablation.md; the bar label gives n converged.
    metrics = [("cycles_to_converge", "cycles to converge", True),
               ("rms_tracking_deg", "RMS θh−θe [deg]", True),
               ("rms_force_n", "RMS F_int [N]", True)]
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    for ax, (key, label, only_conv) in zip(axes, metrics):
        means, sds = [], []
        for n in names:
            v = [float(r[key]) for r in rows if r["variant"] == n and
                 (not only_conv or r["converged"] == "1")]
            m = sum(v) / len(v) if v else math.nan
            sd = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else 0
            means.append(m)
            sds.append(sd)
        ax.bar(range(len(names)), means, yerr=sds, capsize=3, color="tab:blue")
        ax.set_xticks(range(len(names)))
        conv = [sum(1 for r in rows if r["variant"] == n and r["converged"] == "1") for n in names]
        tot = [sum(1 for r in rows if r["variant"] == n) for n in names]
        ax.set_xticklabels([f"{n} ({c}/{t})" for n, c, t in zip(names, conv, tot)],
                           rotation=30, ha="right", fontsize=8)
        ax.set_title(label)
        ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "ablation.png"), dpi=120)
    print("ablation plot written")


if __name__ == "__main__":
    main(sys.argv[1])
