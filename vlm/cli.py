"""Command line for the unsteady vortex-lattice solver: ``python -m vlm`` / ``hialpha-vlm``.

Runs one steady case or prescribed motion on a delta (default) or rectangular wing from an
impulsive start and prints the final six coefficients, as a table or (``--json``) as JSON.
Angles are given in degrees on the command line (options ending in ``-deg``) and converted
with :func:`numpy.radians`; rates and frequencies are the paper's dimensionless numbers:

* coning rate  phi_dot b / (2U)  (``--rate``),
* reduced frequency  k = omega b / (2U)  (``--kb``, ``--kb1``, ``--kb2``), the paper's and the
  rest of the toolkit's (the tables, the model, the scenarios); the former flags in
  omega c / (2U) (``--reduced-frequency``, ``--k1``, ...) exit with the conversion,

converted to rad/s with the wing's span b, root chord c and the flight speed U (1 m/s with a
1 m root chord, so that time equals chords travelled; the coefficients do not depend on it).

Exit codes: 0 success, 2 invalid input (argparse usage errors and ``ValueError`` from the
library), 3 the solver diverged (:class:`vlm.VLMDivergenceError`).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from . import plotting
from .geometry import DEFAULT_ROWS, PAPER_ROWS, delta_wing, rectangular_wing
from .motion import CombinedMotion, Coning, PitchOscillation, RollOscillation, Steady
from .simulate import simulate
from .coefficients import COEFFICIENTS, DESCRIPTIONS
from .options import PAPER, SolverOptions
from .solver import VLMDivergenceError

PROG = "hialpha-vlm"
SPEED = 1.0  # m/s; with a 1 m root chord, time in s equals chords travelled
ROOT_CHORD = 1.0  # m
MOTIONS = ("steady", "coning", "pitch", "roll", "combined")

#: Defaults of the motion parameters, filled in for the motions that use them.
MOTION_DEFAULTS = {
    "rate": {"coning": 0.1, "combined": 0.0},
    "amplitude_deg": {"pitch": 5.0, "roll": 5.0},
    "reduced_frequency": {"pitch": 0.1, "roll": 0.1},
    "sigma1_deg": {"combined": 0.0},
    "psi1_deg": {"combined": 0.0},
    "reduced_frequency1": {"combined": 0.0},
    "reduced_frequency2": {"combined": 0.0},
}


# --------------------------------------------------------------------------- argument types
def _number(text):
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return v


def _positive(text):
    v = _number(text)
    if v <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text!r}")
    return v


def _non_negative(text):
    v = _number(text)
    if v < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text!r}")
    return v


def _count(text):
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return v


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog=PROG,
        description=(
            "Unsteady vortex-lattice run of a flat delta or rectangular wing with leading-edge "
            "separation (Katz & Schiff): a steady case or a prescribed motion from an impulsive "
            "start.  Prints the final six body-axis coefficients CX CY CN Cl Cm Cn."
        ),
        epilog=(
            "Angles in degrees, rates dimensionless on the span b, as in the paper: coning rate "
            "phi_dot b/(2U), reduced frequency k = omega b/(2U).  Steady and coning runs stop "
            "at steady state unless --travel is given; oscillations need --travel.  "
            "Exit codes: 0 ok, 2 invalid input, 3 solver diverged.  "
            "Example: %(prog)s --motion pitch --sigma-deg 20 --amplitude-deg 5 "
            "--kb 0.1 --travel 10 --plot histories.png"
        ),
    )
    g = p.add_argument_group("wing")
    g.add_argument(
        "--planform", choices=("delta", "rectangular"), default="delta", help="planform shape (default: %(default)s)"
    )
    g.add_argument(
        "--aspect-ratio",
        type=_positive,
        default=1.0,
        metavar="AR",
        help="aspect ratio b^2/S (default: %(default)s; delta AR 1 has leading-edge sweep 75.96 deg)",
    )
    g.add_argument(
        "--rows",
        type=_count,
        default=None,
        help=f"chordwise panel rows (default: {DEFAULT_ROWS} for delta, {PAPER_ROWS} with --preset paper, 4 for rectangular)",
    )
    g.add_argument(
        "--columns", type=_count, default=None, help="spanwise panel columns, rectangular wing only (default: 13)"
    )
    g.add_argument(
        "--moment-reference",
        type=_number,
        default=0.5,
        metavar="X_C",
        help="moment reference point and centre of the rotations, x / c aft of the apex (the leading "
        "edge of a rectangular wing; default: %(default)s)",
    )

    g = p.add_argument_group("motion (angles in deg; rates dimensionless)")
    g.add_argument(
        "--motion",
        choices=MOTIONS,
        default="steady",
        help="steady flight, steady coning, pitch or roll oscillation, or the paper's "
        "combined motion (Eq. 9) (default: %(default)s)",
    )
    g.add_argument(
        "--sigma-deg",
        type=_number,
        default=25.0,
        metavar="DEG",
        help="resultant angle of attack sigma (mean value sigma0 for oscillations), in (-90, 90) (default: %(default)s)",
    )
    g.add_argument(
        "--psi-deg",
        type=_number,
        default=0.0,
        metavar="DEG",
        help="aerodynamic roll angle psi (mean value psi0 for oscillations), in [-180, 180] (default: %(default)s)",
    )
    g.add_argument(
        "--rate",
        type=_number,
        default=None,
        help="coning rate phi_dot b/(2U) for coning (default 0.1) and omega3 of combined (default 0)",
    )
    g.add_argument(
        "--amplitude-deg",
        type=_non_negative,
        default=None,
        metavar="DEG",
        help="oscillation amplitude of sigma (pitch) or psi (roll) (default 5)",
    )
    g.add_argument(
        "--kb",
        dest="reduced_frequency",
        type=_positive,
        default=None,
        metavar="K",
        help="reduced frequency k = omega b/(2U) of pitch or roll, b the span (default 0.1)",
    )
    g.add_argument(
        "--sigma1-deg",
        type=_non_negative,
        default=None,
        metavar="DEG",
        help="combined: pitch amplitude sigma1 (default 0)",
    )
    g.add_argument(
        "--psi1-deg", type=_non_negative, default=None, metavar="DEG", help="combined: roll amplitude psi1 (default 0)"
    )
    g.add_argument(
        "--kb1",
        dest="reduced_frequency1",
        type=_non_negative,
        default=None,
        metavar="K1",
        help="combined: reduced frequency of the pitch oscillation, omega1 b/(2U) (default 0)",
    )
    g.add_argument(
        "--kb2",
        dest="reduced_frequency2",
        type=_non_negative,
        default=None,
        metavar="K2",
        help="combined: reduced frequency of the roll oscillation, omega2 b/(2U) (default 0)",
    )
    for old, new in (
        ("--reduced-frequency", "--kb"),
        ("--reduced-frequency1", "--kb1"),
        ("--k1", "--kb1"),
        ("--reduced-frequency2", "--kb2"),
        ("--k2", "--kb2"),
    ):
        g.add_argument(old, action=_Renamed, new=new, help=argparse.SUPPRESS)

    g = p.add_argument_group("run")
    g.add_argument(
        "--travel",
        type=_positive,
        default=None,
        metavar="CHORDS",
        help="chords to travel U t/c (default for steady and coning: run to steady state; "
        "required for pitch, roll, combined)",
    )
    g.add_argument(
        "--max-travel",
        type=_positive,
        default=30.0,
        metavar="CHORDS",
        help="longest run when running to steady state (default: %(default)s)",
    )
    g.add_argument(
        "--attached", action="store_true", help="attached flow: leading-edge separation off, trailing-edge wake only"
    )
    g.add_argument(
        "--preset",
        choices=("default", "paper"),
        default="default",
        help="solver settings: library defaults, or the paper's (vlm.PAPER: U dt/c = 0.2, 5 rows); "
        "the options below override the preset (default: %(default)s)",
    )
    g.add_argument(
        "--time-step",
        type=_positive,
        default=None,
        metavar="UDT_C",
        help="chords per step U dt/c, < 10 (default: one chordwise panel length)",
    )
    g.add_argument(
        "--core",
        type=_non_negative,
        default=None,
        help="vortex core radius of free elements, in shed-row spacings U dt (default 0.5)",
    )
    g.add_argument(
        "--shed-core",
        type=_positive,
        default=None,
        metavar="FRACTION",
        help="core of newly shed vorticity as a fraction of --core, in (0, 1]; it grows to --core "
        "over one chord of travel (default 1: one core)",
    )
    g.add_argument(
        "--bound-core",
        type=_non_negative,
        default=None,
        metavar="FRACTION",
        help="core with which the wing's bound segments act on free nodes, as a fraction of --core, "
        "in [0, 1] (default 1/sqrt(3), the sheet-equivalent core; 0: the singular law; 1: the free core)",
    )
    g.add_argument(
        "--wake-length",
        type=_positive,
        default=None,
        metavar="CHORDS",
        help="chords of travel a shed row is kept (default 4)",
    )
    g.add_argument(
        "--precision",
        choices=("double", "mixed"),
        default=None,
        help="arithmetic of the free vorticity's velocity sums: double (default) or mixed (float32, about "
        "2.5 times faster on refined lattices, loads to about 1e-5)",
    )

    g = p.add_argument_group("output")
    g.add_argument("--json", action="store_true", help="print machine-readable JSON instead of a table")
    g.add_argument(
        "--plot",
        type=Path,
        default=None,
        metavar="PATH",
        help="write a PNG of the six coefficient histories and the motion angles vs U t/c",
    )
    g.add_argument(
        "--wake",
        type=Path,
        default=None,
        metavar="PATH",
        help="write a PNG 3-D picture of the wing and its rolled-up wake at the end of the run",
    )
    g.add_argument(
        "--crossflow",
        type=Path,
        default=None,
        metavar="PATH",
        help="write a PNG of the leading-edge sheets cut by crossflow planes at x/c 0.5, 0.8 and 1 "
        "(the spiral and its core) at the end of the run",
    )
    g.add_argument(
        "--loading",
        type=Path,
        default=None,
        metavar="PATH",
        help="write a PNG of the spanwise loading at the end of the run (a separated run beside the "
        "same motion in attached flow)",
    )
    g.add_argument("--progress", action="store_true", help="show a progress bar (tqdm, on stderr)")
    return p


# ------------------------------------------------------------------------------ validation
def _check(parser, args):
    """Cross-option checks that argparse types cannot express; fills in motion defaults."""
    err = parser.error
    if args.columns is not None and args.planform != "rectangular":
        err("--columns applies only to --planform rectangular")
    if not -90.0 < args.sigma_deg < 90.0:
        err(f"--sigma-deg must be in (-90, 90) degrees, got {args.sigma_deg:g}")
    if not -180.0 <= args.psi_deg <= 180.0:
        err(f"--psi-deg must be in [-180, 180] degrees, got {args.psi_deg:g}")
    for name, defaults in MOTION_DEFAULTS.items():
        value = getattr(args, name)
        if value is None:
            setattr(args, name, defaults.get(args.motion))
        elif args.motion not in defaults:
            option = "--" + name.replace("_", "-")
            err(f"{option} does not apply to --motion {args.motion} (only to {' or '.join(defaults)})")
    if args.motion in ("pitch", "combined"):
        amp, opt = (
            (args.amplitude_deg, "--amplitude-deg") if args.motion == "pitch" else (args.sigma1_deg, "--sigma1-deg")
        )
        limit = 90.0 - abs(args.sigma_deg)
        if not amp < limit:
            err(f"{opt} must be < 90 - |sigma| = {limit:g} degrees, got {amp:g}")
    if args.motion == "roll" and not args.amplitude_deg < 180.0:
        err(f"--amplitude-deg must be < 180 degrees for roll, got {args.amplitude_deg:g}")
    if args.motion == "combined":
        if args.psi1_deg >= 180.0:
            err(f"--psi1-deg must be < 180 degrees, got {args.psi1_deg:g}")
        if args.sigma1_deg > 0 and args.reduced_frequency1 == 0:
            err("--kb1 must be > 0 when --sigma1-deg is non-zero")
        if args.psi1_deg > 0 and args.reduced_frequency2 == 0:
            err("--kb2 must be > 0 when --psi1-deg is non-zero")
    if args.travel is None and args.motion not in ("steady", "coning"):
        err(f"--travel (chords) is required for --motion {args.motion}: only steady and coning runs stop by themselves")
    if args.time_step is not None and args.time_step >= 10.0:
        err(f"--time-step must be < 10 chords per step, got {args.time_step:g}")
    if args.core is not None and args.core >= 100.0:
        err(f"--core must be < 100 shed-row spacings, got {args.core:g}")
    if args.shed_core is not None and args.shed_core > 1.0:
        err(f"--shed-core must be a fraction of --core in (0, 1], got {args.shed_core:g}")
    if args.bound_core is not None and args.bound_core > 1.0:
        err(f"--bound-core must be a fraction of --core in [0, 1], got {args.bound_core:g}")
    if args.wake_length is not None and args.wake_length >= 1e3:
        err(f"--wake-length must be < 1000 chords, got {args.wake_length:g}")
    for option, path in (
        ("--plot", args.plot),
        ("--wake", args.wake),
        ("--crossflow", args.crossflow),
        ("--loading", args.loading),
    ):
        if path is None:
            continue
        if path.exists() and path.is_dir():
            err(f"{option}: {path} is a directory; give a file name such as wake.png")
        if not path.parent.is_dir():
            err(f"{option}: directory {str(path.parent)!r} does not exist")
        if path.suffix and path.suffix[1:].lower() not in _image_formats():
            err(f"{option}: unsupported image format {path.suffix!r} (use .png)")


def _image_formats():
    from matplotlib.backend_bases import FigureCanvasBase

    return FigureCanvasBase.get_supported_filetypes()


# ------------------------------------------------------------------------------- building
def _wing(args):
    if args.planform == "delta":
        return delta_wing(
            args.aspect_ratio, rows=args.rows, root_chord=ROOT_CHORD, moment_reference=args.moment_reference
        )
    return rectangular_wing(
        args.aspect_ratio,
        rows=args.rows,
        columns=args.columns if args.columns is not None else 13,
        chord=ROOT_CHORD,
        moment_reference=args.moment_reference,
    )


def _options(args):
    base = PAPER if args.preset == "paper" else SolverOptions()
    overrides = {
        k: getattr(args, k)
        for k in ("time_step", "core", "shed_core", "bound_core", "wake_length", "precision")
        if getattr(args, k) is not None
    }
    return base.replace(**overrides)


class _Renamed(argparse.Action):
    """A former flag in omega c / (2U): exit 2 with the conversion to the flag in omega b / (2U)."""

    def __init__(self, option_strings, dest, new, **kwargs):
        self.new = new
        super().__init__(option_strings, dest, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        try:
            hint = f" (on the AR 1 delta, b = c / 2: {self.new} {0.5 * float(values):g})"
        except ValueError:
            hint = ""
        parser.error(
            f"{option_string} was the reduced frequency omega c/(2U); the command line now takes the "
            f"paper's k = omega b/(2U), b the span, as the tables and scenarios do: give {self.new} "
            f"= {option_string} x b / c{hint}"
        )


def _motion(args, wing):
    """The motion in radians and rad/s, and the derived rates recorded in the settings."""
    sigma, psi = np.radians(args.sigma_deg), np.radians(args.psi_deg)
    rate_to_si = 2.0 * SPEED / wing.span  # phi_dot = rate * 2U / b
    k_to_si = 2.0 * SPEED / wing.span  # omega = k * 2U / b
    m = args.motion
    if m == "steady":
        return Steady(sigma, psi), {}
    if m == "coning":
        w = args.rate * rate_to_si
        return Coning(sigma, psi, w), {"phi_dot_rad_s": w}
    if m in ("pitch", "roll"):
        w = args.reduced_frequency * k_to_si
        cls = PitchOscillation if m == "pitch" else RollOscillation
        return cls(sigma, psi, np.radians(args.amplitude_deg), w), {"omega_rad_s": w}
    w1, w2 = args.reduced_frequency1 * k_to_si, args.reduced_frequency2 * k_to_si
    w3 = args.rate * rate_to_si
    motion = CombinedMotion(sigma, np.radians(args.sigma1_deg), w1, psi, np.radians(args.psi1_deg), w2, w3)
    return motion, {"omega1_rad_s": w1, "omega2_rad_s": w2, "omega3_rad_s": w3}


#: Most memory (bytes) spent on keeping wake copies while waiting for a steady state.
_WAKE_KEEP_BYTES = 256 * 2**20


def _wake_steps(args, wing, options):
    """Chords of travel at which ``simulate`` keeps a copy of the wake, for ``--wake``.

    A fixed-travel run keeps only its last step.  A run to steady state stops at a step not
    known in advance (at the earliest once the wake has reached its full length), so every
    step from there on is kept, when that fits in a modest amount of memory; otherwise none
    is kept and :func:`main` replays the run to its last step.
    """
    if args.wake is None and args.crossflow is None:
        return ()
    per_step = options.chords_per_step(wing)
    n_max = int(np.ceil((args.travel if args.travel is not None else args.max_travel) / per_step - 1e-9))
    if args.travel is not None:
        return [n_max * per_step]
    n_first = max(1, int(np.floor(options.wake_length / per_step)) - 1)
    rows = int(np.ceil(options.wake_length / per_step)) + 2
    size = (n_max - n_first + 1) * rows * (2 * len(wing.nodes)) * 4 * 8
    return list(per_step * np.arange(n_first, n_max + 1)) if size <= _WAKE_KEEP_BYTES else ()


def _settings(args, options, derived):
    s = {
        "planform": args.planform,
        "aspect_ratio": args.aspect_ratio,
        "rows": args.rows,
        "columns": args.columns,
        "motion": args.motion,
        "sigma_deg": args.sigma_deg,
        "psi_deg": args.psi_deg,
    }
    for name, defaults in MOTION_DEFAULTS.items():
        if args.motion in defaults:
            s[name] = getattr(args, name)
    s.update(derived)
    s.update(
        {
            "travel": args.travel,
            "max_travel": args.max_travel if args.travel is None else None,
            "separation": not args.attached,
            "preset": args.preset,
            "speed_m_s": SPEED,
            "root_chord_m": ROOT_CHORD,
            "solver_options": dataclasses.asdict(options),
        }
    )
    return s


# ------------------------------------------------------------------------------- reporting
def _table(report, motion_text):
    w = report["wing"]
    lines = [
        f"{PROG}: {w['name']}",
        f"  motion     {motion_text}",
        f"  flow       {'leading-edge separation' if report['settings']['separation'] else 'attached (separation off)'}",
        f"  run        {report['travel']:.4g} chords in {report['steps']} steps of U dt/c = {report['chords_per_step']:.4g}",
    ]
    if report["steady"] is not None:
        lines.append(f"  steady     {'reached' if report['steady'] else 'NOT reached (stopped at --max-travel)'}")
    lines += [
        f"  wall time  {report['wall_time_s']:.2f} s",
        "",
        "  coefficient                          final",
        "  " + "-" * 43,
    ]
    for k in COEFFICIENTS:
        value = f"{report['coefficients'][k]:+.6f}".replace("-0.000000", "+0.000000")
        lines.append(f"  {k:<3} {DESCRIPTIONS[k]:<28} {value}")
    if report["settings"]["separation"]:
        lines.append("  note: the separated loads converge to a limit above the measured ones, and the paper's 5")
        lines.append(
            "        rows do not resolve them (docs/results.md; docs/method.md, 'Status of the separated solution')"
        )
    for key, what in (
        ("plot", "histories"),
        ("wake", "wake picture"),
        ("crossflow", "crossflow picture"),
        ("loading", "spanwise loading"),
    ):
        if key in report["files"]:
            lines.append(f"  {what} written to {report['files'][key]}")
    return "\n".join(lines)


def _error(message, code):
    print(f"{PROG}: error: {' '.join(str(message).split())}", file=sys.stderr)
    return code


def main(argv=None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); return the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if args.preset == "paper" and args.rows is None:
            args.rows = PAPER_ROWS
        if args.rows is None:
            args.rows = DEFAULT_ROWS if args.planform == "delta" else 4
        _check(parser, args)
    except SystemExit as exc:  # argparse: --help (0) or a usage error (2)
        return exc.code if isinstance(exc.code, int) else 2

    try:
        wing = _wing(args)
        options = _options(args)
        motion, derived = _motion(args, wing)
        per_step = options.chords_per_step(wing)
        run = dict(
            separation=not args.attached,
            speed=SPEED,
            options=options,
            max_travel=args.max_travel,
            progress=args.progress,
        )
        start = time.perf_counter()
        result = simulate(wing, motion, travel=args.travel, snapshots=_wake_steps(args, wing, options), **run)
        wall = time.perf_counter() - start
        snap = None
        if args.wake is not None or args.crossflow is not None:
            last = result.snapshots[-1] if result.snapshots else None
            if last is not None and last.step == result.time.size:
                snap = last
            else:  # the kept wakes missed the last step: replay the (deterministic) run to it
                replay = simulate(
                    wing,
                    motion,
                    travel=float(result.travel[-1]),
                    snapshots=[float(result.travel[-1])],
                    **{**run, "progress": False},
                )
                snap = replay.snapshots[-1]
        loading = None
        if args.loading is not None:
            loading = {"separated" if not args.attached else "attached": result}
            if not args.attached:
                attached = {**run, "separation": False, "progress": False}
                loading["attached"] = simulate(wing, motion, travel=float(result.travel[-1]), **attached)
    except (TypeError, ValueError) as exc:  # bad input
        return _error(exc, 2)
    except VLMDivergenceError as exc:
        return _error(exc, 3)

    motion_text = plotting.describe_motion(motion, wing, SPEED)
    files = {}
    if args.plot is not None:
        files["plot"] = str(plotting.plot_histories(result, args.plot))
    if snap is not None and args.wake is not None:
        files["wake"] = str(plotting.plot_wake(snap, wing, args.wake, title=motion_text))
    if loading is not None:
        files["loading"] = str(plotting.plot_spanwise_loading(loading, args.loading, title=motion_text))
    if snap is not None and args.crossflow is not None:
        files["crossflow"] = str(plotting.plot_crossflow(snap, wing, args.crossflow, title=motion_text))

    report = {
        "coefficients": result.final(),
        "settings": _settings(args, options, derived),
        "wing": wing.describe(),
        "motion": motion_text,
        "travel": float(result.travel[-1]),
        "steps": int(result.travel.size),
        "chords_per_step": float(per_step),
        "steady": result.steady,
        "wall_time_s": wall,
        "max_wake_speed": float(np.max(result.max_wake_speed)),
        "penetrations": int(np.sum(result.penetrations)),
        "files": files,
    }
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(_table(report, motion_text))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
