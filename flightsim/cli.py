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

from .arguments import (
    DEFAULT_TABLE_PSI_DEG,
    DEFAULT_TABLE_SIGMA_DEG,
    add_table_arguments,
    build_tables_from_args,
    load_aircraft,
    tables_from_options,
)
from .records import MODE_COLUMNS, format_modes, is_flight_mode, mode_record, trim_variables_record

#: Exit status: trim found, trim failed, bad input.
OK, TRIM_FAILED, BAD_INPUT = 0, 1, 2
#: Rigs of ``trim --rig``.
RIGS = ("free-flight", "free-to-roll", "free-to-pitch")
#: Sources of ``derivatives --source``.
DERIVATIVE_SOURCES = ("vlm", "tables")


def _parser():
    p = argparse.ArgumentParser(prog="python -m flightsim", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    t = sub.add_parser(
        "trim",
        help="trim an aircraft and print its modes",
        description="Trim an aircraft at sigma (free flight or a one-axis rig) and print its modes.",
    )
    t.add_argument(
        "--aircraft", type=Path, default=None, help="aircraft TOML file (default flightsim.default_aircraft())"
    )
    t.add_argument(
        "--cg",
        type=float,
        default=None,
        help="centre of mass, x / c aft of the apex (default the aircraft's, 0.57 c for the default "
        "aircraft; the glide trims with it ahead of the tables' centre of pressure)",
    )
    t.add_argument(
        "--sigma-deg",
        type=float,
        default=25.0,
        help="angle of attack (glide) or sting angle (rig), deg (default 25, the middle of the paper's range)",
    )
    t.add_argument("--rig", choices=RIGS, default="free-flight", help="free flight (glide) or a one-axis rig")
    t.add_argument("--speed", type=float, default=15.0, help="tunnel speed of a rig, m/s (default 15)")
    t.add_argument("--psi0-deg", type=float, default=0.0, help="rig: aerodynamic roll angle of the sting, deg")
    t.add_argument("--guess-deg", type=float, default=0.0, help="rig: initial guess of the rig angle, deg")
    t.add_argument("--tables", type=Path, default=None, help="tables file (aero.Tables.save); else built")
    add_table_arguments(
        t.add_argument_group("table build (without --tables)"), DEFAULT_TABLE_SIGMA_DEG, DEFAULT_TABLE_PSI_DEG
    )
    t.add_argument("--json", action="store_true", help="print one JSON object")
    t.add_argument("--no-progress", action="store_true", help="no progress bar while the tables build")
    _derivatives_parser(sub)
    return p


def _derivatives_parser(sub) -> None:
    from .derivatives import (
        DEFAULT_ANGLE_STEP,
        DEFAULT_MAX_TRAVEL,
        DEFAULT_RATE_STEP,
        DEFAULT_STEADY_TOLERANCE,
        SCALINGS,
    )

    d = sub.add_parser(
        "derivatives",
        help="stability derivatives (AVL / DATCOM style) from the VLM or the tables",
        description="Stability derivatives at sigma and beta, in stability and body axes: "
        "quasi-steady from steady VLM runs or implied by the Eq. (1) tables.",
    )
    d.add_argument("--sigma-deg", type=float, required=True, help="resultant angle of attack, deg (alpha at beta = 0)")
    d.add_argument("--beta-deg", type=float, default=0.0, help="sideslip, deg (|beta| <= |sigma|; default 0)")
    d.add_argument(
        "--source",
        choices=DERIVATIVE_SOURCES,
        default="vlm",
        help="vlm: central differences of steady VLM runs (quasi-steady rates, as AVL); tables: the "
        "derivatives of the Eq. (1) model (its rate terms, see docs/flightsim.md section 15)",
    )
    d.add_argument(
        "--scaling",
        choices=SCALINGS,
        default="avl",
        help="rates of the printed table: avl (p b/2V, q c/2V, r b/2V, c the root chord) or project "
        "(every rate b/2V); --json gives both",
    )
    d.add_argument(
        "--moment-reference",
        type=float,
        default=None,
        help="moment reference and centre of the rotations, x / c aft of the apex (default 0.5, the "
        "solver's and the tables'; with --aircraft its centre of mass is used)",
    )
    v = d.add_argument_group("vlm source")
    v.add_argument(
        "--angle-step-deg",
        type=float,
        default=math.degrees(DEFAULT_ANGLE_STEP),
        help=f"central-difference step of alpha and beta, deg (default {math.degrees(DEFAULT_ANGLE_STEP):g})",
    )
    v.add_argument(
        "--rate-step",
        type=float,
        default=DEFAULT_RATE_STEP,
        help=f"central-difference step of p, q, r in rate b/2V (default {DEFAULT_RATE_STEP:g})",
    )
    v.add_argument(
        "--steady-tolerance",
        type=float,
        default=DEFAULT_STEADY_TOLERANCE,
        help=f"a run is steady when every coefficient varies by less than this over a chord "
        f"(default {DEFAULT_STEADY_TOLERANCE:g})",
    )
    v.add_argument(
        "--max-travel",
        type=float,
        default=DEFAULT_MAX_TRAVEL,
        help=f"chords after which an unsteady run stops (its mean is used; default {DEFAULT_MAX_TRAVEL:g})",
    )
    t = d.add_argument_group("tables source")
    t.add_argument("--tables", type=Path, default=None, help="tables file (aero.Tables.save); else built")
    t.add_argument(
        "--aircraft",
        nargs="?",
        const="default",
        default=None,
        help="the whole aircraft (increments included) about its centre of mass: FILE.toml, or no value "
        "for flightsim.default_aircraft(); default the wing alone",
    )
    t.add_argument("--cg", type=float, default=None, help="with --aircraft: its centre of mass, x / c aft of the apex")
    add_table_arguments(
        d.add_argument_group(
            "lattice (--rows, --aspect-ratio, --attached, --workers: both sources) and table build (without --tables)"
        ),
        DEFAULT_TABLE_SIGMA_DEG,
        DEFAULT_TABLE_PSI_DEG,
    )
    d.add_argument(
        "--separation",
        action="store_const",
        const=False,
        default=False,
        dest="attached",
        help="leading-edge separation (the default; --attached for attached flow)",
    )
    d.add_argument("--json", action="store_true", help="print one JSON object (both axes, both scalings)")
    d.add_argument("--no-progress", action="store_true", help="no progress bar over the VLM runs or the table build")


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

    for name, v in (
        ("--sigma-deg", sigma_deg),
        ("--speed", speed),
        ("--psi0-deg", psi0_deg),
        ("--guess-deg", guess_deg),
    ):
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
    return [
        {"name": n, "unit": u, "value": float(v)} for n, u, v in zip(system.state_names, system.state_units, trim.state)
    ]


def _report(args, aircraft, system, trim, lin) -> dict:
    from . import AIRDATA
    from .rigid_body import euler_from_quaternion

    rep = {
        "aircraft": aircraft.name,
        "aircraft_file": None if args.aircraft is None else str(args.aircraft),
        "rig": args.rig,
        "sigma_deg": args.sigma_deg,
        "success": bool(trim.success),
        "message": trim.message,
        "residual": float(trim.residual),
        "variables": trim_variables_record(trim),
        "state": _state_record(system, trim),
        "inputs_deg": {n: math.degrees(float(v)) for n, v in zip(system.input_names, trim.inputs)},
        "airdata": {n: float(v) for n, v in zip(AIRDATA, trim.airdata)},
    }
    if args.rig == "free-flight":
        rep["euler_deg"] = dict(
            zip(("roll", "pitch", "yaw"), np.degrees(euler_from_quaternion(trim.state[6:10])).tolist())
        )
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
        print(
            f"modes ({'stable' if rep['stable'] else 'unstable'}; neutral and quaternion-norm roots are not flight modes):"
        )
        print(format_modes(rep["modes"]))


def trim_command(args) -> int:
    """``trim``: returns the exit status (module docstring)."""
    aircraft = load_aircraft(args.aircraft, args.aspect_ratio, args.cg)
    tables = tables_from_options(args, progress=not (args.json or args.no_progress))
    system, trim, lin = trim_and_linearize(
        aircraft, tables, args.rig, args.sigma_deg, speed=args.speed, psi0_deg=args.psi0_deg, guess_deg=args.guess_deg
    )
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
        reference = {} if args.moment_reference is None else {"moment_reference": args.moment_reference}
        wing = vlm.delta_wing(args.aspect_ratio, rows=rows, **reference)
        kwargs = dict(
            separation=not args.attached,
            angle_step=math.radians(args.angle_step_deg),
            rate_step=args.rate_step,
            steady_tolerance=args.steady_tolerance,
            max_travel=args.max_travel,
            progress=progress,
        )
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
            aircraft = load_aircraft(
                None if args.aircraft == "default" else Path(args.aircraft), args.aspect_ratio, args.cg
            )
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


__all__ = [
    "BAD_INPUT",
    "DERIVATIVE_SOURCES",
    "MODE_COLUMNS",
    "OK",
    "RIGS",
    "TRIM_FAILED",
    "add_table_arguments",
    "build_tables_from_args",
    "derivatives_command",
    "format_modes",
    "is_flight_mode",
    "load_aircraft",
    "main",
    "mode_record",
    "tables_from_options",
    "trim_and_linearize",
    "trim_variables_record",
]
