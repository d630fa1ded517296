"""Shared test set-up: the tests never read or write a developer's run cache."""

import pytest


@pytest.fixture(autouse=True)
def _no_user_run_cache(monkeypatch):
    """build_tables(cache_dir=None) caches in $HIALPHA_CACHE when it is set; tests that want a
    cache give their own folder."""
    monkeypatch.delenv("HIALPHA_CACHE", raising=False)
