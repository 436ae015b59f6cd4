"""Where a row came from: code version, package versions, host (stored with every row)."""

from __future__ import annotations

import platform
import subprocess
from functools import cache
from pathlib import Path

import numpy as np

_ROOT = Path(__file__).resolve().parent.parent


@cache
def provenance() -> dict[str, str]:
    """Code version (git describe + dirty flag), package versions, host."""
    import scipy

    try:
        ver = subprocess.run(["git", "describe", "--always", "--dirty", "--tags"], cwd=_ROOT,
                             capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        ver = ""
    return {"code_version": ver or "unknown", "numpy_version": np.__version__,
            "scipy_version": scipy.__version__, "python_version": platform.python_version(),
            "host": platform.node()}
