#!/usr/bin/env python3
"""Strong- and weak-scaling estimate of a model_optimization run from its per-sample solve times.

    /usr/bin/python3 scripts/scaling_estimate.py RESULT_DIR [--ranks 1,2,4,8,16,32,64]

Reads RESULT_DIR/result.json (history[k].sample_seconds: each sample's solve time, R1 included
where its job solved it; wall_seconds: the executor's map of the iteration). An iteration's
samples are independent, so on P ranks it lasts as long as its busiest rank: with the mpi
executor's assignment (sample i on rank i mod P) that is the largest sum over a rank's samples,
and from P >= N on it is the slowest sample, the critical path. The rest of the measured wall time
(the executor's start and gather, the serial parts) is taken from the run at its own worker count
and added to every estimate as a constant.

Strong scaling: the run's own N samples per iteration on P ranks. Weak scaling: N = P samples per
iteration, the slowest of P draws from the run's sample times (resampled, seed 1), plus the same
overhead. Iteration 0 (every R1 solved cold) is reported apart from the later iterations (R1 cached,
warm starts), which are the run's steady state.
"""
import argparse
import json
import os
import random
import statistics
import sys


def busiest_rank(times, ranks):
    loads = [0.0] * ranks
    for i, t in enumerate(times):
        loads[i % ranks] += t
    return max(loads)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("result_dir")
    ap.add_argument("--ranks", default="1,2,4,8,16,32,64")
    a = ap.parse_args()
    path = os.path.join(a.result_dir, "result.json")
    try:
        with open(path) as f:
            res = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"scaling_estimate: {path}: {e}")
    ranks = [int(x) for x in a.ranks.split(",")]
    workers = int(res.get("executor", {}).get("workers", 1))
    rows = []
    for h in res.get("history", []):
        times = h.get("sample_seconds")
        if times is None:
            sys.exit(f"scaling_estimate: {path}: iteration {h.get('iteration')} has no sample_seconds "
                     "(a run from before they were recorded)")
        times = [t for t in times if t is not None]
        if times:
            rows.append((h["iteration"], times, h["wall_seconds"]))
    if not rows:
        sys.exit(f"scaling_estimate: {path}: no iteration with sample times")

    def report(label, its):
        if not its:
            return
        n = len(its[0][1])
        overhead = statistics.median(max(0.0, wall - busiest_rank(t, workers)) for _, t, wall in its)
        pooled = [x for _, t, _ in its for x in t]
        rng = random.Random(1)
        print(f"{label}: {len(its)} iteration(s), N = {n} samples, measured with {workers} worker(s): "
              f"wall median {statistics.median(w for _, _, w in its):.2f} s, sample median "
              f"{statistics.median(pooled):.2f} s, slowest {max(pooled):.2f} s, overhead {overhead:.2f} s")
        serial = statistics.median(sum(t) for _, t, _ in its) + overhead
        print(f"  {'ranks':>6} {'strong: s/iteration':>20} {'speed-up':>9} {'weak (N = ranks): s/iteration':>31}")
        for p in ranks:
            strong = statistics.median(busiest_rank(t, p) for _, t, _ in its) + overhead
            weak = statistics.mean(max(rng.choice(pooled) for _ in range(p)) for _ in range(2000)) + overhead
            print(f"  {p:>6} {strong:>20.2f} {serial / strong:>8.2f}x {weak:>31.2f}")

    report("iteration 0", [r for r in rows if r[0] == 0])
    report("iterations 1 on", [r for r in rows if r[0] > 0])


if __name__ == "__main__":
    main()
