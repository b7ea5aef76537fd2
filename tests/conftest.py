"""Test-wide settings: hypothesis profiles and the location of ../shared."""

from __future__ import annotations

import os
from pathlib import Path

from hypothesis import HealthCheck, settings

# Fixtures of real full and read-only file systems (tmpfs mounts) for the output tests.
pytest_plugins = ["tests.fsfixtures"]

# The default run stays well under CI's budget; PS14_HYPOTHESIS=thorough explores much more.
settings.register_profile("default", max_examples=60, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
settings.register_profile("thorough", max_examples=2000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
settings.load_profile(os.environ.get("PS14_HYPOTHESIS", "default"))

ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("PS14_SHARED", ROOT.parent / "shared"))


def missing_shared(*parts: str) -> str:
    """The skip reason of a test that needs ``SHARED/parts``: it names the folder, since a clone of
    the repository alone has no shared data folder beside it."""
    return (f"needs {SHARED.joinpath(*parts)}: the project's shared data folder beside the repository "
            "(or $PS14_SHARED), which a clone alone does not have")
