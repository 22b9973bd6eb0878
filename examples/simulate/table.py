#!/usr/bin/env python3
"""The simulate table of examples/simulate/README.md: `vp4d simulate` on the
bundled scenarios that have drones, at deviations 0, 0.5, 1 and 2 m, seeds
0-4, offline and receding with each predictor (`script`: the default, the
script plus the observed offset and its trend, fading; `observed`: a CTRV
Kalman filter on the observations alone; `oracle`: the true future, a
bound), every run's JSON kept under --keep.

    cargo build --release
    python3 examples/simulate/table.py [--vp4d target/release/vp4d] [--keep out/simulate]

Reward: realized mean view reward on the true actors, mean over the seeds.
Collisions (drones in inter-drone conflicts) and actor safety violations
((drone, instant) pairs at 20 Hz along the flown segments inside a true
actor's radius plus the drone's): summed over the seeds; "filtered": next
segments the safety filter replaced (script predictor), summed. Ticks: nearest-rank p50 / p99 over all receding ticks of the five
seeds, how many ran out of their 100 ms budget, and how many found no
feasible plan (the drones then held their poses for the step).
"""

import argparse
import json
import math
import os
import subprocess
import sys

SCENARIOS = ["split", "merge", "bottleneck", "corridor", "corridor-8", "forest", "large"]
DEVIATIONS = ["0", "0.5", "1", "2"]
SEEDS = range(5)
RUNS = [("offline", ["--mode", "offline"]),
        ("observed", ["--mode", "receding", "--predictor", "observed"]),
        ("script", ["--mode", "receding", "--predictor", "script"]),
        ("oracle", ["--mode", "receding", "--predictor", "oracle"])]


def pct(values, q):
    if not values:
        return 0.0
    v = sorted(values)
    return v[max(1, math.ceil(q * len(v))) - 1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vp4d", default="target/release/vp4d")
    ap.add_argument("--keep", default="out/simulate")
    ap.add_argument("--scenarios", default=",".join(SCENARIOS))
    ap.add_argument("--budget-ms", default="100", help="per tick; inf: none (the runs are then the same on any machine)")
    a = ap.parse_args()
    os.makedirs(a.keep, exist_ok=True)
    print("| scenario | σ (m) | offline | receding (observed) | receding (script) "
          "| receding (oracle) | collisions off/obs/scr/orc | safety violations off/obs/scr/orc "
          "| ticks p50/p99 ms (observed) | ticks p50/p99 ms (script) | over budget obs/scr | failed obs/scr "
          "| filtered obs/scr |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | :---: | :---: | ---: | ---: | :---: | :---: | :---: |")
    for name in a.scenarios.split(","):
        for dev in DEVIATIONS:
            agg = {k: {"reward": [], "coll": 0, "viol": 0, "ms": [], "over": 0, "failed": 0, "filt": 0}
                   for k, _ in RUNS}
            for seed in SEEDS:
                for key, flags in RUNS:
                    out = os.path.join(a.keep, f"{name}-{dev}-{seed}-{key}.json")
                    cmd = [a.vp4d, "simulate", f"examples/scenarios/{name}.yaml", "--deviation", dev,
                           "--seed", str(seed), *flags, "--budget-ms", a.budget_ms, "--json", out]
                    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
                    v = json.load(open(out))
                    g = agg[key]
                    g["reward"].append(v["realized_mean_view_reward"])
                    g["coll"] += v["collisions"]
                    g["viol"] += v["actor_safety_violations"]
                    g["ms"] += v["tick_ms"]
                    g["over"] += v["budget_exhausted_ticks"]
                    g["failed"] += len(v["failed_ticks"])
                    g["filt"] += v.get("safety_filtered_segments", 0)
            mean = {k: sum(g["reward"]) / len(g["reward"]) for k, g in agg.items()}

            def rel(k):
                return f"{mean[k]:.0f} ({100 * (mean[k] / mean['offline'] - 1):+.1f} %)"

            def ticks(k):
                return f"{pct(agg[k]['ms'], 0.5):.0f} / {pct(agg[k]['ms'], 0.99):.0f}"

            print(f"| {name} | {dev} | {mean['offline']:.0f} | {rel('observed')} | {rel('script')} | {rel('oracle')} "
                  f"| {'/'.join(str(agg[k]['coll']) for k, _ in RUNS)} "
                  f"| {'/'.join(str(agg[k]['viol']) for k, _ in RUNS)} "
                  f"| {ticks('observed')} | {ticks('script')} "
                  f"| {agg['observed']['over']}/{agg['script']['over']} "
                  f"| {agg['observed']['failed']}/{agg['script']['failed']} "
                  f"| {agg['observed']['filt']}/{agg['script']['filt']} |", flush=True)


if __name__ == "__main__":
    sys.exit(main())
