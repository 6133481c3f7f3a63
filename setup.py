"""`pip install .`: CMake builds the extension anpc._anpc (target anpc_python, python/), setuptools
packages it with python/anpc/ (pyproject.toml). Offline with Debian's packages:

    pip install --no-build-isolation --no-deps .

The build folder is setuptools' temporary one, or ANPC_CMAKE_BUILD_DIR when set: a folder already
configured (e.g. `build`, with its options), where only the target is brought up to date.
CMAKE_ARGS adds configure arguments to a fresh folder; ANPC_BUILD_JOBS sets the parallel jobs.
"""

import os
import pathlib
import re
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


def version():
    """The project's version, from CMakeLists.txt's project() (its one home)."""
    text = (ROOT / "CMakeLists.txt").read_text()
    return re.search(r"project\(anpc VERSION ([0-9.]+)", text).group(1)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        given = os.environ.get("ANPC_CMAKE_BUILD_DIR")
        build = pathlib.Path(given).resolve() if given else pathlib.Path(self.build_temp) / "cmake"
        if not given:
            build.mkdir(parents=True, exist_ok=True)
            subprocess.run(
                ["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                 f"-DPython3_EXECUTABLE={sys.executable}", "-DANPC_BUILD_TESTS=OFF",
                 "-DANPC_BUILD_BENCH=OFF", "-DANPC_BUILD_EXAMPLES=OFF",
                 *os.environ.get("CMAKE_ARGS", "").split()],
                check=True)
        jobs = os.environ.get("ANPC_BUILD_JOBS", str(os.cpu_count() or 1))
        subprocess.run(["cmake", "--build", str(build), "--target", "anpc_python", "-j", jobs],
                       check=True)
        built = sorted((build / "python" / "anpc").glob("_anpc*.so"))
        if not built:
            raise RuntimeError(f"setup.py: CMake built no _anpc extension in {build}/python/anpc")
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built[0], target)


setup(
    version=version(),
    packages=["anpc"],
    package_dir={"anpc": "python/anpc"},
    package_data={"anpc": ["*.pyi", "py.typed"]},
    ext_modules=[Extension("anpc._anpc", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    # Beside, not among, the files of a CMake build folder `build`.
    options={"build": {"build_base": "build/setuptools"}},
    zip_safe=False,
)
