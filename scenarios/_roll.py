"""Roll releases on the free-to-roll rig, shared by ``scenarios.wing_rock``, ``scenarios.sweep``
and ``scenarios.stability``: the table options on the paper's grid, the checks of a release,
and the classification of a roll history from the envelope of its last cycles."""

from __future__ import annotations

import argparse
import math

import numpy as np

from flightsim import arguments as fs_arguments

from ._reference import PAPER_PSI_DEG, PAPER_SIGMA_DEG

#: Classes of a roll history (:func:`analyse_roll`).
CLASSES = ("decay", "limit cycle", "growing", "departed", "non-oscillatory")


def add_table_arguments(p: argparse.ArgumentParser) -> None:
    """The table options (:func:`flightsim.arguments.add_table_arguments`) on the paper's grid
    (shared with ``scenarios.sweep`` and ``scenarios.stability``)."""
    fs_arguments.add_table_arguments(p, PAPER_SIGMA_DEG, PAPER_PSI_DEG)


def check_release(sigma_deg, phi0_deg, tables) -> None:
    """ValueError unless every sigma and release roll angle lies inside the tables' box."""
    lo, hi = np.degrees(tables.sigma[0]), np.degrees(tables.sigma[-1])
    psi_max_deg = float(np.degrees(np.max(np.abs(tables.psi))))
    for s in np.atleast_1d(sigma_deg):
        if not (lo - 1e-9 <= s <= hi + 1e-9):
            raise ValueError(f"sigma {s:g} deg is outside the tables' range [{lo:g}, {hi:g}] deg")
    for a in np.atleast_1d(phi0_deg):
        if abs(a) > psi_max_deg + 1e-9:
            raise ValueError(f"release roll angle {a:g} deg is outside the tables' psi range +-{psi_max_deg:g} deg")


def _local_peaks(x: np.ndarray) -> np.ndarray:
    """Indices of the interior local maxima of ``x`` (plateaus counted once)."""
    d = np.diff(x)
    return np.nonzero((np.hstack([0.0, d]) > 0) & (np.hstack([d, 1.0]) <= 0))[0]


def analyse_roll(
    time_s,
    phi_rad,
    *,
    last_fraction: float = 0.5,
    min_peaks: int = 4,
    tolerance: float = 0.05,
    floor_rad: float | None = None,
    event: str | None = None,
) -> dict:
    """Classify a roll history from the envelope of its last cycles; amplitude and frequency.

    Parameters
    ----------
    time_s, phi_rad : array_like (n,)
        Time (s) and roll angle (rad) of the history, time increasing.
    last_fraction : float
        The part analysed: the last ``last_fraction`` of the history's duration.  If it holds
        fewer than ``min_peaks`` peaks of |phi| above ``floor_rad`` (a fast decay), the last
        ``min_peaks`` such peaks of the whole history are used instead.
    min_peaks : int
        Peaks of |phi| (half cycles) needed for an envelope.
    tolerance : float
        Limit cycle when the envelope's ratio per cycle lies within 1 +- tolerance; decay
        below, growing above.
    floor_rad : float or None
        Peaks below it are round-off: a history that ends below it has decayed.  None: a
        millionth of the largest |phi| (at least 1e-9 rad); the coupled VLM's histories settle
        into a ~1e-7 deg jitter after decaying from a 10 deg release, which is not a limit cycle.
    event : str or None
        The run's terminal event (``Trajectory.event``); any event means ``departed``.

    Returns
    -------
    dict
        ``classification`` (one of :data:`CLASSES`), ``amplitude_deg`` (mean |phi| peak over
        the last cycle used, 0 if the analysed part lies below the floor), ``final_amplitude_deg``
        (largest |phi| over the last ``last_fraction``), ``max_roll_deg``, ``frequency_hz``
        (from the zero crossings of the part used, else from its peaks; None without
        oscillation), ``cycle_ratio`` (envelope ratio per cycle, from a log-linear fit of the
        peaks; None without), ``peaks_used``, ``window_s`` (the interval used).
    """
    t = np.asarray(time_s, dtype=float)
    phi = np.asarray(phi_rad, dtype=float)
    if t.ndim != 1 or t.shape != phi.shape or t.size < 3:
        raise ValueError("time_s and phi_rad must be 1-D arrays of the same length >= 3")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(phi))):
        raise ValueError("time_s and phi_rad must be finite")
    if not (0.0 < last_fraction <= 1.0):
        raise ValueError(f"last_fraction must be in (0, 1], got {last_fraction!r}")
    a = np.abs(phi)
    if floor_rad is None:
        floor_rad = max(1e-9, 1e-6 * float(a.max()))
    t_start = t[-1] - last_fraction * (t[-1] - t[0])
    last = t >= t_start
    out = {
        "classification": None,
        "amplitude_deg": 0.0,
        "final_amplitude_deg": float(np.degrees(a[last].max())),
        "max_roll_deg": float(np.degrees(a.max())),
        "frequency_hz": None,
        "cycle_ratio": None,
        "peaks_used": 0,
        "window_s": [float(t_start), float(t[-1])],
    }
    peaks = _local_peaks(a)
    peaks = peaks[a[peaks] > floor_rad]
    used = peaks[t[peaks] >= t_start]
    if used.size < min_peaks:
        used = peaks[-min_peaks:]
    out["peaks_used"] = int(used.size)
    if used.size >= 2:
        i0, i1 = used[0], used[-1]
        seg = slice(i0, i1 + 1)
        s = np.sign(phi[seg])
        idx = np.nonzero(s[:-1] * s[1:] < 0)[0] + i0
        if idx.size >= 2:  # interpolated zero crossings, half a period apart
            tc = t[idx] - phi[idx] * (t[idx + 1] - t[idx]) / (phi[idx + 1] - phi[idx])
            out["frequency_hz"] = float((tc.size - 1) / (2.0 * (tc[-1] - tc[0])))
        else:  # peaks of |phi|, half a period apart
            out["frequency_hz"] = float((used.size - 1) / (2.0 * (t[i1] - t[i0])))
        out["window_s"] = [float(t[i0]), float(t[-1])]
        slope = np.polyfit(t[used], np.log(a[used]), 1)[0]  # envelope growth rate, 1/s
        out["cycle_ratio"] = float(np.exp(slope / out["frequency_hz"]))
        tail = used[-2:] if used.size >= 2 else used
        out["amplitude_deg"] = (
            float(np.degrees(a[tail].mean())) if out["final_amplitude_deg"] > math.degrees(floor_rad) else 0.0
        )
    if event:
        out["classification"] = "departed"
    elif out["cycle_ratio"] is None or used.size < 3:
        # no envelope: an aperiodic history, decayed if it ends (nearly) at rest
        out["classification"] = "decay" if a[-1] <= max(floor_rad, 0.05 * a.max()) else "non-oscillatory"
    elif out["final_amplitude_deg"] <= math.degrees(floor_rad) or out["cycle_ratio"] < 1.0 - tolerance:
        out["classification"] = "decay"
    elif out["cycle_ratio"] > 1.0 + tolerance:
        out["classification"] = "growing"
    else:
        out["classification"] = "limit cycle"
    return out


def check_release_args(args) -> None:
    """The release options shared with ``scenarios.sweep``: --speed, --travel, --damping,
    --inertia, --last-fraction; ValueError naming the bad value."""
    for name in ("speed", "travel"):
        v = getattr(args, name)
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"--{name} must be a positive number, got {v!r}")
    if not (math.isfinite(args.damping) and args.damping >= 0):
        raise ValueError(f"--damping must be >= 0, got {args.damping!r}")
    if args.inertia is not None and not (math.isfinite(args.inertia) and args.inertia > 0):
        raise ValueError(f"--inertia must be a positive number of kg m^2, got {args.inertia!r}")
    if not (0.0 < args.last_fraction <= 1.0):
        raise ValueError(f"--last-fraction must be in (0, 1], got {args.last_fraction!r}")
