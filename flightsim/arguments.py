"""Command-line options shared by ``python -m flightsim`` and the flight scenarios: the
aircraft file and the Eq. (1) tables (read from a file, or built and cached)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

#: Default table grid of a build, deg (the stability scenario's).
DEFAULT_TABLE_SIGMA_DEG = (15.0, 20.0, 25.0, 30.0, 35.0)
DEFAULT_TABLE_PSI_DEG = (0.0, 5.0, 10.0)


def load_aircraft(path, aspect_ratio: float = 1.0, cg: float | None = None):
    """The aircraft of a TOML file, or :func:`flightsim.default_aircraft` (of that delta aspect
    ratio) for None, with its centre of mass moved to ``cg`` (x / c) if given (ValueError if
    unreadable or ``cg`` is not in [0, 1])."""
    from .aircraft import Aircraft, default_aircraft

    if cg is not None and not (math.isfinite(cg) and 0.0 <= cg <= 1.0):
        raise ValueError(f"--cg must be an x / c in [0, 1] (aft of the apex), got {cg!r}")
    try:
        aircraft = default_aircraft(aspect_ratio) if path is None else Aircraft.from_toml(path)
    except OSError as exc:
        raise ValueError(f"cannot read aircraft file {path}: {exc.strerror or exc}") from None
    except (KeyError, TypeError) as exc:
        raise ValueError(f"{path}: not an aircraft file ({exc})") from None
    return aircraft if cg is None else aircraft.replace(cg=cg)


def add_table_arguments(parser, sigma_deg, psi_deg) -> None:
    """The options that choose, build and cache the Eq. (1) tables (the trim command and the
    flight scenarios), with the default grid ``sigma_deg`` x ``psi_deg`` (deg)."""
    parser.add_argument(
        "--cache-dir", type=Path, default=None, help="VLM run cache (default $HIALPHA_CACHE or ~/.cache/hialpha/runs)"
    )
    parser.add_argument("--no-cache", action="store_true", help="do not read or write the run cache")
    parser.add_argument(
        "--rows",
        type=int,
        default=None,
        help="chordwise rows of the delta lattice (default: vlm.DEFAULT_ROWS; the paper's: vlm.PAPER_ROWS, 5)",
    )
    parser.add_argument(
        "--aspect-ratio",
        type=float,
        default=1.0,
        help="delta wing aspect ratio (paper: 1; 0.705 is the 80 deg delta); the default aircraft "
        "is built for it (flightsim.default_aircraft)",
    )
    parser.add_argument("--attached", action="store_true", help="attached flow (no leading-edge separation)")
    parser.add_argument(
        "--table-sigma-deg", type=float, nargs="+", default=list(sigma_deg), help="sigma grid of the tables, deg"
    )
    parser.add_argument(
        "--table-psi-deg",
        type=float,
        nargs="+",
        default=list(psi_deg),
        help="psi grid of the tables, deg (>= 0; covers -psi by parity)",
    )
    parser.add_argument("--workers", type=int, default=None, help="processes for the VLM runs of the tables")


def build_tables_from_args(args, progress=False) -> tuple:
    """``(wing, tables)``: the lattice of the options of :func:`add_table_arguments` and its
    Eq. (1) tables, built (or read from the run cache); ValueError on bad input."""
    import aero
    import vlm

    rows = vlm.DEFAULT_ROWS if args.rows is None else args.rows
    if rows < 1:
        raise ValueError(f"--rows must be >= 1, got {rows}")
    wing = vlm.delta_wing(args.aspect_ratio, rows=rows)
    cache_dir = False if args.no_cache else (args.cache_dir or aero.default_cache_dir())
    tables = aero.build_tables(
        wing,
        np.radians(args.table_sigma_deg),
        np.radians(args.table_psi_deg),
        separation=not args.attached,
        cache_dir=cache_dir,
        progress=progress,
        workers=args.workers,
    )
    return wing, tables


def tables_from_options(args, progress=False):
    """Tables from ``args.tables`` or built from the build options (ValueError on bad input)."""
    import aero

    if args.tables is not None:
        if not Path(args.tables).is_file():
            raise ValueError(f"tables file {args.tables} does not exist")
        return aero.Tables.load(args.tables)
    return build_tables_from_args(args, progress)[1]
