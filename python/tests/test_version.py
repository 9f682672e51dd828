# SPDX-License-Identifier: Apache-2.0
"""batdeck.__version__ is the release of include/batdeck/version.hpp (docs/compatibility.md)."""

import os
import re

import batdeck


def test_version_is_the_headers_release():
    root = os.environ.get("BATDECK_SOURCE_DIR",
                          os.path.join(os.path.dirname(__file__), "..", ".."))
    with open(os.path.join(root, "include", "batdeck", "version.hpp"), encoding="utf-8") as f:
        header = f.read()
    numbers = [re.search(rf"#define BATDECK_VERSION_{p} (\d+)", header).group(1)
               for p in ("MAJOR", "MINOR", "PATCH")]
    assert batdeck.__version__ == ".".join(numbers)
    assert re.fullmatch(r"\d+\.\d+\.\d+", batdeck.__version__)
