"""Simulation: the pybullet world, motion, fixtures as URDF, cameras.

pybullet prints its build time on stderr when imported; it is imported here once with file
descriptor 2 silenced, so command-line output stays clean.
"""

from __future__ import annotations

import os
import sys


def _import_pybullet_quietly() -> None:
    if "pybullet" in sys.modules:
        return
    sys.stderr.flush()
    saved = os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        import pybullet  # noqa: F401
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


_import_pybullet_quietly()
