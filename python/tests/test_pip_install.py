"""`pip install --no-build-isolation --no-deps --prefix PREFIX .` (pyproject.toml, setup.py)
installs a package that imports from PREFIX; skipped where pip or setuptools is missing."""

import os
import pathlib
import subprocess
import sys

import pytest


def test_pip_installs_an_importable_package(tmp_path):
    source, build = os.environ.get("ANPC_SOURCE_DIR"), os.environ.get("ANPC_BUILD_DIR")
    if not source or not build:
        pytest.skip("ANPC_SOURCE_DIR and ANPC_BUILD_DIR not set; ctest sets them")
    missing = subprocess.run(
        [sys.executable, "-c", "import importlib.util as u, sys; "
         "sys.exit(any(u.find_spec(m) is None for m in ('pip', 'setuptools', 'wheel')))"],
        capture_output=True).returncode
    if missing:
        pytest.skip(f"{sys.executable} lacks pip, setuptools or wheel (python3-pip, "
                    "python3-setuptools, python3-wheel)")
    prefix = tmp_path / "prefix"
    # The configured build folder of this ctest, so that CMake only checks that the extension
    # is up to date (setup.py: ANPC_CMAKE_BUILD_DIR).
    env = dict(os.environ, ANPC_CMAKE_BUILD_DIR=build, ANPC_BUILD_JOBS="1",
               PIP_NO_INDEX="1", PIP_DISABLE_PIP_VERSION_CHECK="1")
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-build-isolation", "--no-deps",
                    "--prefix", str(prefix), source], check=True, env=env, cwd=tmp_path,
                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    # Debian's pip puts it in PREFIX/local/lib/python3.X/dist-packages, others in
    # PREFIX/lib/python3.X/site-packages.
    found = sorted(prefix.glob("**/anpc/__init__.py"))
    assert len(found) == 1, found
    package = found[0].parent
    assert list(package.glob("_anpc*.so")) and (package / "_anpc.pyi").is_file()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(package.parent)
    out = subprocess.run(
        [sys.executable, "-c", "import anpc; print(anpc.__file__, anpc.__version__, "
         "anpc.Scenario.from_yaml('square').name, callable(anpc.study))"],
        env=env, cwd=tmp_path, check=True, capture_output=True, text=True).stdout.split()
    assert pathlib.Path(out[0]).parent == package
    assert out[2:] == ["square", "True"]
