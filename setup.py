"""The Python package knuckle as a wheel, built with the project's own CMake (pyproject.toml has
the metadata; docs/install.md the commands).

What pyproject.toml cannot say is here: the version, read from CMakeLists.txt's
project(knuckle VERSION x.y) (its one source); the layout (python/knuckle/*.py as the package
knuckle, the repository's models/*.yaml and *.xml as knuckle/models/, the folder as it is, since a
scenario names its MJCF relative to itself); and the module _knuckle, which build_ext builds by
configuring CMake in setuptools' build_temp (under build-wheel/, apart from tools/setup.sh's
build/) for the interpreter running this file and building the target knuckle_python alone.
"""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext
from setuptools.errors import ExecError

ROOT = Path(__file__).resolve().parent
# setuptools' whole tree (build_lib, build_temp with the CMake build, bdist, the egg-info), relative
# to the project's root as setuptools' paths are; egg_info wants its folder to exist.
BUILD_BASE = "build-wheel"
os.makedirs(BUILD_BASE, exist_ok=True)


def cmake_project_version():
    """x.y of project(knuckle VERSION x.y ...) in CMakeLists.txt."""
    text = (ROOT / "CMakeLists.txt").read_text()
    m = re.search(r"^\s*project\s*\(\s*knuckle\b[^)]*?\bVERSION\s+([0-9]+(?:\.[0-9]+)*)", text, re.M)
    if not m:
        raise SystemExit(f"setup.py: no project(knuckle VERSION x.y) in {ROOT / 'CMakeLists.txt'}")
    return m.group(1)


class CMakeExtension(Extension):
    """A module CMake builds: setuptools gets no sources, only the CMake target's name."""

    def __init__(self, name, target):
        super().__init__(name, sources=[])
        self.target = target


class CMakeBuild(build_ext):
    """Configures the project in build_temp (Release, the tests off, this interpreter's Python) and
    builds the extension's target with one job a core; CMake's output goes to this process's
    (pip -v shows it). Again in the same build_temp, CMake rebuilds only what changed."""

    def build_extension(self, ext):
        cmake = shutil.which("cmake")
        if cmake is None:
            raise ExecError("setup.py: cmake is not on PATH; tools/setup.sh installs it and the Debian packages "
                            "the module needs (or: apt-get install cmake)")
        build_dir = Path(self.build_temp).resolve()
        build_dir.mkdir(parents=True, exist_ok=True)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL") or str(len(os.sched_getaffinity(0)))
        configure = [cmake, "-S", str(ROOT), "-B", str(build_dir), "-DCMAKE_BUILD_TYPE=Release",
                     f"-DPYTHON_EXECUTABLE={sys.executable}", "-DKNUCKLE_PYTHON=ON", "-DKNUCKLE_TESTS=OFF"]
        build = [cmake, "--build", str(build_dir), "--target", ext.target, "-j", jobs]
        for what, command in (("configure", configure), ("build", build)):
            print(f"setup.py: CMake {what}: {' '.join(command)}", flush=True)
            status = subprocess.run(command).returncode
            if status != 0:
                raise ExecError(f"setup.py: CMake's {what} step exited {status} (its output is above): "
                                f"{' '.join(command)}")
        # CMake puts the module in <build>/python/knuckle/ under the name this interpreter imports.
        dest = Path(self.get_ext_fullpath(ext.name))
        built = build_dir / "python" / "knuckle" / dest.name
        if not built.is_file():
            found = [p.name for p in (build_dir / "python" / "knuckle").glob("_knuckle*")]
            raise ExecError(f"setup.py: CMake built no {built} (found: {found or 'nothing'}); "
                            f"was it configured for another Python than {sys.executable}?")
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, dest)


setup(
    version=cmake_project_version(),
    packages=["knuckle", "knuckle.models"],
    package_dir={"knuckle": "python/knuckle", "knuckle.models": "models"},
    package_data={"knuckle.models": ["*.yaml", "*.xml"]},
    ext_modules=[CMakeExtension("knuckle._knuckle", target="knuckle_python")],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": BUILD_BASE}, "egg_info": {"egg_base": BUILD_BASE}},
)
