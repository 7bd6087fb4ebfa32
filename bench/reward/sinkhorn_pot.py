#!/usr/bin/env python3
"""Times POT's ot.sinkhorn on the problem BM_Sinkhorn100Cosine solves (bench_reward.cpp): 100 x 512
features x_i[k] = sin(1.3 i + 0.7 k) + 0.5 cos(0.37 i k), y_j[k] = cos(0.9 j + 0.4 k) +
0.5 sin(0.23 j k + 1), cosine cost, uniform marginals, reg 0.01, numItermax 100 (the reference's
call). Prints one JSON object: per-call wall and CPU time in microseconds, and a checksum of the
plan to compare with the C++ result.   /usr/bin/python3 sinkhorn_pot.py [--repeats N]"""
import argparse
import json
import time
import warnings

import numpy as np
import ot

parser = argparse.ArgumentParser()
parser.add_argument("--repeats", type=int, default=200)
args = parser.parse_args()

i = np.arange(100)[:, None]
k = np.arange(512)[None, :]
x = np.sin(1.3 * i + 0.7 * k) + 0.5 * np.cos(0.37 * i * k)
y = np.cos(0.9 * i + 0.4 * k) + 0.5 * np.sin(0.23 * i * k + 1.0)
C = ot.dist(x, y, metric="cosine")
a = np.full(100, 0.01)

warnings.simplefilter("ignore")  # POT warns that 100 iterations do not converge; so does FISH
P = ot.sinkhorn(a, a, C, reg=0.01, numItermax=100)
wall0, cpu0 = time.perf_counter(), time.process_time()
for _ in range(args.repeats):
    ot.sinkhorn(a, a, C, reg=0.01, numItermax=100)
wall1, cpu1 = time.perf_counter(), time.process_time()
print(json.dumps({
    "benchmark": "POT ot.sinkhorn 100x100 cosine reg=0.01 numItermax=100",
    "pot_version": ot.__version__,
    "numpy_version": np.__version__,
    "repeats": args.repeats,
    "wall_us": (wall1 - wall0) / args.repeats * 1e6,
    "cpu_us": (cpu1 - cpu0) / args.repeats * 1e6,
    "plan_sum": float(P.sum()),
    "plan_00": float(P[0, 0]),
    "column_marginal_error": float(np.linalg.norm(P.sum(axis=0) - a)),
}))
