#!/usr/bin/env python3
"""Per-episode time breakdown of training runs (docs/performance.md): the mean of each timing
column of every train_log.csv under the given folders, one markdown row per run.
    scripts/episode_times.py runs/results"""
import csv
import pathlib
import sys

COLUMNS = ["physics_s", "render_s", "tracking_s", "ik_s", "policy_s", "reward_s", "learning_s", "episode_s"]
print("| run | episodes | steps | " + " | ".join(c[:-2] + " (ms)" for c in COLUMNS) + " |")
print("|---|---|---|" + "---|" * len(COLUMNS))
for root in sys.argv[1:]:
    for log in sorted(pathlib.Path(root).glob("**/train_log.csv")):
        rows = list(csv.DictReader(open(log)))
        if not rows:
            continue
        mean = {c: 1000.0 * sum(float(r[c]) for r in rows) / len(rows) for c in COLUMNS}
        name = f"{log.parent.parent.parent.name}/{log.parent.name}"
        print(f"| {name} | {len(rows)} | {rows[0]['steps']} | " + " | ".join(f"{mean[c]:.1f}" for c in COLUMNS) + " |")
