# SPDX-License-Identifier: Apache-2.0
# Shared fixtures of the batdeck module's tests (run by ctest as python.pytest, with PYTHONPATH
# set to the build tree's python/ folder).
import os
import pathlib

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("BATDECK_SOURCE_DIR",
                                         pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture(scope="session")
def data_dir():
    return SOURCE_DIR / "examples" / "data"


@pytest.fixture(scope="session")
def bundled_log(data_dir):
    return data_dir / "synthetic-flight.log"


@pytest.fixture(scope="session")
def golden():
    import _batdeck_golden

    return _batdeck_golden


def tool(name):
    """Path of a built tool (set by ctest), or skip-free failure when it is missing."""
    path = os.environ.get(name)
    if not path:
        pytest.fail(f"{name} is not set (run the tests through ctest)")
    return path
