"""The run cache of table builds: keys, entries, and their checks (docs/tables.md, "The cache").

One ``run-<key>.npz`` file per run in a cache folder, ``key`` the SHA-256 of a JSON document
of everything that determines the run: the wing (its description and a hash of its lattice
arrays), the motion and its parameters, the run length or steady-state test,
``vlm.SolverOptions``, separation, flight speed, the code (package version, a hash of the
``vlm`` sources, numpy / scipy / numba versions) and the cache schema.  Each file holds the key
and a SHA-256 checksum of its arrays; a file that cannot be read, holds another key, fails
its checksum or holds an impossible history is reported and recomputed.  Files are written to
a temporary name and renamed (``os.replace``), so an interrupted build leaves only whole
entries.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import zipfile
import zlib
from pathlib import Path

import numpy as np

import vlm
from vlm import COEFFICIENTS

from ._files import write_npz_atomic
from .characteristic import CharacteristicRun, RunRecord
from .tables import code_version, vlm_source_hash

#: Version of the cache entry layout and of the key document; bump it when either changes.
CACHE_SCHEMA = 1
_CACHE_MAGIC = "hialpha.characteristic-run"

#: Environment variable naming the run cache folder (:func:`default_cache_dir`).
CACHE_ENV = "HIALPHA_CACHE"


def default_cache_dir() -> Path:
    """The run cache the scenarios and command lines share: ``$HIALPHA_CACHE``, else
    ``~/.cache/hialpha/runs``."""
    env = os.environ.get(CACHE_ENV)
    return Path(env) if env else Path.home() / ".cache" / "hialpha" / "runs"


# ---------------------------------------------------------------------------- cache keys
def _json_default(value):
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"cannot put {type(value).__name__} into a cache key")


def _sha256_json(doc) -> str:
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=_json_default).encode()).hexdigest()


def code_fingerprint() -> dict:
    """What of the code a run's result depends on: versions and a hash of the vlm sources.

    The package version alone would not change while vlm/ is being edited; the source hash
    does, so a cache never serves runs of another solver.
    """
    import numba
    import scipy

    return {
        "hialpha": code_version(),
        "vlm_sources": vlm_source_hash(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
    }


def _wing_identity(wing: vlm.Wing) -> dict:
    h = hashlib.sha256()
    for a in (wing.nodes, wing.panels, wing.edge_kind, wing.outline):
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype.str}{a.shape}".encode() + a.tobytes())
    return {"describe": wing.describe(), "lattice": h.hexdigest(), "row_chord": wing.row_chord}


def run_key(
    run: CharacteristicRun,
    wing_identity: dict,
    options: vlm.SolverOptions,
    separation: bool,
    speed: float,
    fingerprint: dict,
) -> str:
    """Cache key of one run: SHA-256 (hex) of everything that determines its histories."""
    return _sha256_json(
        {
            "cache_schema": CACHE_SCHEMA,
            "code": fingerprint,
            "wing": wing_identity,
            "run": run.identity(),
            "options": dataclasses.asdict(options),
            "separation": bool(separation),
            "speed": float(speed),
        }
    )


# ---------------------------------------------------------------------------- cache files
def _payload(record: RunRecord) -> dict:
    steady = -1 if record.steady is None else int(bool(record.steady))
    arrays = {"time": record.time, "travel": record.travel, "steady": np.array([steady], dtype=np.int8)}
    arrays.update({f"coef/{k}": record.coefficients[k] for k in COEFFICIENTS})
    return {n: np.ascontiguousarray(a) for n, a in arrays.items()}


def _checksum(key: str, payload: dict) -> str:
    h = hashlib.sha256(key.encode())
    for name in sorted(payload):
        a = payload[name]
        h.update(f"\0{name}\0{a.dtype.str}\0{a.shape}\0".encode() + a.tobytes())
    return h.hexdigest()


def _entry_path(cache_dir: Path, key: str) -> Path:
    return cache_dir / f"run-{key}.npz"


def store_record(cache_dir, key: str, record: RunRecord) -> Path:
    """Write one run to the cache atomically (temporary file, fsync, ``os.replace``)."""
    cache_dir = Path(cache_dir)
    cache_dir.mkdir(parents=True, exist_ok=True)
    payload = _payload(record)
    arrays = dict(
        payload,
        magic=np.array(_CACHE_MAGIC),
        schema=np.array(CACHE_SCHEMA),
        key=np.array(key),
        checksum=np.array(_checksum(key, payload)),
    )
    path = _entry_path(cache_dir, key)
    write_npz_atomic(path, arrays, prefix=".tmp-run-")
    return path


def load_record(cache_dir, key: str) -> tuple[RunRecord | None, str]:
    """Read one run from the cache: (record, "") or (None, why it is missing or unusable)."""
    path = _entry_path(Path(cache_dir), key)
    if not path.exists():
        return None, "missing"
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {n: z[n] for n in z.files}
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile, zlib.error) as exc:
        # truncated zip, not a zip, unreadable: never trust it
        return None, f"unreadable ({type(exc).__name__}: {exc})"
    try:
        if str(data["magic"]) != _CACHE_MAGIC or int(data["schema"]) != CACHE_SCHEMA:
            return None, f"foreign entry (magic {str(data['magic'])!r}, schema {int(data['schema'])})"
        if str(data["key"]) != key:
            return None, f"holds another run (key {str(data['key'])[:12]}...)"
        payload = {
            n: np.ascontiguousarray(data[n]) for n in ["time", "travel", "steady"] + [f"coef/{k}" for k in COEFFICIENTS]
        }
        if _checksum(key, payload) != str(data["checksum"]):
            return None, "checksum mismatch"
    except KeyError as exc:
        return None, f"incomplete entry (no {exc})"
    if payload["steady"].shape != (1,):
        return None, "malformed entry (steady flag)"
    problem = _content_problem(payload)
    if problem:
        return None, problem
    steady = int(payload["steady"][0])
    record = RunRecord(
        payload["time"],
        payload["travel"],
        {k: payload[f"coef/{k}"] for k in COEFFICIENTS},
        None if steady < 0 else bool(steady),
    )
    return record, ""


def _content_problem(payload) -> str:
    """Why a cache entry's histories cannot be a run's (a valid checksum only proves they are
    what was written), or ""."""
    time, travel = payload["time"], payload["travel"]
    n = time.shape[0] if time.ndim == 1 else -1
    if n < 1 or travel.shape != (n,):
        return f"malformed entry (time {time.shape}, travel {travel.shape})"
    for name in ["time", "travel"] + [f"coef/{k}" for k in COEFFICIENTS]:
        a = payload[name]
        if a.shape != (n,):
            return f"malformed entry ({name} has shape {a.shape}, time {time.shape})"
        if not np.all(np.isfinite(a)):
            return f"non-finite values in {name}"
    if n > 1 and not (np.all(np.diff(time) > 0) and np.all(np.diff(travel) > 0)):
        return "time or travel not increasing"
    return ""
