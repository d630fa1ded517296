"""Convergence of the separated VLM with the lattice: ``python -m scenarios.convergence``.

Steady runs of the AR 1 delta at several sigma on lattices of increasing resolution, the time
step and the vortex core refined with the lattice (the default: U dt one row chord, core half
of it), each run for ``--travel`` chords.  Every run reports the mean and
the standard deviation of its loads over the last ``--window`` chords, and the attached-flow
CN on the same lattice (the ratio of the two tends to 1 at small sigma, where the vortex lift
vanishes), and the centre of pressure (docs/method.md, "Convergence").  The summary gives extrapolations of the total with order
1/2 and 1 from the two finest lattices and, where three halve the row chord twice, with the
observed order; on the default path the core shrinks with the lattice, and the core sets the
separated loads, so these are not the scheme's core-free limit.  ``--core-radius`` holds the
vortex core fixed instead (at a fixed core the lattice converges quickly); ``--shed-core`` lets
it grow with the vorticity's age from that fraction (``vlm.NumericalScheme.shed_core``) and
``--bound-core`` sets the core with which the wing acts on the sheet (``bound_core``).  Each lattice also
runs ``--small-incidence-deg`` (0.5 deg) with and without separation: the excess over attached
flow divided by sin a there is the first-order part of the separated excess, which should
vanish (vortex lift is second order; docs/method.md, "At small incidence the excess is first
order in the incidence").
Written into ``--out``: ``convergence.json`` (mean CN, the first-order excess, Cm, centre of pressure and their spread, divergence if any, wall time
per run, the extrapolations, the references) and ``convergence.png`` (CN against 1 / rows, with
the references).  References:
experiment, Polhamus (NASA TN D-3767, 1966, Fig. 12; CL 0.708 at 20.1 deg and 0.916 at 25.1
deg, CN = CL / cos alpha); the suction analogy with Kp = 1.293 (lifting-surface theory for
AR 1) and Kv = 3.137.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

import vlm

from . import figures
from ._cli import scenario_main, write_summary
from ._reference import EXPERIMENT, suction_analogy_cn


def richardson(points) -> dict:
    """Extrapolations of CN to an infinitely fine lattice from runs ``points`` (dicts with
    ``rows`` and ``CN``, increasing rows).

    With f(h) = f0 + C h^p (h the row chord): from the two finest lattices with p = 1/2 and
    p = 1; where the three finest halve h twice, also the observed order p = log2((f1 - f2) /
    (f2 - f3)) and the extrapolation with it.  Empty with fewer than two lattices.  On the
    default path the core shrinks with the lattice, so no single power law holds there
    (docs/method.md, "Convergence"): these are readings, not the core-free limit.
    """
    pts = sorted(points, key=lambda p: p["rows"])
    if len(pts) < 2:
        return {}
    (n1, f1), (n2, f2) = (pts[-2]["rows"], pts[-2]["CN"]), (pts[-1]["rows"], pts[-1]["CN"])

    def extrapolate(p, n_coarse, f_coarse):
        q = (n2 / n_coarse) ** p  # ratio of the error terms
        return (q * f2 - f_coarse) / (q - 1.0)

    out = {"half_order_CN": extrapolate(0.5, n1, f1), "first_order_CN": extrapolate(1.0, n1, f1)}
    if len(pts) >= 3 and pts[-3]["rows"] * 2 == n1 and n1 * 2 == n2:
        f0 = pts[-3]["CN"]
        if (f0 - f1) * (f1 - f2) > 0:
            p = float(np.log2((f0 - f1) / (f1 - f2)))
            out.update(observed_order=p, observed_order_CN=extrapolate(p, n1, f1))
    return out


def _parser():
    p = argparse.ArgumentParser(prog="python -m scenarios.convergence", description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--out", type=Path, default=Path("convergence-output"), help="output folder (default ./convergence-output)"
    )
    p.add_argument(
        "--rows",
        type=int,
        nargs="+",
        default=[5, 10, 20],
        help="chordwise rows of each lattice, increasing (the step and the core refine with them)",
    )
    p.add_argument("--sigma-deg", type=float, nargs="+", default=[20.0, 25.0, 30.0], help="steady incidences, deg")
    p.add_argument("--travel", type=float, default=12.0, help="chords of travel of each run")
    p.add_argument("--window", type=float, default=4.0, help="chords at the end over which the loads are averaged")
    core = p.add_mutually_exclusive_group()
    core.add_argument(
        "--core",
        type=float,
        default=None,
        help="vortex core radius in units of U dt (default vlm.SolverOptions's), refined with the lattice",
    )
    core.add_argument(
        "--core-radius",
        type=float,
        default=None,
        help="a fixed vortex core radius in root chords on every lattice, with U dt = the smaller of "
        "one row chord and twice the radius (at a fixed core the loads are converged in the step)",
    )
    p.add_argument(
        "--shed-core",
        type=float,
        default=1.0,
        metavar="FRACTION",
        help="core of newly shed vorticity as a fraction of the core, in (0, 1]; it grows to the core over "
        "one chord (vlm.NumericalScheme.shed_core; default 1: one core)",
    )
    p.add_argument(
        "--bound-core",
        type=float,
        default=None,
        metavar="FRACTION",
        help="core with which the wing's bound segments act on free nodes, a fraction of the core in "
        "[0, 1] (vlm.NumericalScheme.bound_core; default 1/sqrt(3), the sheet-equivalent core; 0: the "
        "singular law; 1: the free core)",
    )
    p.add_argument(
        "--precision",
        choices=("double", "mixed"),
        default="double",
        help="arithmetic of the free vorticity's velocity sums (vlm.SolverOptions.precision; mixed: float32, "
        "about 2.5 times faster on refined lattices, loads to about 1e-5; default double)",
    )
    p.add_argument(
        "--small-incidence-deg",
        type=float,
        default=0.5,
        help="incidence of the runs that measure the excess first order in the incidence (0: skip)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    return p


def run(args) -> dict:
    args.out.mkdir(parents=True, exist_ok=True)
    if sorted(args.rows) != list(args.rows) or len(set(args.rows)) != len(args.rows):
        raise ValueError(f"--rows must be increasing, got {args.rows}")
    results = []
    cases = [(r, s) for s in args.sigma_deg for r in args.rows]
    bar = None
    if not args.no_progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(cases), desc="steady runs", unit="run")
    if not 0 < args.window < args.travel:
        raise ValueError(f"--window must lie in (0, --travel = {args.travel}) chords, got {args.window}")
    if args.core_radius is not None and not 0 < args.core_radius < 1:
        raise ValueError(f"--core-radius must lie in (0, 1) root chords, got {args.core_radius}")
    if not 0 < args.shed_core <= 1:
        raise ValueError(f"--shed-core must lie in (0, 1] (a fraction of the core), got {args.shed_core}")
    if args.bound_core is not None and not 0 <= args.bound_core <= 1:
        raise ValueError(f"--bound-core must lie in [0, 1] (a fraction of the core), got {args.bound_core}")
    if not 0 <= args.small_incidence_deg <= 5:
        raise ValueError(f"--small-incidence-deg must lie in [0, 5] deg (0: skip), got {args.small_incidence_deg}")
    first_order = {}
    for rows, sigma_deg in cases:
        t0 = time.perf_counter()
        entry = {"rows": rows, "sigma_deg": sigma_deg}
        wing, motion = vlm.delta_wing(rows=rows), vlm.Steady(np.radians(sigma_deg))
        options = _options(args, wing)
        core_radius = options.core * options.chords_per_step(wing)
        entry.update(
            time_step=options.chords_per_step(wing),
            core_radius=core_radius,
            precision=options.precision,
            shed_core_radius=options.scheme.shed_core * core_radius,
            bound_core_radius=options.scheme.bound_core * core_radius,
        )
        try:
            r = vlm.simulate(wing, motion, travel=args.travel, options=options)
            attached = vlm.simulate(wing, motion, separation=False, max_travel=args.travel, options=options).final()[
                "CN"
            ]
        except vlm.VLMDivergenceError as exc:
            entry.update(diverged=str(exc), wall_time_s=time.perf_counter() - t0)
            results.append(entry)
            continue
        last = r.travel >= r.travel[-1] - args.window
        cn, cm = r.coefficients["CN"][last], r.coefficients["Cm"][last]
        entry.update(
            CN=float(cn.mean()),
            CN_std=float(cn.std()),
            Cm=float(cm.mean()),
            Cm_std=float(cm.std()),
            x_cp=float(0.5 - cm.mean() / cn.mean()),
            CN_attached=float(attached),
            wall_time_s=time.perf_counter() - t0,
        )
        if args.small_incidence_deg > 0:
            if rows not in first_order:
                first_order[rows] = _first_order_excess(wing, args.small_incidence_deg, args.travel, options)
            entry["first_order_excess"] = first_order[rows]
        results.append(entry)
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    finest = _options(args, vlm.delta_wing(rows=args.rows[-1]))
    extrapolated = {
        sigma_deg: richardson([p for p in results if p["sigma_deg"] == sigma_deg and "CN" in p])
        for sigma_deg in args.sigma_deg
    }
    summary = {
        "runs": results,
        "extrapolation": {f"{k:g}": v for k, v in extrapolated.items() if v},
        "experiment_CN": {f"{a:g}": cl / np.cos(np.radians(a)) for a, cl in EXPERIMENT},
        "suction_analogy_CN": {f"{s:g}": float(suction_analogy_cn(np.radians(s))) for s in args.sigma_deg},
        "options_finest": dataclasses.asdict(finest),
        "core": "fixed radius" if args.core_radius is not None else "refined with the lattice",
    }
    _figure(args.out / "convergence.png", args, results, summary)
    write_summary(args.out / "convergence.json", summary)
    return summary


def _first_order_excess(wing, alpha_deg, travel, options) -> float:
    """(CN separated - CN attached) / sin a at a small incidence a: the part of the separated
    excess that is first order in the incidence (vortex lift is second order)."""
    motion = vlm.Steady(np.radians(alpha_deg))
    sep, att = (
        vlm.simulate(wing, motion, separation=s, max_travel=travel, options=options).final()["CN"]
        for s in (True, False)
    )
    return float((sep - att) / np.sin(np.radians(alpha_deg)))


def _options(args, wing) -> vlm.SolverOptions:
    """Solver settings of one lattice: the defaults, ``--core`` (in U dt), or a fixed ``--core-radius``;
    with ``--shed-core``, ``--bound-core`` and ``--precision``."""
    cores = {
        "shed_core": args.shed_core,
        "precision": args.precision,
        **({} if args.bound_core is None else {"bound_core": args.bound_core}),
    }
    if args.core_radius is not None:
        step = min(wing.row_chord / wing.root_chord, 2.0 * args.core_radius)
        return vlm.SolverOptions().replace(time_step=step, core=args.core_radius / step, **cores)
    core = {} if args.core is None else {"core": args.core}
    return vlm.SolverOptions().replace(**cores, **core)


#: Observed convergence orders an extrapolation is drawn for: outside this range the three
#: lattices are not in the asymptotic range (an order near 0 sends the extrapolation far off
#: the data), and the value stays in summary.json only.
PLAUSIBLE_ORDERS = (0.5, 4.0)


def plotted_extrapolations(ex: dict) -> dict:
    """The extrapolations of one incidence that the figure draws: the first-order one (it
    lies within one last difference of the finest lattice) and the observed-order one only
    when that order is in ``PLAUSIBLE_ORDERS``."""
    out = {k: ex[k] for k in ("first_order_CN",) if k in ex}
    p = ex.get("observed_order")
    if p is not None and PLAUSIBLE_ORDERS[0] <= p <= PLAUSIBLE_ORDERS[1]:
        out.update(observed_order=p, observed_order_CN=ex["observed_order_CN"])
    return out


def _figure(path, args, results, summary):
    fig, ax = figures.subplots(figsize=(6.0, 4.2))
    for i, sigma_deg in enumerate(args.sigma_deg):
        pts = [(1.0 / p["rows"], p["CN"], p["CN_std"]) for p in results if p["sigma_deg"] == sigma_deg and "CN" in p]
        if not pts:
            continue
        x, y, e = zip(*pts)
        line = ax.errorbar(x, y, yerr=e, fmt="o-", capsize=3, label=f"VLM, sigma = {sigma_deg:g} deg").lines[0]
        ax.plot(
            [0.0],
            [suction_analogy_cn(np.radians(sigma_deg))],
            "s",
            mfc="none",
            color=line.get_color(),
            label="suction analogy" if i == 0 else None,
        )
        ex = plotted_extrapolations(summary["extrapolation"].get(f"{sigma_deg:g}", {}))
        if "first_order_CN" in ex:
            ax.plot(
                [0.0],
                [ex["first_order_CN"]],
                "x",
                color=line.get_color(),
                label="extrapolated, order 1" if i == 0 else None,
            )
        if "observed_order_CN" in ex:
            ax.plot(
                [0.0],
                [ex["observed_order_CN"]],
                "+",
                ms=9,
                color=line.get_color(),
                label=f"extrapolated, observed order {ex['observed_order']:.2f}",
            )
    shown = [(a, cl) for a, cl in EXPERIMENT if any(abs(a - s) < 0.5 for s in args.sigma_deg)]
    for j, (a, cl) in enumerate(shown):
        ax.plot([0.0], [cl / np.cos(np.radians(a))], "k*", ms=9, label="experiment (Polhamus)" if j == 0 else None)
    core = f"core {args.core_radius:g} c" if args.core_radius is not None else "U dt = one row chord"
    if args.shed_core < 1:
        core += f", shed core {args.shed_core:g} of it"
    if args.bound_core is not None:
        core += f", bound-on-free core {args.bound_core:g} of it"
    ax.set_xlabel(f"row chord / c = 1 / rows  ({core})")
    ax.set_ylabel("steady CN")
    ax.set_xlim(left=-0.01)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title("AR 1 delta, leading-edge separation: convergence with the lattice", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def _report(summary, args):
    """Print what the run found (the command line's output)."""
    for p in summary["runs"]:
        if "diverged" in p:
            print(f"rows {p['rows']:3d} sigma {p['sigma_deg']:4.1f}: {p['diverged']}")
            continue
        print(
            f"rows {p['rows']:3d} sigma {p['sigma_deg']:4.1f}: CN {p['CN']:.3f} +- {p['CN_std']:.3f} "
            f"Cm {p['Cm']:+.3f}, "
            f"x_cp {p['x_cp']:.3f}, attached CN {p['CN_attached']:.3f} ({p['wall_time_s']:.1f} s)"
        )
        if "first_order_excess" in p:
            print(f"    small-incidence excess over attached flow {p['first_order_excess']:.3f} sin a (should vanish)")
    for k, v in summary["extrapolation"].items():
        line = (
            f"sigma {k} deg: CN extrapolated with order 1/2 {v['half_order_CN']:.3f}, order 1 {v['first_order_CN']:.3f}"
        )
        if "observed_order" in v:
            line += f"; observed order {v['observed_order']:.2f} -> {v['observed_order_CN']:.3f}"
        print(line)


def main(argv=None) -> int:
    """Command line entry point; returns the exit status (0, 2 bad input, 3 VLM divergence)."""
    return scenario_main(_parser, run, _report, argv)


if __name__ == "__main__":
    sys.exit(main())
