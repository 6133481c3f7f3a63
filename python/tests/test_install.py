"""`cmake --install` puts a package that imports from the prefix's site-packages."""

import os
import pathlib
import subprocess
import sys

import pytest


def test_the_module_imports_from_an_installed_prefix(tmp_path):
    build, site = os.environ.get("ANPC_BUILD_DIR"), os.environ.get("ANPC_PYTHON_INSTALL_DIR")
    if not build or not site:
        pytest.skip("ANPC_BUILD_DIR and ANPC_PYTHON_INSTALL_DIR not set; ctest sets them")
    subprocess.run(["cmake", "--install", build, "--prefix", str(tmp_path), "--component",
                    "python"], check=True, stdout=subprocess.DEVNULL)
    package = tmp_path / site / "anpc"
    assert (package / "__init__.py").is_file()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(tmp_path / site)
    out = subprocess.run([sys.executable, "-c", "import anpc; print(anpc.__file__, "
                          "anpc.Scenario.from_yaml('square').name)"], env=env, cwd=tmp_path,
                         check=True, capture_output=True, text=True).stdout.split()
    assert pathlib.Path(out[0]).parent == package and out[1] == "square"
