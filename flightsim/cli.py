"""Command line of the flight simulation: ``python -m flightsim trim ...``.

``trim`` finds an equilibrium of an aircraft (``--aircraft FILE.toml``, default
:func:`flightsim.default_aircraft`) at a given sigma and prints its modes:

* ``--rig free-flight`` (default): steady wings-level glide at sigma
  (:func:`flightsim.trim_glide`, the pitch input ``delta_e`` trimmed);
* ``--rig free-to-roll`` / ``free-to-pitch``: the one-axis rig at the sting angle sigma and
  tunnel speed ``--speed`` (:func:`flightsim.trim_rig` from ``--guess-deg``).

The tables come from ``--tables FILE.npz`` (written by ``aero.Tables.save``) or are built with
``aero.build_tables`` (``--rows``, ``--attached``, ``--table-sigma-deg``, ``--table-psi-deg``;
the run cache ``--cache-dir`` / ``$HIALPHA_CACHE`` / ``~/.cache/hialpha/runs`` unless
``--no-cache``).  Printed: the equilibrium with units, the residual, success and ipopt's
message, and a table of the modes (:func:`flightsim.linearize`: name, eigenvalue 1/s, damping
ratio, natural frequency rad/s, period s, time to half / double amplitude s); ``--json``
prints one JSON object instead (infinities and NaN as null).

Exit status: 0 an equilibrium found, 1 the trim failed (its message printed), 2 bad input.

``derivatives`` prints the stability derivatives at ``--sigma-deg`` (and ``--beta-deg``) in
stability and body axes (:mod:`flightsim.derivatives`): ``--source vlm`` (default) from steady
VLM runs on the delta lattice of ``--rows`` / ``--aspect-ratio`` (``--attached`` or
``--separation``, the default), ``--source tables`` implied by the Eq. (1) tables (``--tables``
or the build options), for the wing alone or, with ``--aircraft [FILE.toml]``, the whole
aircraft about its centre of mass.  ``--scaling avl`` (p b/2V, q c/2V, r b/2V) or ``project``
(every rate b/2V); ``--json`` prints every axis and scaling.  Exit status: 0 done, 1 a VLM
run diverged, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

#: Exit status: trim found, trim failed, bad input.
OK, TRIM_FAILED, BAD_INPUT = 0, 1, 2
#: Rigs of ``trim --rig``.
RIGS = ("free-flight", "free-to-roll", "free-to-pitch")
#: Sources of ``derivatives --source``.
DERIVATIVE_SOURCES = ("vlm", "tables")
#: Default table grid of a build, deg (the stability scenario's).
DEFAULT_TABLE_SIGMA_DEG = (15.0, 20.0, 25.0, 30.0, 35.0)
DEFAULT_TABLE_PSI_DEG = (0.0, 5.0, 10.0)
#: Columns of the mode table, ``(key, header with unit)``.
MODE_COLUMNS = (("name", "mode"), ("eigenvalue_real_1_s", "Re lambda [1/s]"), ("eigenvalue_imag_1_s", "Im lambda [1/s]"),
                ("damping_ratio", "damping [-]"), ("natural_frequency_rad_s", "omega_n [rad/s]"),
                ("period_s", "period [s]"), ("time_to_half_s", "t_half [s]"), ("time_to_double_s", "t_double [s]"))


def finite_or_none(v):
    """``float(v)``, or None for inf / NaN (strict JSON)."""
    v = float(v)
    return v if math.isfinite(v) else None


def mode_record(mode) -> dict:
    """One :class:`flightsim.Mode` as a flat dict (keys of :data:`MODE_COLUMNS`; inf, nan as None)."""
    return {"name": mode.name, "eigenvalue_real_1_s": float(mode.eigenvalue.real),
            "eigenvalue_imag_1_s": float(mode.eigenvalue.imag),
            "damping_ratio": finite_or_none(mode.damping_ratio),
            "natural_frequency_rad_s": float(mode.natural_frequency), "period_s": finite_or_none(mode.period),
            "time_to_half_s": finite_or_none(mode.time_to_half), "time_to_double_s": finite_or_none(mode.time_to_double)}


def is_flight_mode(mode) -> bool:
    """False for the zero roots of position and heading and the quaternion-norm root."""
    return not mode.name.startswith(("neutral", "quaternion"))


def trim_variables_record(trim) -> dict:
    """The trim's named unknowns with units in the keys (angles in deg, speed in m/s)."""
    out = {}
    for k, v in trim.variables.items():
        if k == "speed":
            out["speed_m_s"] = float(v)
        else:  # every other variable is an angle or an input in rad
            out[f"{k}_deg"] = math.degrees(float(v))
    return out


def _fmt(v, spec="10.4g"):
    if v is None:
        return f"{'-':>{spec.split('.')[0]}}"
    return format(v, spec)


def format_modes(records) -> str:
    """A text table of mode records (:func:`mode_record`), one line each, units in the header."""
    width = max([len("mode")] + [len(r["name"]) for r in records])
    head = f"{'mode':<{width}s} " + " ".join(f"{h:>16s}" for _, h in MODE_COLUMNS[1:])
    lines = [head, "-" * len(head)]
    for r in records:
        lines.append(f"{r['name']:<{width}s} " + " ".join(_fmt(r[k], "16.6g") for k, _ in MODE_COLUMNS[1:]))
    return "\n".join(lines)


def _parser():
    p = argparse.ArgumentParser(prog="python -m flightsim", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    t = sub.add_parser("trim", help="trim an aircraft and print its modes",
                       description="Trim an aircraft at sigma (free flight or a one-axis rig) and print its modes.")
    t.add_argument("--aircraft", type=Path, default=None, help="aircraft TOML file (default flightsim.default_aircraft())")
    t.add_argument("--cg", type=float, default=None,
                   help="centre of mass, x / c aft of the apex (default the aircraft's, 0.57 c for the default "
                        "aircraft; the glide trims with it ahead of the tables' centre of pressure)")
    t.add_argument("--sigma-deg", type=float, default=25.0,
                   help="angle of attack (glide) or sting angle (rig), deg (default 25, the middle of the paper's range)")
    t.add_argument("--rig", choices=RIGS, default="free-flight", help="free flight (glide) or a one-axis rig")
    t.add_argument("--speed", type=float, default=15.0, help="tunnel speed of a rig, m/s (default 15)")
    t.add_argument("--psi0-deg", type=float, default=0.0, help="rig: aerodynamic roll angle of the sting, deg")
    t.add_argument("--guess-deg", type=float, default=0.0, help="rig: initial guess of the rig angle, deg")
    t.add_argument("--tables", type=Path, default=None, help="tables file (aero.Tables.save); else built")
    add_table_arguments(t.add_argument_group("table build (without --tables)"), DEFAULT_TABLE_SIGMA_DEG,
                        DEFAULT_TABLE_PSI_DEG)
    t.add_argument("--json", action="store_true", help="print one JSON object")
    t.add_argument("--no-progress", action="store_true", help="no progress bar while the tables build")
    _derivatives_parser(sub)
    return p


def _derivatives_parser(sub) -> None:
    from .derivatives import DEFAULT_ANGLE_STEP, DEFAULT_MAX_TRAVEL, DEFAULT_RATE_STEP, DEFAULT_STEADY_TOLERANCE, SCALINGS

    d = sub.add_parser("derivatives", help="stability derivatives (AVL / DATCOM style) from the VLM or the tables",
                       description="Stability derivatives at sigma and beta, in stability and body axes: "
                                   "quasi-steady from steady VLM runs or implied by the Eq. (1) tables.")
    d.add_argument("--sigma-deg", type=float, required=True, help="resultant angle of attack, deg (alpha at beta = 0)")
    d.add_argument("--beta-deg", type=float, default=0.0, help="sideslip, deg (|beta| <= |sigma|; default 0)")
    d.add_argument("--source", choices=DERIVATIVE_SOURCES, default="vlm",
                   help="vlm: central differences of steady VLM runs (quasi-steady rates, as AVL); tables: the "
                        "derivatives of the Eq. (1) model (its rate terms, see docs/flightsim.md section 15)")
    d.add_argument("--scaling", choices=SCALINGS, default="avl",
                   help="rates of the printed table: avl (p b/2V, q c/2V, r b/2V, c the root chord) or project "
                        "(every rate b/2V); --json gives both")
    d.add_argument("--moment-reference", type=float, default=None,
                   help="moment reference and centre of the rotations, x / c aft of the apex (default 0.5, the "
                        "solver's and the tables'; with --aircraft its centre of mass is used)")
    v = d.add_argument_group("vlm source")
    v.add_argument("--angle-step-deg", type=float, default=math.degrees(DEFAULT_ANGLE_STEP),
                   help=f"central-difference step of alpha and beta, deg (default {math.degrees(DEFAULT_ANGLE_STEP):g})")
    v.add_argument("--rate-step", type=float, default=DEFAULT_RATE_STEP,
                   help=f"central-difference step of p, q, r in rate b/2V (default {DEFAULT_RATE_STEP:g})")
    v.add_argument("--steady-tolerance", type=float, default=DEFAULT_STEADY_TOLERANCE,
                   help=f"a run is steady when every coefficient varies by less than this over a chord "
                        f"(default {DEFAULT_STEADY_TOLERANCE:g})")
    v.add_argument("--max-travel", type=float, default=DEFAULT_MAX_TRAVEL,
                   help=f"chords after which an unsteady run stops (its mean is used; default {DEFAULT_MAX_TRAVEL:g})")
    t = d.add_argument_group("tables source")
    t.add_argument("--tables", type=Path, default=None, help="tables file (aero.Tables.save); else built")
    t.add_argument("--aircraft", nargs="?", const="default", default=None,
                   help="the whole aircraft (increments included) about its centre of mass: FILE.toml, or no value "
                        "for flightsim.default_aircraft(); default the wing alone")
    t.add_argument("--cg", type=float, default=None, help="with --aircraft: its centre of mass, x / c aft of the apex")
    add_table_arguments(d.add_argument_group("lattice (--rows, --aspect-ratio, --attached, --workers: both sources) "
                                             "and table build (without --tables)"),
                        DEFAULT_TABLE_SIGMA_DEG, DEFAULT_TABLE_PSI_DEG)
    d.add_argument("--separation", action="store_const", const=False, default=False, dest="attached",
                   help="leading-edge separation (the default; --attached for attached flow)")
    d.add_argument("--json", action="store_true", help="print one JSON object (both axes, both scalings)")
    d.add_argument("--no-progress", action="store_true", help="no progress bar over the VLM runs or the table build")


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
    parser.add_argument("--cache-dir", type=Path, default=None,
                        help="VLM run cache (default $HIALPHA_CACHE or ~/.cache/hialpha/runs)")
    parser.add_argument("--no-cache", action="store_true", help="do not read or write the run cache")
    parser.add_argument("--rows", type=int, default=None,
                        help="chordwise rows of the delta lattice (default: vlm.DEFAULT_ROWS; the paper's: vlm.PAPER_ROWS, 5)")
    parser.add_argument("--aspect-ratio", type=float, default=1.0,
                        help="delta wing aspect ratio (paper: 1; 0.705 is the 80 deg delta); the default aircraft "
                             "is built for it (flightsim.default_aircraft)")
    parser.add_argument("--attached", action="store_true", help="attached flow (no leading-edge separation)")
    parser.add_argument("--table-sigma-deg", type=float, nargs="+", default=list(sigma_deg),
                        help="sigma grid of the tables, deg")
    parser.add_argument("--table-psi-deg", type=float, nargs="+", default=list(psi_deg),
                        help="psi grid of the tables, deg (>= 0; covers -psi by parity)")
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
    tables = aero.build_tables(wing, np.radians(args.table_sigma_deg), np.radians(args.table_psi_deg),
                               separation=not args.attached, cache_dir=cache_dir, progress=progress,
                               workers=args.workers)
    return wing, tables


def tables_from_options(args, progress=False):
    """Tables from ``args.tables`` or built from the build options (ValueError on bad input)."""
    import aero

    if args.tables is not None:
        if not Path(args.tables).is_file():
            raise ValueError(f"tables file {args.tables} does not exist")
        return aero.Tables.load(args.tables)
    return build_tables_from_args(args, progress)[1]


def trim_and_linearize(aircraft, tables, rig, sigma_deg, *, speed=15.0, psi0_deg=0.0, guess_deg=0.0):
    """Trim one case and linearise it.

    Returns
    -------
    (FlightSystem, TrimResult, Linearization or None)
        The linearisation is None when the trim failed.
    """
    from .aero_blocks import TableAero
    from .linearize import linearize
    from .rigs import FreeFlight, free_to_pitch, free_to_roll
    from .system import FlightSystem
    from .trim import trim_glide, trim_rig

    for name, v in (("--sigma-deg", sigma_deg), ("--speed", speed), ("--psi0-deg", psi0_deg), ("--guess-deg", guess_deg)):
        if not math.isfinite(v):
            raise ValueError(f"{name} must be a finite number, got {v!r}")
    if speed <= 0:
        raise ValueError(f"--speed must be > 0 m/s, got {speed!r}")
    block = TableAero(tables, aircraft)
    sigma = math.radians(sigma_deg)
    if rig == "free-flight":
        system = FlightSystem(FreeFlight(aircraft), block)
        trim = trim_glide(system, sigma=sigma)
    elif rig in ("free-to-roll", "free-to-pitch"):
        make = free_to_roll if rig == "free-to-roll" else free_to_pitch
        system = FlightSystem(make(aircraft, sigma, speed, math.radians(psi0_deg)), block)
        trim = trim_rig(system, math.radians(guess_deg))
    else:
        raise ValueError(f"--rig must be one of {RIGS}, got {rig!r}")
    return system, trim, (linearize(system, trim) if trim.success else None)


def _state_record(system, trim) -> list:
    return [{"name": n, "unit": u, "value": float(v)} for n, u, v in zip(system.state_names, system.state_units, trim.state)]


def _report(args, aircraft, system, trim, lin) -> dict:
    from . import AIRDATA
    from .rigid_body import euler_from_quaternion

    rep = {"aircraft": aircraft.name, "aircraft_file": None if args.aircraft is None else str(args.aircraft),
           "rig": args.rig, "sigma_deg": args.sigma_deg, "success": bool(trim.success), "message": trim.message,
           "residual": float(trim.residual), "variables": trim_variables_record(trim),
           "state": _state_record(system, trim),
           "inputs_deg": {n: math.degrees(float(v)) for n, v in zip(system.input_names, trim.inputs)},
           "airdata": {n: float(v) for n, v in zip(AIRDATA, trim.airdata)}}
    if args.rig == "free-flight":
        rep["euler_deg"] = dict(zip(("roll", "pitch", "yaw"), np.degrees(euler_from_quaternion(trim.state[6:10])).tolist()))
    else:
        rep["speed_m_s"] = args.speed
        rep["psi0_deg"] = args.psi0_deg
    if lin is not None:
        rep["modes"] = [mode_record(m) for m in lin.modes]
        rep["stable"] = bool(lin.stable)
    return rep


def _print_report(rep) -> None:
    print(f"{rep['rig']} trim of {rep['aircraft']} at sigma = {rep['sigma_deg']:g} deg")
    print(f"success: {rep['success']}; residual max |dx/dt| = {rep['residual']:.3e} (state units / s)")
    print(f"message: {rep['message']}")
    print("equilibrium:")
    shown = set()
    for k, v in rep["variables"].items():
        name, unit = k.rsplit("_", 1) if not k.endswith("_m_s") else (k[:-4], "m/s")
        if name == "angle" and len(rep["variables"]) > 1:
            continue  # the rig's angle, already printed under its state name
        shown.add(name)
        print(f"  {name:10s} = {v:12.6g} {unit}")
    for n, v in rep["inputs_deg"].items():
        if n not in shown:
            print(f"  {n:10s} = {v:12.6g} deg (fixed input)")
    if "euler_deg" in rep:
        print("  attitude   = " + ", ".join(f"{k} {v:.6g} deg" for k, v in rep["euler_deg"].items()))
    print("  state      = " + ", ".join(f"{s['name']} {s['value']:.6g} {s['unit']}" for s in rep["state"]))
    if "modes" in rep:
        print(f"modes ({'stable' if rep['stable'] else 'unstable'}; neutral and quaternion-norm roots are not flight modes):")
        print(format_modes(rep["modes"]))


def trim_command(args) -> int:
    """``trim``: returns the exit status (module docstring)."""
    aircraft = load_aircraft(args.aircraft, args.aspect_ratio, args.cg)
    tables = tables_from_options(args, progress=not (args.json or args.no_progress))
    system, trim, lin = trim_and_linearize(aircraft, tables, args.rig, args.sigma_deg, speed=args.speed,
                                           psi0_deg=args.psi0_deg, guess_deg=args.guess_deg)
    rep = _report(args, aircraft, system, trim, lin)
    if args.json:
        print(json.dumps(rep, indent=2))
    else:
        _print_report(rep)
    if not trim.success:
        if not args.json:
            print(f"error: {trim.message}", file=sys.stderr)
        return TRIM_FAILED
    return OK


def derivatives_command(args) -> int:
    """``derivatives``: returns the exit status (module docstring)."""
    import aero
    import vlm

    from .derivatives import derivatives_from_model, derivatives_from_vlm

    for name, value in (("--sigma-deg", args.sigma_deg), ("--beta-deg", args.beta_deg)):
        if not (math.isfinite(value) and abs(value) < 90.0):
            raise ValueError(f"{name} must be a finite angle in (-90, 90) deg, got {value!r}")
    sigma, beta = math.radians(args.sigma_deg), math.radians(args.beta_deg)
    progress = not (args.json or args.no_progress)
    if args.source == "vlm":
        if args.tables is not None or args.aircraft is not None or args.cg is not None:
            raise ValueError("--tables, --aircraft and --cg belong to --source tables")
        rows = vlm.DEFAULT_ROWS if args.rows is None else args.rows
        if rows < 1:
            raise ValueError(f"--rows must be >= 1, got {rows}")
        wing = vlm.delta_wing(args.aspect_ratio, rows=rows)
        options = vlm.SolverOptions() if args.moment_reference is None else \
            vlm.SolverOptions(moment_reference=args.moment_reference)
        kwargs = dict(separation=not args.attached, options=options, angle_step=math.radians(args.angle_step_deg),
                      rate_step=args.rate_step, steady_tolerance=args.steady_tolerance, max_travel=args.max_travel,
                      progress=progress)
        try:
            if args.workers is not None and args.workers > 1:
                with aero.default_executor(args.workers) as pool:
                    result = derivatives_from_vlm(wing, sigma, beta, executor=pool, **kwargs)
            else:
                result = derivatives_from_vlm(wing, sigma, beta, **kwargs)
        except vlm.VLMDivergenceError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return TRIM_FAILED
    else:
        if args.cg is not None and args.aircraft is None:
            raise ValueError("--cg needs --aircraft (the wing alone takes --moment-reference)")
        aircraft = None
        if args.aircraft is not None:
            if args.moment_reference is not None:
                raise ValueError("--moment-reference is for the wing alone; with --aircraft use --cg")
            aircraft = load_aircraft(None if args.aircraft == "default" else Path(args.aircraft), args.aspect_ratio,
                                     args.cg)
        tables = tables_from_options(args, progress=progress)
        result = derivatives_from_model(tables, sigma, beta, aircraft=aircraft, moment_reference=args.moment_reference)
    print(json.dumps(result.to_dict(), indent=2) if args.json else result.table(args.scaling))
    return OK


def main(argv=None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); return the exit status."""
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exc:  # --help (0) or a usage error (2)
        return exc.code if isinstance(exc.code, int) else BAD_INPUT
    try:
        return derivatives_command(args) if args.command == "derivatives" else trim_command(args)
    except (TypeError, ValueError) as exc:  # bad input
        print(f"error: {exc}", file=sys.stderr)
        return BAD_INPUT


__all__ = ["BAD_INPUT", "DERIVATIVE_SOURCES", "MODE_COLUMNS", "OK", "RIGS", "TRIM_FAILED", "add_table_arguments",
           "build_tables_from_args", "derivatives_command", "format_modes", "is_flight_mode", "load_aircraft",
           "main", "mode_record", "tables_from_options", "trim_and_linearize", "trim_variables_record"]
