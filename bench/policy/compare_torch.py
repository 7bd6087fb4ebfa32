#!/usr/bin/python3
"""Pairs hudor-bench-policy's JSON with drqv2_torch.py's by benchmark name and prints the ratios.

  hudor-bench-policy --benchmark_format=json > cpp.json
  /usr/bin/python3 bench/policy/drqv2_torch.py > torch.json
  /usr/bin/python3 bench/policy/compare_torch.py cpp.json torch.json
"""

import json
import sys

SCALE = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}


def load(path):
    out = {}
    for b in json.load(open(path))["benchmarks"]:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        name = b.get("run_name", b["name"])
        k = SCALE[b.get("time_unit", "ns")]
        out[name] = (b["real_time"] * k, b["cpu_time"] * k)
    return out


def main():
    cpp, torch = load(sys.argv[1]), load(sys.argv[2])
    print(f"{'benchmark':40s} {'hudor cpu us':>13s} {'torch cpu us':>13s} {'ratio':>7s}   (real: hudor / torch)")
    for name, (real, cpu) in cpp.items():
        if name in torch:
            t_real, t_cpu = torch[name]
            print(f"{name:40s} {cpu:13.2f} {t_cpu:13.2f} {t_cpu / cpu:6.1f}x   ({real:.2f} / {t_real:.2f} us)")


if __name__ == "__main__":
    main()
