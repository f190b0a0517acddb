#!/usr/bin/env bash
# A batch of jitter runs, as the figures of docs/executive.md were taken: `exo_bench_jitter
# --seconds S --null`, alternating the in-process design (as shipped) with `--fresh` (each slice
# of ours in a freshly exec'd child), R runs of each. Prints one Markdown table row per run and
# the medians, and appends the raw JSON lines to the log.
#
# Usage: ci/jitter-batch.sh [--load] [--runs R] [--seconds S] [--log FILE] [-- extra bench args]
#   --load   one busy loop pinned to each CPU for the whole batch (SCHED_OTHER, as "under load"
#            in the docs); stopped when the batch ends or is interrupted.
# Needs root (SCHED_FIFO, mlockall) like the bench, and a built dev tree (ci/test.sh builds it).
# Run nothing else heavy beside it: the figures are the host's as much as ours.
set -euo pipefail
cd "$(dirname "$0")/.."
load=0 runs=4 secs=30 log=out/jitter/batch.jsonl extra=()
while (($#)); do
  case "$1" in
    --load) load=1 ;;
    --runs) runs="$2"; shift ;;
    --seconds) secs="$2"; shift ;;
    --log) log="$2"; shift ;;
    --) shift; extra=("$@"); break ;;
    *) echo "usage: $0 [--load] [--runs R] [--seconds S] [--log FILE] [-- bench args]" >&2; exit 2 ;;
  esac
  shift
done
bench=build/dev/tests/bench/exo_bench_jitter
[[ -x "$bench" ]] || { echo "$bench not built: run ci/test.sh (or cmake --build --preset dev)" >&2; exit 1; }
mkdir -p "$(dirname "$log")"

loaders=()
stop_load() { ((${#loaders[@]})) && kill "${loaders[@]}" 2>/dev/null || true; }
trap stop_load EXIT
if ((load)); then
  for ((c = 0; c < $(nproc); ++c)); do
    taskset -c "$c" sh -c 'while :; do :; done' &
    loaders+=($!)
  done
  sleep 2
fi

stamp=$(date -u +%FT%TZ)
echo "batch $stamp: load=$load runs=$runs seconds=$secs ${extra[*]:-}" >&2
rows=()
for ((i = 1; i <= runs; ++i)); do
  for mode in inproc fresh; do
    flag=(); [[ $mode == fresh ]] && flag=(--fresh)
    echo "  run $i/$runs $mode ..." >&2
    json=$("$bench" --seconds "$secs" --null "${flag[@]}" "${extra[@]}" 2>/dev/null | tail -1)
    printf '{"batch":"%s","load":%d,"run":%d,"design":"%s","result":%s}\n' \
      "$stamp" "$load" "$i" "$mode" "$json" >>"$log"
    rows+=("$mode $json")
  done
done

tmp=$(mktemp); printf '%s\n' "${rows[@]}" >"$tmp"
/usr/bin/python3 - "$tmp" <<'EOF'
import json, statistics, sys
by = {"inproc": [], "fresh": []}
print("| run | design | ours p50 / p99 [us] | cyclictest p50 / p99 [us] | ratio p50 | ratio p99 "
      "| p99 90 % interval | p99 goal | null ratio p99 | null 90 % interval |")
print("|---|---|---|---|---|---|---|---|---|---|")
for line in open(sys.argv[1]):
    mode, js = line.split(" ", 1)
    r = json.loads(js)
    by[mode].append(r)
    o, c = r["ours"], r["cyclictest"]
    ci = r.get("ratio_p99_ci90", [float("nan")] * 2)
    cn = r.get("null_ratio_p99_ci90", [float("nan")] * 2)
    print(f"| {len(by[mode])} | {mode} | {o['p50_us']:.0f} / {o['p99_us']:.0f} | "
          f"{c['p50_us']:.0f} / {c['p99_us']:.0f} | {r['ratio_p50']:.2f} | {r['ratio_p99']:.2f} | "
          f"{ci[0]:.2f}-{ci[1]:.2f} | {r.get('goal_p99', '?')} | {r['null_ratio_p99']:.2f} | "
          f"{cn[0]:.2f}-{cn[1]:.2f} |")
print()
for mode, rs in by.items():
    if not rs:
        continue
    def med(k):
        return statistics.median(x[k] for x in rs)
    over = sum(x["ratio_p99"] > 1.2 for x in rs)
    goals = {g: sum(x.get("goal_p99") == g for x in rs) for g in ("met", "undecided", "missed")}
    print(f"{mode}: median ratio p50 {med('ratio_p50'):.2f}, p99 {med('ratio_p99'):.2f} "
          f"({over} of {len(rs)} runs above 1.2); null p99 {med('null_ratio_p99'):.2f}; "
          f"p99 goal by interval: {goals['met']} met, {goals['undecided']} undecided, "
          f"{goals['missed']} missed")
EOF
rm -f "$tmp"
