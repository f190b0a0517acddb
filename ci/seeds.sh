#!/usr/bin/env bash
# One scenario over seeds 1..N, two runs at a time, and a Markdown row of mean ± sd over the
# converged seeds: how the docs' multi-seed tables were measured.
# Usage: ci/seeds.sh SCENARIO.toml N [exo sim options, e.g. --set human.amplitude_cv=0.10]
# Needs a built dev preset (ci/test.sh or ci/main.sh). Runs land in out/seeds/<name>/<seed>.
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 2 ] || { echo "usage: ci/seeds.sh SCENARIO.toml N [exo sim options]" >&2; exit 2; }
scenario=$1 n=$2
shift 2
exo=build/dev/apps/exo/exo
[ -x "$exo" ] || { echo "ci/seeds.sh: $exo missing: build the dev preset first" >&2; exit 2; }
tag=$(basename "$scenario" .toml)$(printf '%s' "$*" | tr -c 'A-Za-z0-9._=-' '_')
dir=out/seeds/$tag
mkdir -p "$dir"
seq 1 "$n" | xargs -P 2 -I{} "$exo" sim "$scenario" --seed {} --out "$dir/{}" --quiet --no-plots "$@" >/dev/null
python3 - "$dir" "$n" "$scenario" "$*" <<'PY'
import json, statistics as st, sys
d, n, scen, opts = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
runs = [json.load(open(f"{d}/{s}/summary.json")) for s in range(1, n + 1)]
conv = [r for r in runs if r["converged"]]
def pm(k, f="%.2f"):
    v = [r[k] for r in conv]
    if not v: return "—"
    return (f % st.mean(v)) + (" ± " + (f % st.stdev(v)) if len(v) > 1 else "")
print("| scenario | options | converged | cycles to converge | updates | RMS θh − θe [deg] | RMS F_int [N] | max abs F_int [N] | cycles within ±2 N | relearn events |")
print("|---|---|---|---|---|---|---|---|---|---|")
band = [100.0 * r["assist_cycles_within_2n"] / r["assist_cycles_after_convergence"]
        for r in conv if r["assist_cycles_after_convergence"] > 0]
band_s = "%.0f %%" % st.mean(band) if band else "—"
print(f"| {scen} | {opts or '—'} | {len(conv)}/{n} | {pm('cycles_to_converge', '%.0f')} | {pm('updates', '%.0f')} | "
      f"{pm('rms_tracking_deg')} | {pm('rms_force_n')} | {pm('max_abs_force_after_convergence_n')} | {band_s} | "
      f"{sum(r['relearn_events'] for r in runs)} |")
PY
