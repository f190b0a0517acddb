#!/usr/bin/env python3
"""Per-thread wake-up intervals from a tracefs text trace (docs/executive.md, "Where the tail sits").

Capture (root, tracefs mounted at /sys/kernel/tracing):
    cd /sys/kernel/tracing && echo 65536 > buffer_size_kb
    for e in timer/hrtimer_start timer/hrtimer_expire_entry sched/sched_switch; do
      echo 1 > events/$e/enable; done
    echo 1 > tracing_on; exo_bench_jitter --seconds 24 --slices 24; echo 0 > tracing_on
    cp trace /tmp/trace.txt
Then: trace_wakeups.py /tmp/trace.txt

For every thread that armed at least 500 absolute hrtimer_wakeup sleeps (our executive's RT
thread and cyclictest's measuring thread, one per slice), prints
  interrupt latency  = hrtimer_expire_entry.now - the timer's expires   (before the kernel wakes it)
  expire -> switch-in = sched_switch into the thread - hrtimer_expire_entry
as p50 / p99 in microseconds.
"""
import re
import sys
from collections import defaultdict

LINE = re.compile(r"^\s*(.+?)-(\d+)\s+\[\d+\]\s+\S+\s+(\d+\.\d+): (\w+): (.*)")


def quantiles(v):
    v = sorted(v)
    n = len(v)
    return "n %5d  p50 %6.1f  p99 %6.1f" % (n, v[n // 2], v[int(n * 0.99)]) if n else "n 0"


def main(path):
    timers = {}  # hrtimer pointer -> (pid, expires ns)
    irq, switch = defaultdict(list), defaultdict(list)
    expired_at, comm = {}, {}
    with open(path) as f:
        for line in f:
            m = LINE.search(line)
            if not m:
                continue
            name, pid, t, ev, rest = m.group(1), m.group(2), float(m.group(3)), m.group(4), m.group(5)
            if ev == "hrtimer_start" and "function=hrtimer_wakeup" in rest and "mode=ABS" in rest:
                h = re.search(r"hrtimer=(\w+).*expires=(\d+)", rest)
                timers[h.group(1)] = (pid, int(h.group(2)))
                comm[pid] = name
            elif ev == "hrtimer_expire_entry":
                h = re.search(r"hrtimer=(\w+).*now=(\d+)", rest)
                if h and h.group(1) in timers:
                    p, expires = timers.pop(h.group(1))
                    irq[p].append((int(h.group(2)) - expires) / 1e3)
                    expired_at[p] = t
            elif ev == "sched_switch":
                n = re.search(r"next_pid=(\d+)", rest)
                if n and n.group(1) in expired_at:
                    p = n.group(1)
                    switch[p].append((t - expired_at.pop(p)) * 1e6)
    for p in sorted(irq, key=int):
        if len(irq[p]) < 500:
            continue
        print("%-16s %7s  interrupt latency %s  |  expire->switch-in %s"
              % (comm[p], p, quantiles(irq[p]), quantiles(switch[p])))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: trace_wakeups.py TRACE.txt")
    main(sys.argv[1])
