#!/usr/bin/env python3
"""Times hudor's Python calls (hudor.kinematics, hudor.reward) against the numpy references the tests
check them with (tests/python/numpy_reference.py) and against POT, on the same inputs, and prints a
markdown table (docs/python.md keeps one).

    PYTHONPATH=build/python /usr/bin/python3 bench/python/bench_python.py [--repeat R]

Each figure is the best over R repeats (default 5) of the mean time per call, timeit's way. The call
overhead: every kinematics call is timed for a batch of M = 1, 10, 100, 1000 configurations and
time(M) = a + b M fitted; a is the fixed cost of one call (argument checks, result array, the
Python-C++ crossing), b the cost per configuration (the C++ kinematics: compare with
hudor-bench-kinematics in docs/performance.md).
"""
import argparse
import os
import pathlib
import platform
import sys
import timeit
import warnings

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))
import numpy_reference as ref  # noqa: E402

import hudor  # noqa: E402

try:
    import ot
except ImportError:  # POT is optional: its column is left empty
    ot = None


def best_us(fn, repeat, target_s=0.2):
    """Best over `repeat` runs of the mean time of one call (us); each run lasts about target_s."""
    fn()
    number = max(1, int(target_s / max(timeit.timeit(fn, number=1), 1e-7)))
    return 1e6 * min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def blas():
    """The BLAS library numpy loaded (from this process's memory map)."""
    with open("/proc/self/maps") as f:
        libs = {line.split()[-1].split("/lib/")[-1] for line in f if ("libblas" in line or "openblas" in line) and "dist-packages" not in line}
    return ", ".join(sorted(libs)) or "unknown"


def cpu():
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor()


def fit(ms, times):
    b, a = np.polyfit(np.array(ms, float), np.array(times), 1)
    return a, b


def times(ratio):
    """A speed ratio: whole above 10, two digits below (0.53x: hudor the slower)."""
    return f"{ratio:.0f}x" if ratio >= 10 else f"{ratio:.2g}x"


def row(name, hudor_us, reference_us=None, reference="", pot_us=None):
    cells = [name, f"{hudor_us:.2f}" if hudor_us < 100 else f"{hudor_us:.0f}"]
    for value in (reference_us, pot_us):
        cells.append("" if value is None else (f"{value:.2f}" if value < 100 else f"{value:.0f}"))
    ratio = [times(reference_us / hudor_us) if reference_us else "", times(pot_us / hudor_us) if pot_us else ""]
    cells.append(" / ".join(r for r in ratio if r))
    print("| " + " | ".join(cells) + " |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    R = args.repeat
    warnings.filterwarnings("ignore", "Sinkhorn did not converge")  # POT's, after its 100 iterations, as hudor's
    print(f"CPU: {cpu()}, {os.cpu_count()} cores; load average {os.getloadavg()[0]:.1f}; Python {platform.python_version()}, "
          f"numpy {np.__version__} ({blas()}), POT {getattr(ot, '__version__', 'absent')}")
    print()
    print("| call | hudor (us) | numpy reference (us) | POT (us) | hudor faster |")
    print("|---|---|---|---|---|")

    robot = hudor.kinematics.JacoAllegro
    chain = ref.UrdfKinematics(ROOT / "robots" / "jaco_allegro.urdf", robot.joint_names, robot.tip_names)
    rng = np.random.default_rng(0)
    batch = np.stack([robot.random_configuration(k) for k in range(1000)])
    q = batch[0]
    assert np.allclose(robot.tip_positions(batch[:10]), chain.tip_positions(batch[:10]), atol=1e-12)
    assert np.allclose(robot.tip_jacobian(batch[:10]), chain.tip_jacobian(batch[:10]), atol=1e-12)
    overhead = []
    for name, fn, numpy_fn in [("tip_positions", robot.tip_positions, chain.tip_positions),
                               ("tip_jacobian", robot.tip_jacobian, chain.tip_jacobian)]:
        row(f"`JacoAllegro.{name}(q)`, one q (22,)", best_us(lambda: fn(q), R), best_us(lambda: numpy_fn(q), R))
        row(f"`JacoAllegro.{name}(Q)`, Q (1000, 22), per call", best_us(lambda: fn(batch), R), best_us(lambda: numpy_fn(batch), R))
        ms = [1, 10, 100, 1000]
        a, b = fit(ms, [best_us(lambda m=m: fn(batch[:m]), R) for m in ms])
        overhead.append((name, a, b))
    out = np.empty((1000, 4, 3))
    row("`JacoAllegro.tip_positions(Q, out=...)`, Q (1000, 22), per call", best_us(lambda: robot.tip_positions(batch, out=out), R))
    row("`JacoAllegro.within_limits(q)` (the smallest call: a check, a bool)", best_us(lambda: robot.within_limits(q), R))
    ik = robot.DampedLeastSquaresIk()
    targets = robot.tip_positions(np.clip(q + 0.02, robot.lower_limits, robot.upper_limits))
    row("`JacoAllegro.DampedLeastSquaresIk().solve(targets, seed)`, one solve", best_us(lambda: ik.solve(targets, q), R))

    rw = hudor.reward
    T, N = 60, 400
    base = rng.uniform(100, 400, (N, 2))
    positions = np.stack([base + [1.5 * t, -0.5 * t] for t in range(T)]).astype(np.float32)
    visible = rng.uniform(size=(T, N)) > 0.1
    tracks = hudor.tracking.PointTracks(positions, visible)
    row(f"`reward.object_motion`, T={T}, N={N} arrays (copied into PointTracks)", best_us(lambda: rw.object_motion(positions, visible), R),
        best_us(lambda: ref.object_motion(positions, visible), R))
    row(f"`reward.object_motion`, T={T}, N={N}, a `tracking.PointTracks` (read in place)", best_us(lambda: rw.object_motion(tracks), R))
    human = ref.object_motion(positions, visible)
    robot_motion = human + rng.normal(0, 1, human.shape)
    row(f"`reward.object_rewards`, T={T}, rotation, last 5", best_us(lambda: rw.object_rewards(human, robot_motion, rotation=True, last_frames=5), R),
        best_us(lambda: ref.object_rewards(human, robot_motion, rotation=True, last=5), R))
    for n in (64, 256):
        a = np.full(n, 1 / n)
        cost = rng.uniform(0, 1, (n, n))
        pot = best_us(lambda: ot.sinkhorn(a, a, cost, 0.01, numItermax=100, stopThr=1e-9), R) if ot else None
        row(f"`reward.sinkhorn`, {n} x {n}, epsilon 0.01, 100 iterations", best_us(lambda: rw.sinkhorn(a, a, cost), R),
            best_us(lambda: ref.sinkhorn(a, a, cost), R), pot_us=pot)
    h_pos = positions[:20, :256]
    r_pos = positions[:20, :256] + 3.0
    row("`reward.point_ot_rewards`, 20 frames, 256 points", best_us(lambda: rw.point_ot_rewards(h_pos, r_pos), 3),
        best_us(lambda: ref.point_ot_rewards(h_pos, r_pos), 3))
    features_r = rng.uniform(0.1, 1, (T, 1764))
    features_h = rng.uniform(0.1, 1, (T, 1764))
    row(f"`reward.image_ot_rewards`, {T} x {T} frames, 1764 features", best_us(lambda: rw.image_ot_rewards(features_r, features_h), R),
        best_us(lambda: ref.image_ot_rewards(features_r, features_h), R))
    frames = rng.uniform(0, 255, (T, 120, 160, 3)).astype(np.float32)
    row(f"`reward.hog_features`, {T} frames 160 x 120", best_us(lambda: rw.hog_features(frames), 3))

    print()
    print("| call overhead, time(M) = a + b M over M = 1-1000 | a: per call (us) | b: per configuration (ns) |")
    print("|---|---|---|")
    for name, a, b in overhead:
        print(f"| `JacoAllegro.{name}` | {a:.2f} | {1e3 * b:.0f} |")


if __name__ == "__main__":
    main()
