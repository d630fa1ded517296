"""Shared test set-up: the tests never read or write a developer's run cache, and the flight
tests share one set of attached-flow tables."""

import numpy as np
import pytest


@pytest.fixture(autouse=True)
def _no_user_run_cache(monkeypatch):
    """build_tables(cache_dir=None) caches in $HIALPHA_CACHE when it is set; tests that want a
    cache give their own folder."""
    monkeypatch.delenv("HIALPHA_CACHE", raising=False)


@pytest.fixture(scope="session")
def attached_flight_tables():
    """Attached-flow tables of the 3-row AR 1 delta on sigma 15..35 deg x psi 0, 5, 10 deg: the
    trim, spin and stability tests fly the default aircraft on them (read-only arrays, so one
    build serves the session)."""
    import aero
    import vlm

    return aero.build_tables(
        vlm.delta_wing(rows=3),
        np.radians([15.0, 20.0, 25.0, 30.0, 35.0]),
        np.radians([0.0, 5.0, 10.0]),
        aero.SerialExecutor(),
        separation=False,
        progress=False,
    )
