# pytest set-up for the Python module's tests: ctest (tests/CMakeLists.txt) sets PYTHONPATH to
# build/python, HAZE_BINARY to the haze executable and HAZE_SOURCE_DIR to the checkout; run by
# hand from the checkout they default to build/.
import os
import pathlib

import pytest

SOURCE = pathlib.Path(os.environ.get("HAZE_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
BINARY = pathlib.Path(os.environ.get("HAZE_BINARY", SOURCE / "build" / "haze"))


@pytest.fixture
def source_dir():
    return SOURCE


@pytest.fixture
def haze_binary():
    assert BINARY.is_file(), f"the haze binary {BINARY} is not built"
    return BINARY
