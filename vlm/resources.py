"""What a run will need, checked before anything large is allocated: memory and the step.

The solver's dense operators grow as the square of the panel count (the influence of every
bound segment on every collocation and load point) and its wake buffers as the panel count's
square root times the number of shed rows kept (``wake_length / time_step``).  A run that
cannot fit is refused up front, with the estimate and the memory the machine has available,
instead of failing deep inside numpy after minutes of work.
"""

from __future__ import annotations

import math
import os

from .discretisation import Discretisation

#: Smallest step, U dt, as a fraction of the lattice's row chord.  The shed-row spacing is
#: the sheet's resolution along the flow and the core is tied to it: far below the lattice's
#: own spacing the wake resolves what the lattice cannot see, while the wake's cost grows as
#: the inverse square of the step (rows kept times steps run).
MIN_STEP_PER_ROW_CHORD = 1.0 / 64.0
#: Bytes per float64, and the margin of the estimate over the terms it counts (measured peak
#: memory of 30-50 row lattices lies 5-20 % above them: numpy temporaries, interpreter).
_F8, _MARGIN = 8, 1.25


class VLMMemoryError(MemoryError):
    """A run would need more memory than the machine has available."""


def memory_estimate(n_panels: int, wake_rows: int) -> int:
    """Bytes a run of a lattice of ``n_panels`` rings keeping ``wake_rows`` shed rows needs,
    about (an upper estimate of the solver's dense operators, their largest temporaries and
    the wake buffers; the histories of a run are small beside them).

    Lattice counts from the panel count n: at most 2 n + 4 sqrt(n) + 8 bound segments (each
    ring shares its sides) and 4 sqrt(n) + 8 separation-line nodes (the perimeter).
    """
    n = int(n_panels)
    root = math.sqrt(n)
    n_seg = 2 * n + 4 * root + 8
    n_q = 4 * root + 8
    dense = (
        n_seg * n  # segment-to-ring incidence
        + 2 * n * n_seg  # normal influence of every segment, and its temporary
        + 2 * n * n  # the influence matrix and its LU factors
        + 6 * n_seg * n_seg  # segment-midpoint velocities per unit segment circulation, and a temporary
        + 3 * n_seg * n  # the same per unit ring circulation
    )
    rows = int(wake_rows) + 2
    wake = rows * n_q * (4 * 3 + 2) + 9 * rows * 2 * n_q + 3 * rows * n_q  # nodes, velocities, packed segments, cores
    return int(_MARGIN * _F8 * (dense + wake))


def available_memory() -> int | None:
    """Bytes of memory available to a new allocation on this machine (Linux: MemAvailable
    of /proc/meminfo; elsewhere the free physical pages), or None if unknown."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, OSError, ValueError):
        return None


def _gib(n_bytes: float) -> str:
    return f"{n_bytes / 2**30:.3g} GiB"


def check_run_resources(wing, options) -> None:
    """ValueError if the step is below ``MIN_STEP_PER_ROW_CHORD`` of the row chord, and
    :class:`VLMMemoryError` if the run's :func:`memory_estimate` exceeds the available memory;
    both before the lattice is built."""
    d = Discretisation.resolve(wing, options)
    step = d.step_length  # U dt, m
    least = MIN_STEP_PER_ROW_CHORD * wing.row_chord
    if step < least * (1.0 - 1e-12):
        raise ValueError(
            f"time_step {d.chords_per_step:.3g} chords (U dt = {step:.3g} m) is below 1/"
            f"{1 / MIN_STEP_PER_ROW_CHORD:g} of the lattice's row chord ({wing.row_chord:.3g} m): the shed rows "
            f"would resolve far more than the lattice can see, at a cost growing as 1 / time_step^2; use "
            f"time_step >= {least / wing.root_chord:.3g} or refine the lattice (vlm.resources.MIN_STEP_PER_ROW_CHORD)"
        )
    wake_rows = d.kept_rows
    need = memory_estimate(wing.n_panels, wake_rows)
    have = available_memory()
    if have is not None and need > have:
        raise VLMMemoryError(
            f"this run needs about {_gib(need)} ({wing.n_panels} panels, {wake_rows} shed rows kept: wake_length "
            f"{options.wake_length:g} / time_step {d.chords_per_step:.3g} chords) but the machine has "
            f"{_gib(have)} available; use fewer rows, a longer time_step or a shorter wake_length"
        )
