#!/usr/bin/python3
"""Where the tracking error of one `exo sim` run comes from, by gait phase (a Markdown table).

Usage: /usr/bin/python3 apps/plots/error_by_phase.py OUT_DIR FREQ_HZ [BINS]

Over the ASSIST ticks of OUT_DIR/ticks.csv it splits theta_h - theta_e into the trajectory's
part (theta_h - theta_d: what the learned DMP misses of the wearer) and the tracking part
(theta_d - theta_e: what TDE-CFONTSM misses of the DMP), per bin of the wearer's own cycle phase
t * FREQ_HZ (the sim's metronome, phase0 = 0). It also gives the spread of the AFO's phase
against that metronome, after removing its constant offset (the AFO anchors phi = 0 at the
fundamental's minimum, not at the file's heel strike). docs/strategy.md, session 5.
"""
import csv
import math
import sys


def main(out, f0, nbins):
    rows = csv.reader(open(f"{out}/ticks.csv"))
    head = next(rows)
    col = {h.split(" [")[0]: i for i, h in enumerate(head)}
    data = []
    for r in rows:
        if int(float(r[col["mode"]])) != 2:  # Mode::kAssist
            continue
        t = float(r[col["t"]])
        data.append((t, float(r[col["theta_h"]]), float(r[col["theta_e"]]),
                     float(r[col["theta_d"]]), float(r[col["force"]]), float(r[col["phase"]])))
    if not data:
        sys.exit(f"{out}/ticks.csv: no ASSIST ticks")
    # Circular mean of the AFO phase minus the metronome phase = the anchor's constant offset.
    pe = [p - 2 * math.pi * ((f0 * t) % 1.0) for t, _, _, _, _, p in data]
    off = math.atan2(sum(math.sin(x) for x in pe), sum(math.cos(x) for x in pe))
    pe = [math.remainder(x - off, 2 * math.pi) for x in pe]
    bins = [[] for _ in range(nbins)]
    for (t, th, te, td, f, _), e in zip(data, pe):
        bins[min(int(((f0 * t) % 1.0) * nbins), nbins - 1)].append((th - te, th - td, td - te, f, e))

    def rms(v):
        return math.sqrt(sum(x * x for x in v) / len(v)) if v else float("nan")

    deg = 180.0 / math.pi
    print("| wearer phase | RMS θh − θe [deg] | mean θh − θe [deg] | RMS θh − θd [deg] | "
          "RMS θd − θe [deg] | AFO phase error sd [rad] | max abs F_int [N] |")
    print("|---|---|---|---|---|---|---|")
    for k, b in enumerate(bins):
        if not b:
            continue
        col_ = list(zip(*b))
        me = sum(col_[4]) / len(b)
        sd = math.sqrt(sum((x - me) ** 2 for x in col_[4]) / len(b))
        print(f"| {k / nbins:.2f}–{(k + 1) / nbins:.2f} | {rms(col_[0]) * deg:.2f} | "
              f"{sum(col_[0]) / len(b) * deg:+.2f} | {rms(col_[1]) * deg:.2f} | "
              f"{rms(col_[2]) * deg:.2f} | {sd:.3f} | {max(abs(x) for x in col_[3]):.2f} |")
    allv = list(zip(*[x for b in bins for x in b]))
    me = sum(allv[4]) / len(allv[4])
    sd = math.sqrt(sum((x - me) ** 2 for x in allv[4]) / len(allv[4]))
    print(f"| all | {rms(allv[0]) * deg:.2f} | {sum(allv[0]) / len(allv[0]) * deg:+.2f} | "
          f"{rms(allv[1]) * deg:.2f} | {rms(allv[2]) * deg:.2f} | {sd:.3f} | "
          f"{max(abs(x) for x in allv[3]):.2f} |")


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], float(sys.argv[2]), int(sys.argv[3]) if len(sys.argv) > 3 else 10)
