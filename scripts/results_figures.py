#!/usr/bin/env python3
"""The tables and figures of docs/results.md from hudor-eval's JSON rows (results.sh's results.jsonl):
a markdown table of every row (successes with their 95 % Wilson interval, the measure, the budget) and
one figure per task, FIGURES/<task>_success.png: each method's success rate on the evaluation starts
with its interval, per demonstration seed (several training seeds of a method side by side). Drawn with
gnuplot's pngcairo terminal, the data and the script beside the PNG (<name>.dat, <name>.gp), as
include/hudor/pipeline/plot.hpp draws the training plots.
    scripts/results_figures.py RESULTS.jsonl FIGURES_DIR"""
import collections
import json
import pathlib
import subprocess
import sys

ORDER = ["replay", "constant", "hudor", "hudor_held", "point_ot", "image_ot"]


def label(row):
    seed = row.get("training_seed")
    return row["method"] + ("" if seed in (None, 0) else f" (training seed {seed})")


def budget(row):
    """The row's episodes: its training run's, plus the replays of hudor-gap's grid that chose its base
    correction (a run of hudor-train --base-correction; the constant row's episodes are its grid's)."""
    grid = row.get("grid_episodes") or 0
    if row["method"] == "constant" or grid == 0:
        return str(row["episodes_trained"])
    return f"{row['episodes_trained']} + {grid} (grid)"


def main(results, figures):
    rows = [json.loads(line) for line in open(results) if line.strip()]
    print("| task | demo seed | method | start set | budget (episodes) | successes | 95 % interval | measure (mean +- std) |")
    print("|---|---|---|---|---|---|---|---|")
    for r in sorted(rows, key=lambda r: (r["task"], r.get("demo_seed") or 0, ORDER.index(r["method"]) if r["method"] in ORDER else 99,
                                         r.get("training_seed") or 0)):
        lo, hi = r["successes_ci95"]
        print(f"| {r['task']} | {r.get('demo_seed')} | {label(r)} | {r['start_set']} | {budget(r)} | "
              f"{r['successes']}/{r['evaluations']} | {100 * lo:.0f}-{100 * hi:.0f} % | "
              f"{r['measure_mean']:.2f} +- {r['measure_std']:.2f} {r['measure_unit']} |")
    figures = pathlib.Path(figures)
    figures.mkdir(parents=True, exist_ok=True)
    by_task = collections.defaultdict(list)
    for r in rows:
        by_task[r["task"]].append(r)
    for task, task_rows in sorted(by_task.items()):
        series = collections.OrderedDict()
        for r in sorted(task_rows, key=lambda r: (ORDER.index(r["method"]) if r["method"] in ORDER else 99, r.get("training_seed") or 0)):
            series.setdefault(label(r), []).append(r)
        n = len(series)
        dat = figures / f"{task}_success.dat"
        png = figures / f"{task}_success.png"
        gp = figures / f"{task}_success.gp"
        with open(dat, "w") as out:
            for k, (name, points) in enumerate(series.items()):
                out.write(f"# {name}\n")
                for r in sorted(points, key=lambda r: r.get("demo_seed") or 0):
                    x = (r.get("demo_seed") or 0) + (k - (n - 1) / 2) * 0.8 / max(n, 1)
                    lo, hi = r["successes_ci95"]
                    rate = r["successes"] / r["evaluations"]
                    out.write(f"{x:.4f} {100 * rate:.3f} {100 * lo:.3f} {100 * hi:.3f}\n")
                out.write("\n\n")
        evaluations = sorted({r["evaluations"] for r in task_rows})
        sets = sorted({r["start_set"] for r in task_rows})
        plots = ", \\\n     ".join(f'"{dat}" index {k} using 1:2:3:4 with yerrorbars pointtype 7 title "{name}"'
                                    for k, name in enumerate(series))
        gp.write_text(f"""set terminal pngcairo size 900,520 noenhanced
set output "{png}"
set title "{task}: successes on the {'/'.join(sets)} starts ({'/'.join(map(str, evaluations))} per row), 95 % Wilson intervals"
set xlabel "demonstration seed"
set ylabel "success rate (%)"
set yrange [-5:105]
set xrange [-0.6:{max((r.get('demo_seed') or 0) for r in task_rows) + 0.6}]
set xtics 1
set grid
set key outside right top
plot {plots}
""")
        subprocess.run(["gnuplot", str(gp)], check=True)
        print(f"figure: {png}", file=sys.stderr)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
