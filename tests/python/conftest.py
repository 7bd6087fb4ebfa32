"""What the Python tests share: where the checkout, the build and the C++ reference programs are
(environment variables set by tests/python/CMakeLists.txt), and how to run them."""
import os
import pathlib
import subprocess

import numpy as np
import pytest


def env_path(name):
    value = os.environ.get(name)
    return pathlib.Path(value) if value else None


SOURCE_DIR = env_path("HUDOR_SOURCE_DIR") or pathlib.Path(__file__).resolve().parents[2]
SHARED_DIR = env_path("HUDOR_SHARED_DIR") or SOURCE_DIR.parent / "shared"


def app(name):
    """The path of an app or test program the build defined (HUDOR_<NAME>_EXE), or a skip."""
    path = env_path(name.upper().replace("-", "_") + "_EXE")
    if path is None or not path.exists():
        pytest.skip(f"HUDOR_SKIPPED: {name} is not built")
    return path


def run(*args, check=True):
    """Runs a program; fails the test with its output when it exits non-zero and check is set."""
    p = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    if check and p.returncode != 0:
        pytest.fail(f"{args[0]} exited {p.returncode}:\n{p.stdout}\n{p.stderr}")
    return p


def cpp_reference(command, directory, *args, **inputs):
    """Saves inputs as DIR/<name>.npy, runs hudor-test-python-reference COMMAND ARGS DIR, returns the
    .npy files it wrote as a dict of arrays."""
    directory = pathlib.Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    for name, value in inputs.items():
        np.save(directory / f"{name}.npy", value)
    run(app("hudor-reference"), command, *args, directory)
    return {p.stem: np.load(p) for p in directory.glob("*.npy") if p.stem not in inputs}
