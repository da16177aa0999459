# SPDX-License-Identifier: GPL-3.0-or-later
"""cmake --install puts an importable package under the prefix (SML_PYTHON_INSTALL_DIR)."""

import os
import pathlib
import subprocess
import sys

import pytest


def test_installed_package_imports(tmp_path):
    build = os.environ.get("SML_BINARY_DIR")
    cmake = os.environ.get("SML_CMAKE", "cmake")
    site = os.environ.get("SML_PYTHON_INSTALL_DIR")
    if not build or not site:
        pytest.skip("SML_BINARY_DIR / SML_PYTHON_INSTALL_DIR not set (run through CTest)")
    prefix = tmp_path / "prefix"
    subprocess.run([cmake, "--install", build, "--prefix", str(prefix), "--component", "python"],
                   check=True, capture_output=True)
    package = prefix / site / "sml" if not pathlib.Path(site).is_absolute() else pathlib.Path(site) / "sml"
    assert (package / "__init__.py").is_file() and (package / "__init__.pyi").is_file()
    env = dict(os.environ, PYTHONPATH=str(package.parent))
    out = subprocess.run([sys.executable, "-c", "import sml; print(sml.__file__); print(sml.priors()[0]['name'])"],
                         check=True, capture_output=True, text=True, env=env).stdout.split()
    assert out[0].startswith(str(prefix)) and out[1] == "local"
