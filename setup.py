"""pip install --no-build-isolation .  builds the hudor Python package from this checkout with CMake
(the target hudor-python, in build-pip/, reused by a second install) and installs it. Offline:
everything it needs is a Debian package (scripts/deps.sh). docs/python.md shows the commands."""
import os
import pathlib
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        package_dir = pathlib.Path(self.get_ext_fullpath(ext.name)).resolve().parent
        build = pathlib.Path(os.environ.get("HUDOR_PIP_BUILD_DIR", ROOT / "build-pip"))
        configure = ["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                     f"-DPython3_EXECUTABLE={sys.executable}", f"-DHUDOR_PYTHON_OUTPUT_DIR={package_dir}",
                     "-DHUDOR_BUILD_PYTHON=ON", "-DHUDOR_BUILD_TESTS=OFF", "-DHUDOR_BUILD_BENCH=OFF",
                     "-DHUDOR_BUILD_EXAMPLES=OFF", "-DHUDOR_BUILD_CODEGEN=OFF"]
        if shutil.which("ninja") and not (build / "CMakeCache.txt").exists():
            configure += ["-G", "Ninja"]
        if shutil.which("ccache"):
            configure.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
        subprocess.run(configure, check=True)
        jobs = os.environ.get("HUDOR_JOBS", str(os.cpu_count() or 1))
        subprocess.run(["cmake", "--build", str(build), "--target", "hudor-python", "-j", jobs], check=True)


setup(
    name="hudor",
    version="0.1.0",
    description="HuDOR from Python: robot models, IK, retargeting, tracking and object-oriented rewards (C++ inside)",
    packages=["hudor"],
    package_dir={"": "python"},
    ext_modules=[CMakeExtension("hudor._hudor")],
    cmdclass={"build_ext": CMakeBuild},
    python_requires=">=3.9",
    install_requires=["numpy"],
    zip_safe=False,
)
