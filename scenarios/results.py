"""The project's measured results, generated in one table: ``python -m scenarios.results``.

Every number the documents quote about the solver's accuracy comes from here, with the
command that reproduces it; the documents link to the file this writes (``docs/results.md``
by default) instead of copying numbers.  Sections:

1. attached flow: the AR 1 delta's lift slope and centre of pressure on each lattice, against
   lifting-surface theory;
2. separated steady loads on each lattice at each sigma: CN, its spread over the last chords,
   the centre of pressure, against experiment and the suction analogy, and the default
   lattice against the twice-refined one;
3. the sensitivity of the separated CN on the default lattice to each numerical length (the
   core, the bound-on-free core, the launch length, the clearance layer, the time step);
4. the tables' rate terms at psi = 0 on each of ``--rate-rows`` lattices (``aero.build_tables``
   through the run cache, so a second generation reuses the runs);
5. the momentum check: the wing's loads against -rho dI/dt, I the vortex impulse of the bound
   and free rings, the whole wake free (no frozen or dropped rows), so that the two agree
   where every free element is force-free;
6. the paper's validation: the model against the direct runs of the six complex motions
   (``scenarios.paper``'s ``summary.json``, run here unless ``--paper-summary`` names one);
7. where the model breaks down: the first reduced frequency at which its error exceeds the
   threshold, per amplitude (``scenarios.breakdown``'s ``breakdown.json``, run here unless
   ``--breakdown-summary`` names one);
8. the default aircraft's glide trim and modes against sigma, and the wing-rock onset of the
   free-to-roll rig (``scenarios.stability``'s ``stability.json``, run here unless
   ``--stability-summary`` names one);
9. wing rock on the free-to-roll rig, the table model against the coupled VLM, for the 76 and
   80 deg deltas (``python -m scenarios.wing_rock --preset levin-katz``, run here unless
   ``--wing-rock-folder`` names its output);
10. stability derivatives (``flightsim.derivatives_from_vlm`` / ``derivatives_from_model``):
    the attached lift slope and roll damping against the lattice, the default wing's
    derivatives in separated flow by both routes, the tables' neutral point against sigma and
    the VLM route's finite-difference steps;
11. the default aircraft's steady spins and turns on the separated tables
    (``flightsim.trim_spin``);
12. the characteristic motions' parameters (amplitude, frequency, coning rate, transient),
    each varied alone at one grid point, and the clearance layer off: how far the Eq. (1)
    rate terms move (``--no-motion-study`` skips it).

Each section ends with its targets and whether they are met.  References: lifting-surface
theory's CL_alpha 1.293 per rad and x_cp 0.6165 c for AR 1 (the values Polhamus, NASA TN
D-3767, 1966, uses as Kp); experiment, Polhamus's Fig. 12 (CL 0.708 at 20.1 deg, 0.916 at
25.1 deg, CN = CL / cos alpha); the suction analogy with Kp 1.293 and Kv 3.137.

Exit status 0 on success, 2 on bad arguments, 3 when a VLM run diverges.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import vlm
from aero.build import build_tables, default_cache_dir, default_executor
from aero.characteristic import CharacteristicMotions
from aero.tables import code_version
from aero.validation import gather

from . import breakdown, paper, stability, wing_rock
from ._cli import output_folder_problem, run_or_exit_code, write_summary
from ._reference import EXPERIMENT, suction_analogy_cn

#: Lifting-surface theory for the flat AR 1 delta: CL_alpha per rad and x_cp / c.
CL_ALPHA_THEORY, XCP_THEORY = 1.293, 0.6165
#: Incidence of the attached-flow slope, deg (small: the slope is CL / alpha there).
ATTACHED_ALPHA_DEG = 2.0
#: Targets of the separated solution (the project's acceptance bands).
TARGETS = {
    "attached slope within": 0.05,  # of lifting-surface theory, default lattice
    "x_cp band": (0.57, 0.67),  # separated, default lattice
    "refinement CN within": 0.05,  # default lattice against twice its rows
    "refinement x_cp within": 0.02,  # c
    "CN within analogy": 0.12,  # goal, default lattice
    "sensitivity within": 0.05,  # goal: CN over each length's range
}
#: Half the default lattice's step, U dt / c (the delta's row chord is c / rows).
HALF_STEP = {"time_step": 0.5 / vlm.DEFAULT_ROWS}
#: The numerical lengths varied on the default lattice: (label, SolverOptions keywords).
SENSITIVITY = (
    ("core x 0.5", {"core": 0.25}),
    ("core x 1.5", {"core": 0.75}),
    ("bound-on-free core 0 (singular)", {"bound_core": 0.0}),
    ("bound-on-free core 1 (free core)", {"bound_core": 1.0}),
    ("launch length x 0.5", {"launch_fraction": 0.5}),
    ("launch length x 1.5", {"launch_fraction": 1.5}),
    ("clearance layer off", {"clearance": 0.0}),
    ("clearance layer x 2", {"clearance": 2.0}),
    ("shed core x 0.5", {"shed_core": 0.5}),
    ("time step x 0.5 (the core follows)", HALF_STEP),
    ("time step x 0.5, core radius x 0.25", {**HALF_STEP, "core": 0.25}),
    ("time step x 0.5, core radius x 0.75", {**HALF_STEP, "core": 0.75}),
    ("time step x 0.5, core radius held", {**HALF_STEP, "core": 1.0}),
)
#: Incidences of the momentum check, deg, and its travel and averaging window, chords (the
#: whole wake is free, so a run costs several times a default one: it is kept short and its
#: free-vorticity sums run in mixed precision, which moves steady loads by about 1e-5).
MOMENTUM_SIGMA_DEG = (20.0, 25.0)
MOMENTUM_TRAVEL, MOMENTUM_WINDOW = 8.0, 4.0


#: Lattices of the attached derivatives' convergence (rows); the separated comparison's
#: condition (deg), lattice and tables grid (deg; flightsim's command line's).
DERIVATIVE_ROWS = (4, 5, 6, 8, 10, 14, 20)
DERIVATIVE_SEPARATED = {
    "sigma_deg": 20.0,
    "rows": vlm.DEFAULT_ROWS,
    "table_sigma_deg": (15.0, 20.0, 25.0, 30.0, 35.0),
    "table_psi_deg": (0.0, 5.0, 10.0),
}
#: The derivatives the separated comparison reports, (coefficient, variable), stability axes,
#: AVL's rate scaling.
DERIVATIVE_COLUMNS = (
    ("CL", "alpha"),
    ("CD", "alpha"),
    ("Cm", "alpha"),
    ("Cl", "beta"),
    ("Cn", "beta"),
    ("Cl", "p"),
    ("Cn", "p"),
    ("CL", "q"),
    ("Cm", "q"),
    ("Cl", "r"),
    ("Cn", "r"),
)
#: Slender-wing theory's roll damping of a delta, -pi A / 32 per p b/2V (Ribner), for AR 1.
CL_P_SLENDER = -np.pi / 32.0
#: The step study of the VLM derivatives: its cases (rows, separation, sigma deg), its steps
#: (alpha and beta step deg, rate step b/2V; the command line's default second) and the
#: derivatives it reports, (coefficient, variable).
DERIVATIVE_STEP_CASES = ((5, False, 20.0), (5, True, 30.0), (vlm.DEFAULT_ROWS, True, 20.0))
DERIVATIVE_STEPS = ((0.25, 0.0025), (0.5, 0.005), (1.0, 0.01), (2.0, 0.02))
DERIVATIVE_STEP_COLUMNS = (
    ("CL", "alpha"),
    ("Cm", "alpha"),
    ("Cl", "beta"),
    ("Cn", "beta"),
    ("Cl", "p"),
    ("Cm", "q"),
    ("Cn", "r"),
)
#: The characteristic motions' parameters, each varied alone from its default at one grid
#: point (sigma, psi deg), on the default lattice with separation and on the paper's attached
#: (``MOTION_LATTICES``), and the clearance layer off, at three amplitudes (its lift of the
#: sheet is a non-smooth constraint, which makes the terms depend on the amplitude): (label,
#: ``aero.CharacteristicMotions`` keywords, ``vlm.SolverOptions.replace`` keywords), and the
#: rate terms reported, (motion, coefficient).
MOTION_POINT_DEG = (25.0, 5.0)
MOTION_LATTICES = ((True, vlm.DEFAULT_ROWS), (False, vlm.PAPER_ROWS))  # (separation, rows)
_AMPLITUDES = {a: {"pitch_amplitude": float(np.radians(a)), "roll_amplitude": float(np.radians(a))} for a in (0.5, 1.9)}
MOTION_VARIANTS = (
    ("amplitudes 0.5 deg", _AMPLITUDES[0.5], {}),
    ("amplitudes 1.9 deg", _AMPLITUDES[1.9], {}),
    ("frequencies k = 0.1", {"pitch_frequency": 0.1, "roll_frequency": 0.1}, {}),
    ("coning rate 0.025", {"coning_rates": (0.025,)}, {}),
    ("coning rate 0.1", {"coning_rates": (0.1,)}, {}),
    ("transient 16 chords", {"transient": 16.0}, {}),
    ("clearance layer off", {}, {"clearance": 0.0}),
    ("clearance layer off, amplitudes 0.5 deg", _AMPLITUDES[0.5], {"clearance": 0.0}),
    ("clearance layer off, amplitudes 1.9 deg", _AMPLITUDES[1.9], {"clearance": 0.0}),
)
MOTION_TERMS = (
    ("sigma_dot", "CN"),
    ("sigma_dot", "Cm"),
    ("psi_dot", "Cl"),
    ("psi_dot", "Cn"),
    ("phi_dot", "CN"),
    ("phi_dot", "Cl"),
)
#: The default aircraft on the separated tables of ``DERIVATIVE_SEPARATED``: the incidences
#: (deg) of its steady spins (ailerons neutral) and turns at ``TURN_RATE`` (rad/s, to the
#: right), and of the tables' neutral point (inside the grid, where it is not one-sided).
SPIN_SIGMA_DEG = (20.0, 25.0, 30.0)
TURN_RATE = 0.5
NEUTRAL_POINT_SIGMA_DEG = (17.5, 20.0, 22.5, 25.0, 27.5, 30.0, 32.5)


#: The scenarios whose summaries the results report: (name, module, summary file); each has an
#: option --<name>-summary naming that file (default: run the scenario here; 'none': skip).
SUMMARIES = (
    ("paper", paper, "summary.json"),
    ("breakdown", breakdown, "breakdown.json"),
    ("stability", stability, "stability.json"),
)
#: The wing-rock preset the results report.
WING_ROCK_PRESET = "levin-katz"


def steady_point(rows: int, sigma_deg: float, separation: bool, travel: float, window: float, options: dict) -> dict:
    """One steady run of the AR 1 delta on ``rows`` rows: the mean and the spread of CN and
    Cm over the last ``window`` chords of ``travel``, the centre of pressure (x / c) and the
    lift slope CL / alpha; ``options`` are ``vlm.SolverOptions.replace`` keywords."""
    wing = vlm.delta_wing(rows=rows)
    t0 = time.perf_counter()
    r = vlm.simulate(
        wing,
        vlm.Steady(np.radians(sigma_deg)),
        travel=travel,
        separation=separation,
        options=vlm.SolverOptions().replace(**options),
    )
    last = r.travel >= r.travel[-1] - window
    c = {k: np.asarray(r.coefficients[k])[last] for k in ("CN", "CX", "Cm")}
    alpha = np.radians(sigma_deg)
    cn, cm = float(c["CN"].mean()), float(c["Cm"].mean())
    cl = cn * np.cos(alpha) + float(c["CX"].mean()) * np.sin(alpha)  # CX along +x_B, forward
    return {
        "rows": rows,
        "panels": wing.n_panels,
        "sigma_deg": sigma_deg,
        "separation": separation,
        "options": dict(options),
        "CN": cn,
        "CN_std": float(c["CN"].std()),
        "Cm": cm,
        "x_cp": 0.5 - cm / cn,
        "CL_alpha": float(cl / alpha),
        "wall_time_s": time.perf_counter() - t0,
    }


def momentum_point(
    rows: int, sigma_deg: float, travel: float = MOMENTUM_TRAVEL, window: float = MOMENTUM_WINDOW
) -> dict:
    """CN and CX of one steady separated run from the wing's loads and from -rho dI/dt (the
    vortex impulse of all bound and free rings; Saffman, *Vortex Dynamics*, 1992, sec. 3.2),
    means over the last ``window`` chords, with the whole wake free to roll up and kept: the
    theorem then holds to the extent that the discrete free elements are force-free."""
    wing = vlm.delta_wing(rows=rows)
    free = vlm.SolverOptions().replace(wake_length=travel + 1.0, rollup_length=travel + 1.0, precision="mixed")
    solver = vlm.UnsteadyVLM(wing, options=free)
    v_b = vlm.kinematics.body_velocity(1.0, np.radians(sigma_deg), 0.0)
    steps = int(round(travel / solver.dt_nominal))
    loads, impulse = [], []
    for _ in range(steps):
        c = solver.step(v_b, np.zeros(3)).coefficients
        loads.append((c["CN"], c["CX"]))
        impulse.append(solver.vortex_impulse())
    rate = np.gradient(np.array(impulse), solver.dt_nominal, axis=0) / (0.5 * wing.area)  # rho dI/dt / q S
    last = slice(steps - max(2, int(round(window / solver.dt_nominal))), steps - 1)
    loads = np.array(loads)[last].mean(axis=0)
    per_chord = max(1, int(round(1.0 / solver.dt_nominal)))
    chords = [rate[i : i + per_chord, 2].mean() for i in range(last.start, last.stop - per_chord + 1, per_chord)]
    return {
        "rows": rows,
        "sigma_deg": sigma_deg,
        "travel": travel,
        "window": window,
        "CN": float(loads[0]),
        "CX": float(loads[1]),
        "CN_impulse": float(rate[last, 2].mean()),
        "CX_impulse": float(-rate[last, 0].mean()),
        "CN_impulse_chord_range": float(np.ptp(chords)) if chords else 0.0,
    }


def _parser():
    p = argparse.ArgumentParser(prog="python -m scenarios.results", description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--out",
        type=Path,
        default=Path("docs/results.md"),
        help="the markdown file to write (default docs/results.md); results.json is written beside it",
    )
    p.add_argument(
        "--rows",
        type=int,
        nargs="+",
        default=[5, vlm.DEFAULT_ROWS, 2 * vlm.DEFAULT_ROWS],
        help=f"lattices, increasing chordwise rows (default 5 {vlm.DEFAULT_ROWS} {2 * vlm.DEFAULT_ROWS}: "
        "the paper's, the default and the twice-refined)",
    )
    p.add_argument(
        "--sigma-deg",
        type=float,
        nargs="+",
        default=[20.0, 25.0, 30.0],
        help="steady separated incidences, deg (default 20 25 30)",
    )
    p.add_argument(
        "--sensitivity-sigma-deg",
        type=float,
        nargs="*",
        default=[20.0, 30.0],
        help="incidences of the sensitivity runs on the default lattice, deg (default 20 30; none: skip)",
    )
    p.add_argument("--travel", type=float, default=12.0, help="chords of travel of each steady run (default 12)")
    p.add_argument(
        "--window",
        type=float,
        default=4.0,
        help="chords at the end of each run over which the loads are averaged (default 4)",
    )
    p.add_argument(
        "--rate-rows",
        type=int,
        nargs="*",
        default=[5, vlm.DEFAULT_ROWS, 16],
        help=f"lattices of the rate-term section, increasing rows (default 5 {vlm.DEFAULT_ROWS} 16; none: skip)",
    )
    p.add_argument(
        "--derivative-rows",
        type=int,
        nargs="*",
        default=list(DERIVATIVE_ROWS),
        help="lattices of the attached derivatives' convergence, increasing rows (default "
        f"{' '.join(map(str, DERIVATIVE_ROWS))}; none: skip the derivatives section)",
    )
    p.add_argument("--no-motion-study", action="store_true", help="skip the characteristic motions' parameter study")
    p.add_argument(
        "--cache-dir",
        type=Path,
        default=None,
        help="VLM run cache of the tables built here (default $HIALPHA_CACHE or ~/.cache/hialpha/runs)",
    )
    for name, _, file in SUMMARIES:
        p.add_argument(
            f"--{name}-summary",
            type=Path,
            default=None,
            help=f"{file} of a scenarios.{name} run to report (default: run scenarios.{name} here; "
            "'none' skips the section)",
        )
    p.add_argument(
        "--wing-rock-folder",
        type=Path,
        default=None,
        help="output folder of a 'scenarios.wing_rock --preset levin-katz' run to report (default: run it "
        "here; 'none' skips the section)",
    )
    p.add_argument("--workers", type=int, default=None, help="processes for the VLM runs (default: all cores)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    return p


def _check(args) -> None:
    if sorted(set(args.rows)) != list(args.rows) or args.rows[0] < 2:
        raise ValueError(f"--rows must be increasing lattices of at least 2 rows, got {args.rows}")
    if sorted(set(args.rate_rows)) != list(args.rate_rows) or (args.rate_rows and args.rate_rows[0] < 2):
        raise ValueError(f"--rate-rows must be increasing lattices of at least 2 rows, got {args.rate_rows}")
    if sorted(set(args.derivative_rows)) != list(args.derivative_rows) or (
        args.derivative_rows and args.derivative_rows[0] < 2
    ):
        raise ValueError(
            f"--derivative-rows must be increasing lattices of at least 2 rows, got {args.derivative_rows}"
        )
    if vlm.DEFAULT_ROWS not in args.rows:
        raise ValueError(f"--rows must include the default lattice, {vlm.DEFAULT_ROWS} rows, got {args.rows}")
    if not 0 < args.window < args.travel:
        raise ValueError(f"--window must lie in (0, --travel = {args.travel}) chords, got {args.window}")
    for s in (*args.sigma_deg, *args.sensitivity_sigma_deg):
        if not 0 < s < 60:
            raise ValueError(f"incidences must lie in (0, 60) deg, got {s}")
    for name, _, _ in SUMMARIES:
        path = getattr(args, f"{name}_summary")
        if path is not None and str(path) != "none" and not path.is_file():
            raise ValueError(f"--{name}-summary {path}: no such file")
    folder = args.wing_rock_folder
    if folder is not None and str(folder) != "none":
        missing = [w for w in wing_rock.PRESETS[WING_ROCK_PRESET] if not (folder / w / "wing_rock.json").is_file()]
        if missing:
            raise ValueError(f"--wing-rock-folder {folder}: no wing_rock.json for {', '.join(missing)}")


def run(args) -> dict:
    _check(args)
    jobs = [("attached", (rows, ATTACHED_ALPHA_DEG, False, args.travel, args.window, {})) for rows in args.rows]
    jobs += [("separated", (rows, s, True, args.travel, args.window, {})) for s in args.sigma_deg for rows in args.rows]
    jobs += [
        ("sensitivity", (vlm.DEFAULT_ROWS, s, True, args.travel, args.window, kw))
        for s in args.sensitivity_sigma_deg
        for _, kw in SENSITIVITY
    ]
    jobs += [
        ("sensitivity", (vlm.DEFAULT_ROWS, s, True, args.travel, args.window, {}))
        for s in args.sensitivity_sigma_deg
        if s not in args.sigma_deg
    ]
    t0 = time.perf_counter()
    with default_executor(args.workers) as pool:
        travel = min(args.travel, MOMENTUM_TRAVEL)
        futures = [
            pool.submit(momentum_point, rows, s, travel, min(args.window, MOMENTUM_WINDOW, travel / 2))
            for s in MOMENTUM_SIGMA_DEG
            for rows in reversed(args.rows)
        ]  # the longest runs first
        futures += [pool.submit(steady_point, *a) for _, a in jobs]
        points = gather(futures, not args.no_progress, "steady runs")
        rates = _rate_terms(args, pool)
        separated = _separated_tables(args, pool) if args.derivative_rows else None
        derivatives = _derivatives(args, pool, separated) if args.derivative_rows else None
        spins = _spins(separated) if args.derivative_rows else None
        motions = None if args.no_motion_study else _motion_parameters(args, pool)
    n_momentum = len(MOMENTUM_SIGMA_DEG) * len(args.rows)
    momentum = sorted(points[:n_momentum], key=lambda p: (p["sigma_deg"], p["rows"]))
    results = {
        "attached": [],
        "separated": [],
        "sensitivity": [],
        "momentum": momentum,
        "rate_terms": rates,
        "derivatives": derivatives,
        "spins": spins,
        "motion_parameters": motions,
    }
    for (kind, _), point in zip(jobs, points[n_momentum:]):
        results[kind].append(point)
    summary = {
        "code_version": code_version(),
        "command": _command(args),
        "wall_time_s": time.perf_counter() - t0,
        **results,
        "references": {
            "CL_alpha": CL_ALPHA_THEORY,
            "x_cp": XCP_THEORY,
            "Cl_p_slender": CL_P_SLENDER,
            "experiment_CN": {f"{a:g}": cl / np.cos(np.radians(a)) for a, cl in EXPERIMENT},
            "suction_analogy_CN": {f"{s:g}": float(suction_analogy_cn(np.radians(s))) for s in args.sigma_deg},
        },
        **{
            name: _scenario_summary(module, getattr(args, f"{name}_summary"), _shared(args))
            for name, module, _ in SUMMARIES
        },
        "wing_rock": _wing_rock_summaries(args.wing_rock_folder, _shared(args)),
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    from .results_markdown import markdown

    args.out.write_text(markdown(summary))
    write_summary(args.out.with_name("results.json"), summary, default=float)
    return summary


#: The rate terms the rate-term section reports: (term, coefficient).
RATE_TERMS = (("psi_dot", "Cl"), ("sigma_dot", "Cm"), ("sigma_dot", "CN"), ("phi_dot", "Cl"))


def _rate_terms(args, pool) -> list:
    """The rate terms at psi = 0 of each incidence on each ``--rate-rows`` lattice."""
    out = []
    cache = args.cache_dir or default_cache_dir()
    for rows in args.rate_rows:
        tables = build_tables(
            vlm.delta_wing(rows=rows),
            np.radians(args.sigma_deg),
            np.radians([0.0]),
            pool,
            cache_dir=cache,
            progress=not args.no_progress,
        )
        for i, sigma_deg in enumerate(args.sigma_deg):
            out.append(
                {
                    "rows": rows,
                    "sigma_deg": sigma_deg,
                    **{f"{k}_{t}": float(getattr(tables, t)[k][i, 0]) for t, k in RATE_TERMS},
                }
            )
    return out


def _derivatives(args, pool, tables) -> dict:
    """The attached lift slope and roll damping at alpha = 0 on each ``--derivative-rows``
    lattice, and the derivatives of the default wing in separated flow
    (``DERIVATIVE_SEPARATED``) from the VLM runs and from its Eq. (1) ``tables``."""
    import flightsim as fs

    attached = []
    for rows in args.derivative_rows:
        wing = vlm.delta_wing(rows=rows)
        d = fs.derivatives_from_vlm(wing, 0.0, separation=False, executor=pool)
        attached.append(
            {
                "rows": rows,
                "panels": wing.n_panels,
                "CL_alpha": d.derivative("CL", "alpha"),
                "Cl_p": d.derivative("Cl", "p"),
            }
        )
    sep = DERIVATIVE_SEPARATED
    wing, sigma = vlm.delta_wing(rows=sep["rows"]), np.radians(sep["sigma_deg"])
    routes = {}
    for name, d in (
        ("VLM", fs.derivatives_from_vlm(wing, sigma, executor=pool)),
        ("tables", fs.derivatives_from_model(tables, sigma)),
    ):
        c = d.coefficients()
        routes[name] = {
            **{k: c[k] for k in ("CL", "CD", "Cm")},
            **{f"{k}_{v}": d.derivative(k, v) for k, v in DERIVATIVE_COLUMNS},
            "x_np": d.neutral_point,
        }
    steps = []
    for rows, separation, sigma_deg in DERIVATIVE_STEP_CASES:
        for angle_step_deg, rate_step in DERIVATIVE_STEPS:
            d = fs.derivatives_from_vlm(
                vlm.delta_wing(rows=rows),
                np.radians(sigma_deg),
                separation=separation,
                angle_step=np.radians(angle_step_deg),
                rate_step=rate_step,
                executor=pool,
            )
            steps.append(
                {
                    "rows": rows,
                    "separation": separation,
                    "sigma_deg": sigma_deg,
                    "angle_step_deg": angle_step_deg,
                    "rate_step": rate_step,
                    **{f"{k}_{v}": d.derivative(k, v) for k, v in DERIVATIVE_STEP_COLUMNS},
                }
            )
    neutral = [
        {"sigma_deg": s, "x_np": fs.derivatives_from_model(tables, np.radians(s)).neutral_point}
        for s in NEUTRAL_POINT_SIGMA_DEG
        if sep["table_sigma_deg"][0] < s < sep["table_sigma_deg"][-1]
    ]
    return {"attached": attached, **sep, "separated": routes, "steps": steps, "neutral_points": neutral}


def _motion_parameters(args, pool) -> list:
    """The rate terms of ``MOTION_TERMS`` at ``MOTION_POINT_DEG`` with the default characteristic
    motions and with each of ``MOTION_VARIANTS`` on each of ``MOTION_LATTICES`` (the runs a
    variant leaves unchanged come from the run cache)."""
    sigma, psi = (np.radians([v]) for v in MOTION_POINT_DEG)
    out = []
    for separation, rows in MOTION_LATTICES:
        for label, kw, options in (("default", {}, {}), *MOTION_VARIANTS):
            tables = build_tables(
                vlm.delta_wing(rows=rows),
                sigma,
                psi,
                pool,
                motions=CharacteristicMotions(**kw),
                options=vlm.SolverOptions().replace(**options),
                separation=separation,
                cache_dir=args.cache_dir or default_cache_dir(),
                progress=not args.no_progress,
            )
            out.append(
                {
                    "separation": separation,
                    "rows": rows,
                    "variant": label,
                    **{f"{k}_{t}": float(getattr(tables, t)[k][0, 0]) for t, k in MOTION_TERMS},
                }
            )
    return out


def _separated_tables(args, pool):
    """The separated tables of ``DERIVATIVE_SEPARATED`` (the flight command line's grid),
    through the run cache."""
    sep = DERIVATIVE_SEPARATED
    return build_tables(
        vlm.delta_wing(rows=sep["rows"]),
        np.radians(sep["table_sigma_deg"]),
        np.radians(sep["table_psi_deg"]),
        pool,
        cache_dir=args.cache_dir or default_cache_dir(),
        progress=not args.no_progress,
    )


def _spins(tables) -> dict:
    """The default aircraft on the separated ``tables`` at each ``SPIN_SIGMA_DEG``: its steady spin
    to the right with the ailerons neutral (``flightsim.trim_spin``), and its steady turn at
    ``TURN_RATE`` with the ailerons solved, each with its modes in axes turning with it."""
    import flightsim as fs
    from flightsim.records import is_flight_mode, mode_record, trim_variables_record

    aircraft = fs.default_aircraft()
    system = fs.FlightSystem(fs.FreeFlight(aircraft), fs.TableAero(tables, aircraft))

    def record(trim) -> dict:
        rec = {
            "success": bool(trim.success),
            "message": trim.message,
            "residual": float(trim.residual),
            "variables": trim_variables_record(trim),
        }
        if trim.success:
            rec["modes"] = [mode_record(m) for m in fs.linearize(system, trim).modes if is_flight_mode(m)]
        return rec

    grid = DERIVATIVE_SEPARATED["table_sigma_deg"]
    points = [
        {
            "sigma_deg": s,
            "spin": record(fs.trim_spin(system, sigma=np.radians(s))),
            "turn": record(fs.trim_spin(system, sigma=np.radians(s), coning_rate=TURN_RATE)),
        }
        for s in SPIN_SIGMA_DEG
        if grid[0] < s < grid[-1]
    ]
    return {
        "aircraft": aircraft.name,
        "cg_x_over_c": aircraft.cg,
        "rows": DERIVATIVE_SEPARATED["rows"],
        "turn_rate_rad_s": TURN_RATE,
        "points": points,
    }


#: The options that change the results, which the document's command line shows when they
#: differ from their defaults (the output, the workers, the cache and the progress bars do not).
_REPRODUCED = (
    "rows",
    "sigma_deg",
    "sensitivity_sigma_deg",
    "travel",
    "window",
    "rate_rows",
    "derivative_rows",
    "no_motion_study",
    *(f"{name}_summary" for name, _, _ in SUMMARIES),
    "wing_rock_folder",
)


def _shown(value) -> str:
    if isinstance(value, list):
        return " ".join(map(_shown, value))
    return f"{value:g}" if isinstance(value, float) else str(value)


def _command(args) -> str:
    """The command line that reproduces ``args``: the options of ``_REPRODUCED`` off their defaults."""
    parser = _parser()
    changed = [d for d in _REPRODUCED if getattr(args, d) != parser.get_default(d)]
    return " ".join(
        [
            "python -m scenarios.results",
            *(
                f"--{d.replace('_', '-')}"
                + ("" if isinstance(getattr(args, d), bool) else f" {_shown(getattr(args, d))}".rstrip())
                for d in changed
            ),
        ]
    )


def _shared(args) -> list:
    """The options the scenarios run here share with this one: the run cache and progress bars."""
    return (["--cache-dir", str(args.cache_dir)] if args.cache_dir else []) + (
        ["--no-progress"] if args.no_progress else []
    )


def _scenario_summary(scenario, path, shared) -> dict | None:
    """The summary of a run of ``scenario`` (``scenarios.paper``, ``breakdown`` or ``stability``):
    the JSON file ``path``, None for 'none', or a run made here into a temporary folder with
    the ``shared`` options."""
    if path is not None:
        return None if str(path) == "none" else json.loads(path.read_text())
    with tempfile.TemporaryDirectory() as folder:
        return scenario.run(scenario._parser().parse_args(["--out", folder, *shared]))


def _wing_rock_summaries(folder, shared) -> dict | None:
    """{wing: wing_rock.json} of the preset's run: read from ``folder``, None for 'none', or
    run here into a temporary folder."""
    if folder is not None and str(folder) == "none":
        return None
    with tempfile.TemporaryDirectory() as tmp:
        if folder is None:
            folder = Path(tmp)
            argv = ["--preset", WING_ROCK_PRESET, "--out", str(folder), *shared]
            if wing_rock.main(argv) != 0:
                raise ValueError("the wing-rock preset failed (its message is above)")
        return {w: json.loads((folder / w / "wing_rock.json").read_text()) for w in wing_rock.PRESETS[WING_ROCK_PRESET]}


def _report(summary, args):
    print(f"{args.out} and {args.out.with_name('results.json')} written ({summary['wall_time_s']:.0f} s of VLM runs)")


def main(argv=None) -> int:
    """Command line entry point; returns the exit status (0, 2 bad input, 3 VLM divergence)."""
    args = _parser().parse_args(argv)
    problem = output_folder_problem(args.out.parent)
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    summary, code = run_or_exit_code(run, args)
    if code:
        return code
    _report(summary, args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
