#!/bin/sh
# ctest JitterBench.*: the interface of exo_bench_jitter (issue #2), not its figures (these VMs
# are noisy; docs/executive.md). Usage: check_jitter_json.sh EXO_BENCH_JITTER [bench options]
# Exit 77 (ctest: skipped) when cyclictest (rt-tests) is not installed.
set -eu
bench=$1
shift
if ! command -v cyclictest >/dev/null 2>&1; then
  echo "SKIP: cyclictest (rt-tests) not installed; ci/install-deps.sh installs it"
  exit 77
fi
out=$("$bench" --seconds 2 "$@")
printf '%s\n' "$out" | tail -n 1 | python3 -c '
import json, sys
j = json.loads(sys.stdin.read())
dist = ("min_us", "p50_us", "p99_us", "p999_us", "max_us", "samples", "overruns")
sets = ["ours", "cyclictest"] + (["null"] if "null" in j else [])
for s in sets:
    missing = [k for k in dist if k not in j[s]]
    assert not missing, f"{s}: missing {missing}"
    d = j[s]
    assert d["samples"] > 0, f"{s}: no samples"
    assert d["min_us"] <= d["p50_us"] <= d["p99_us"] <= d["p999_us"] <= d["max_us"] + 1, f"{s}: {d}"
# Every set got the same number of wake-ups: the slices are the same length for all.
n = {s: j[s]["samples"] for s in sets}
assert len(set(n.values())) == 1, f"unequal sample counts {n}"
for k in ("p50", "p99", "p999", "max"):
    r = j["ratio_" + k]
    a, b = j["ours"][k + "_us"], j["cyclictest"][k + "_us"]
    assert abs(r - a / b) <= 1e-3 * r + 1e-3, f"ratio_{k} {r} != {a}/{b}"
    if "null" in j:
        rn, an = j["null_ratio_" + k], j["null"][k + "_us"]
        assert abs(rn - an / b) <= 1e-3 * rn + 1e-3, f"null_ratio_{k} {rn} != {an}/{b}"
# The bootstrap intervals and the verdicts they give (slice_bootstrap.hpp).
for k, limit in (("p50", 1.1), ("p99", 1.2)):
    lo, hi = j[f"ratio_{k}_ci90"]
    assert 0 < lo <= hi, f"ratio_{k}_ci90 {lo} .. {hi}"
    want = "met" if hi <= limit else "missed" if lo > limit else "undecided"
    got = j["goal_" + k]
    assert got == want, f"goal_{k} {got} for {lo} .. {hi}"
if "null" in j:
    lo, hi = j["null_ratio_p99_ci90"]
    assert 0 < lo <= hi, f"null_ratio_p99_ci90 {lo} .. {hi}"
print("ok:", ", ".join(f"{s} {n[s]} samples" for s in sets))
'
