import os

import pytest


@pytest.fixture(scope="session")
def tasc_cli():
    """Path of the `tasc` executable built with the module (set by CTest)."""
    path = os.environ.get("TASC_CLI")
    if not path or not os.access(path, os.X_OK):
        raise RuntimeError(f"TASC_CLI must name the built tasc executable (got {path!r})")
    return path
