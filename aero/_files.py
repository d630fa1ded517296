"""Atomic writes of ``.npz`` files: a reader never sees a half-written file.

The arrays go to a temporary file in the target's folder, which is flushed to disk and then
renamed over the target (``os.replace``, atomic on one file system); an interrupted write
leaves the old file, or none, and no temporary file behind.
"""

from __future__ import annotations

import os
import tempfile

import numpy as np


def write_npz_atomic(path, arrays: dict, prefix: str = ".tmp-") -> None:
    """Write ``arrays`` (name -> array) to the ``.npz`` file ``path`` atomically; the folder is
    created if missing.  ``prefix`` names the temporary file while it is written."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=prefix, suffix=".npz")
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, **arrays)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
