#!/usr/bin/env python3
"""The Python module's two speed figures (issue targets: overhead <= 10 us, 2 workers >= 1.7x).

1. Overhead of the Python step over the C++ step: for every step, the wall time of
   `env.step(action)` seen from Python minus the C++ step's own wall time (info["env_seconds"],
   measured inside Env::step); the median over all steps. What remains is the Python call, the
   action's conversion, the GIL release and the building of obs and info.
2. VectorEnv throughput: steps per second of the same n envs, the same seeds and the same actions
   with 1 and with 2 worker threads (the steps are identical, so the work is too); medians of
   repeated runs, and their ratio.

Usage: PYTHONPATH=build/python /usr/bin/python3 scripts/python_bench.py --out results/python/python_bench.json
"""
import argparse
import json
import os
import platform
import statistics
import sys
import tempfile
import time

import numpy as np

import ortamp


def step_overhead_us(num_objects, steps, seed):
    env = ortamp.OrtampEnv(num_objects=num_objects)
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    overhead, cpp = [], []
    while len(overhead) < steps:
        a = {"object": int(rng.integers(num_objects)),
             "continuous": rng.uniform(-1, 1, 4).astype(np.float32)}
        t0 = time.perf_counter_ns()
        _, _, terminated, truncated, info = env.step(a)
        t1 = time.perf_counter_ns()
        overhead.append((t1 - t0) / 1e3 - info["env_seconds"] * 1e6)
        cpp.append(info["env_seconds"] * 1e6)
        if terminated or truncated:
            env.reset()
    return statistics.median(overhead), statistics.median(cpp)


def vector_steps_per_s(num_envs, num_objects, workers, steps, seed):
    vec = ortamp.VectorEnv(num_envs, num_objects=num_objects, workers=workers)
    rng = np.random.default_rng(seed)
    batches = [{"object": rng.integers(num_objects, size=num_envs),
                "continuous": rng.uniform(-1, 1, (num_envs, 4)).astype(np.float32)}
               for _ in range(steps)]
    vec.reset(seed=seed)
    t0 = time.perf_counter()
    for b in batches:
        vec.step(b)
    return num_envs * steps / (time.perf_counter() - t0)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True)
    p.add_argument("--objects", type=int, default=5)
    p.add_argument("--steps", type=int, default=3000, help="steps timed for the overhead")
    p.add_argument("--vector-env-steps", type=int, default=1600,
                   help="env steps per timed VectorEnv run (batched steps = this / n)")
    p.add_argument("--repeats", type=int, default=5)
    args = p.parse_args()
    overhead, cpp = [], []
    for r in range(args.repeats):
        o, c = step_overhead_us(args.objects, args.steps, 100 + r)
        overhead.append(o)
        cpp.append(c)
        print(f"overhead run {r + 1}/{args.repeats}: {o:.2f} us over a median C++ step of {c:.1f} us",
              file=sys.stderr)
    vector = {}
    # Random actions make step costs heavy-tailed (most fail at once, a few plan for
    # milliseconds), and a batch waits for its slowest step: the speedup grows with n.
    for num_envs in (2, 8, 32):
        runs = {1: [], 2: []}
        for r in range(args.repeats):
            for workers in (1, 2):  # interleaved, so a burst of noise hits both
                runs[workers].append(vector_steps_per_s(num_envs, args.objects, workers,
                                                        args.vector_env_steps // num_envs, 200 + r))
        one, two = statistics.median(runs[1]), statistics.median(runs[2])
        vector[str(num_envs)] = {"steps_per_s_1_worker": one, "steps_per_s_2_workers": two,
                                 "speedup": two / one, "runs_1_worker": runs[1],
                                 "runs_2_workers": runs[2]}
        print(f"VectorEnv({num_envs}): {one:.0f} steps/s with 1 worker, {two:.0f} with 2: "
              f"{two / one:.2f}x", file=sys.stderr)
    result = {
        "command": "PYTHONPATH=build/python /usr/bin/python3 scripts/python_bench.py --out " + args.out,
        "machine": {"cpus": os.cpu_count(), "python": platform.python_version()},
        "num_objects": args.objects,
        "step_overhead_us_median": statistics.median(overhead),
        "step_overhead_us_runs": overhead,
        "cpp_step_us_median": statistics.median(cpp),
        "overhead_steps_per_run": args.steps,
        "vector_env_steps_per_run": args.vector_env_steps,
        "vector": vector,
        "targets": {"step_overhead_us_max": 10, "vector_2_workers_speedup_min": 1.7},
    }
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(args.out)), suffix=".tmp")
    with os.fdopen(fd, "w") as f:
        json.dump(result, f, indent=1)
        f.write("\n")
    os.replace(tmp, args.out)
    print(f"wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
