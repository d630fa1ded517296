"""Modes against sigma, free flight and the free-to-roll rig: ``python -m scenarios.stability``.

At each trim point sigma (``--sigma-deg``; default every 1 deg over the tables' sigma range)
the aircraft (``flightsim.default_aircraft()`` or ``--aircraft FILE.toml``) is

* **glide**: trimmed in steady wings-level gliding free flight (``flightsim.trim_glide`` at
  that sigma, the elevons ``delta_e`` trimmed), and
* **rig**: put on the free-to-roll rig at sting angle sigma (tunnel speed ``--speed``, sting
  roll ``--psi0-deg``), every roll equilibrium found (``flightsim.rig_equilibria``),

then linearised (``flightsim.linearize``).  Each rig equilibrium with a roll oscillation is
also released in the nonlinear simulation (``--onset-release-deg`` off the equilibrium, at
rest, for ``--onset-periods`` periods of the linear mode; compiled-free RK4 at a hundredth of
the period): the growth rate of its roll envelope (a log-linear fit of the peaks,
``scenarios.wing_rock.analyse_roll``) stands beside the linear one, Re lambda, and the sigma
where each changes sign is the onset of wing rock, linear and nonlinear (the two must
agree).  ``--psi0-deg`` only offsets the rig angle (psi = psi0 + phi_r on the
free-to-roll rig), so the equilibria and modes do not depend on it; the rig equilibria off
psi = 0 are all found at each sigma.  The tables are built with ``aero.build_tables``
(default separated flow, the default lattice, sigma 15..35 deg x psi 0, 5, 10 deg; the run cache of
``aero.default_cache_dir()`` unless ``--no-cache``) or read from ``--tables``.
A failed trim is reported with its message (in the JSON and on stdout) and skipped: it has
no modes.  The zero roots of position and heading and the quaternion-norm root are not
flight modes and are left out.

Written into ``--out``: ``stability.csv`` (one row per mode and trim point, header
``name [unit]``), ``stability.json`` (settings, each trim point with its equilibrium, message
and modes, the nonlinear check, the onset sigmas, the failures, wall times),
``stability_onset.png`` (linear and nonlinear growth rate of the rig's roll oscillation
against sigma), ``stability_eigenvalues.png`` (the eigenvalues' paths
in the complex plane, one colour per mode, markers coloured by sigma; glide and rig
panels) and ``stability_modes.png`` (damping ratio and natural frequency of each mode
against sigma).

Exit status 0 on success, 2 on bad input, 3 when a VLM run diverges.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path

import numpy as np

import aero
import flightsim as fs
from flightsim.arguments import build_tables_from_args, load_aircraft
from flightsim.records import finite_or_none, is_flight_mode, mode_record, trim_variables_record

from . import figures
from ._cli import scenario_main, write_summary
from ._roll import add_table_arguments, analyse_roll

#: Default table grid, deg: the trim range 15..35 deg (5 x 3 points).
TABLE_SIGMA_DEG = (15.0, 20.0, 25.0, 30.0, 35.0)
#: CSV columns, ``(key, header)``.
CSV_COLUMNS = (
    ("config", "config"),
    ("sigma_deg", "sigma [deg]"),
    ("equilibrium", "equilibrium"),
    ("phi_r_deg", "phi_r [deg]"),
    ("speed_m_s", "speed [m/s]"),
    ("gamma_deg", "gamma [deg]"),
    ("delta_e_deg", "delta_e [deg]"),
    ("name", "mode"),
    ("eigenvalue_real_1_s", "eigenvalue real [1/s]"),
    ("eigenvalue_imag_1_s", "eigenvalue imag [1/s]"),
    ("damping_ratio", "damping ratio [-]"),
    ("natural_frequency_rad_s", "natural frequency [rad/s]"),
    ("period_s", "period [s]"),
    ("time_to_half_s", "time to half [s]"),
    ("time_to_double_s", "time to double [s]"),
    ("nonlinear_growth_rate_1_s", "nonlinear growth rate [1/s]"),
    ("nonlinear_frequency_rad_s", "nonlinear frequency [rad/s]"),
)
CONFIGS = ("glide", "rig")
#: Nonlinear check of a rig oscillation: release off the equilibrium (deg) and run length
#: (periods of the linear mode).  0.5 deg keeps the cubic terms of Cl(psi) below ~1e-3 of the
#: linear ones on the paper's tables (Cl is odd in psi), so the envelope's growth is the
#: linear mode's where the model is smooth.
ONSET_RELEASE_DEG = 0.5
ONSET_PERIODS = 8.0
#: RK4 steps per period of the linear mode in the nonlinear check (phase error ~(2 pi / 100)^4).
ONSET_STEPS_PER_PERIOD = 100


def _parser():
    p = argparse.ArgumentParser(prog="python -m scenarios.stability", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=Path("stability-output"), help="output folder")
    p.add_argument(
        "--aircraft", type=Path, default=None, help="aircraft TOML file (default flightsim.default_aircraft())"
    )
    p.add_argument(
        "--cg",
        type=float,
        default=None,
        help="centre of mass, x / c aft of the apex (default: the aircraft's, 0.57 c for the default "
        "aircraft, ahead of the separated neutral point on the default lattice)",
    )
    p.add_argument(
        "--sigma-deg",
        type=float,
        nargs="+",
        default=None,
        help="trim points, deg (default every 1 deg over the tables' sigma range)",
    )
    p.add_argument("--speed", type=float, default=15.0, help="tunnel speed of the free-to-roll rig, m/s")
    p.add_argument("--psi0-deg", type=float, default=0.0, help="aerodynamic roll angle of the rig's sting, deg")
    p.add_argument("--rig-guesses", type=int, default=9, help="guesses of the rig's roll equilibria (rig_equilibria)")
    p.add_argument(
        "--onset-release-deg",
        type=float,
        default=ONSET_RELEASE_DEG,
        help="nonlinear check: release off each rig equilibrium, deg",
    )
    p.add_argument(
        "--onset-periods",
        type=float,
        default=ONSET_PERIODS,
        help="nonlinear check: run length, periods of the linear roll oscillation",
    )
    p.add_argument("--no-onset-check", action="store_true", help="skip the nonlinear check of the rig oscillations")
    p.add_argument("--tables", type=Path, default=None, help="tables file (aero.Tables.save) instead of building them")
    add_table_arguments(p)
    p.set_defaults(table_sigma_deg=list(TABLE_SIGMA_DEG))
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    return p


def _check_args(args) -> None:
    if not (math.isfinite(args.speed) and args.speed > 0):
        raise ValueError(f"--speed must be a positive number of m/s, got {args.speed!r}")
    if not math.isfinite(args.psi0_deg):
        raise ValueError(f"--psi0-deg must be finite, got {args.psi0_deg!r}")
    if args.rig_guesses < 1:
        raise ValueError(f"--rig-guesses must be >= 1, got {args.rig_guesses}")
    if not (math.isfinite(args.onset_release_deg) and 0 < args.onset_release_deg <= 5):
        raise ValueError(f"--onset-release-deg must be in (0, 5] deg, got {args.onset_release_deg!r}")
    if not (math.isfinite(args.onset_periods) and args.onset_periods >= 3):
        raise ValueError(f"--onset-periods must be >= 3 periods (an envelope needs peaks), got {args.onset_periods!r}")
    if args.sigma_deg is not None and not (args.sigma_deg and all(math.isfinite(s) for s in args.sigma_deg)):
        raise ValueError(f"--sigma-deg must be finite numbers, got {args.sigma_deg!r}")


def default_sigma_deg(tables) -> list:
    """Every 1 deg over the tables' sigma range (ends included)."""
    lo, hi = np.degrees(tables.sigma[0]), np.degrees(tables.sigma[-1])
    pts = np.arange(math.ceil(lo - 1e-9), math.floor(hi + 1e-9) + 1, 1.0)
    return [float(s) for s in pts] if pts.size else [float(lo), float(hi)]


def _point(config, sigma_deg, equilibrium, trim, lin) -> dict:
    variables = trim_variables_record(trim)
    rec = {
        "config": config,
        "sigma_deg": float(sigma_deg),
        "equilibrium": equilibrium,
        "success": bool(trim.success),
        "message": trim.message,
        "residual": float(trim.residual),
        "variables": variables,
        "psi_deg": math.degrees(float(trim.airdata[1])),
    }
    if lin is not None:
        rec["modes"] = [mode_record(m) for m in lin.modes if is_flight_mode(m)]
        rec["stable"] = bool(lin.stable)
    return rec


def nonlinear_growth_rate(system, trim, mode, *, release_deg=ONSET_RELEASE_DEG, periods=ONSET_PERIODS) -> dict:
    """Envelope growth rate of the nonlinear rig released off an equilibrium.

    The rig (a :class:`flightsim.FlightSystem` on a one-axis rig) starts at rest at the
    equilibrium angle plus ``release_deg`` and runs ``periods`` periods of the linear
    oscillation ``mode`` (:class:`flightsim.Mode`) with RK4 at
    :data:`ONSET_STEPS_PER_PERIOD` steps a period.  The envelope of the angle's deviation
    from the equilibrium is fitted log-linearly over all its peaks
    (:func:`scenarios.wing_rock.analyse_roll`): growth rate = ln(ratio per cycle) x frequency.

    Returns
    -------
    dict
        ``growth_rate_1_s`` (None without an envelope), ``frequency_rad_s``,
        ``classification``, ``event`` (a terminal event of the run, e.g. leaving the tables),
        ``release_deg``, ``duration_s``.
    """
    period = mode.period
    x0 = np.array(trim.state, dtype=float)
    x0[0] += math.radians(release_deg)
    options = fs.IntegrationOptions(method="rk4", dt=period / ONSET_STEPS_PER_PERIOD, compiled=False)
    run = fs.simulate(system, None, x0, duration=periods * period, options=options)
    # a heavily damped mode (zeta ~0.8 on the separated tables) leaves few peaks: count them
    # down to 1e-12 rad (round-off of the angle near the equilibrium is ~1e-16 rad)
    a = analyse_roll(run.time, run.states[:, 0] - trim.state[0], last_fraction=1.0, floor_rad=1e-12, event=run.event)
    ratio, freq = a["cycle_ratio"], a["frequency_hz"]
    return {
        "growth_rate_1_s": None if ratio is None else math.log(ratio) * freq,
        "frequency_rad_s": None if freq is None else 2 * math.pi * freq,
        "classification": a["classification"],
        "event": run.event,
        "release_deg": float(release_deg),
        "duration_s": float(run.time[-1]),
    }


def _check_oscillation(rec, system, trim, lin, onset):
    """Add the nonlinear check of the rig's oscillation (if any) to the point and its mode."""
    osc = [m for m in lin.modes if m.name.endswith("oscillation")]
    if onset is None or not osc:
        return
    check = nonlinear_growth_rate(system, trim, osc[0], release_deg=onset[0], periods=onset[1])
    rec["nonlinear"] = check
    for m in rec["modes"]:
        if m["name"] == osc[0].name:
            m["nonlinear_growth_rate_1_s"] = check["growth_rate_1_s"]
            m["nonlinear_frequency_rad_s"] = check["frequency_rad_s"]


def onset_sigma_deg(sigma_deg, growth) -> list:
    """The sigmas (deg) where ``growth`` changes sign, linearly interpolated between samples.

    ``sigma_deg`` increasing; None entries (no value there) break the sequence.
    """
    out = []
    for (s0, g0), (s1, g1) in zip(zip(sigma_deg, growth), zip(sigma_deg[1:], growth[1:])):
        if g0 is None or g1 is None:
            continue
        if g0 == 0.0:
            out.append(float(s0))
        elif g0 * g1 < 0:
            out.append(float(s0 + (s1 - s0) * g0 / (g0 - g1)))
    if growth and growth[-1] == 0.0:
        out.append(float(sigma_deg[-1]))
    return out


def wings_level_onset(points) -> dict:
    """Linear and nonlinear growth rates of the wings-level (psi = 0) rig oscillation against
    sigma, and the sigmas where each changes sign (:func:`onset_sigma_deg`)."""
    level = sorted(
        (p for p in points if p["config"] == "rig" and p["success"] and abs(p["psi_deg"]) < 1e-6),
        key=lambda p: p["sigma_deg"],
    )
    sig, lin, nonlin = [], [], []
    for p in level:
        osc = [m for m in p["modes"] if m["name"].endswith("oscillation")]
        if not osc:
            continue
        sig.append(p["sigma_deg"])
        lin.append(osc[0]["eigenvalue_real_1_s"])
        nonlin.append(osc[0].get("nonlinear_growth_rate_1_s"))
    return {
        "sigma_deg": sig,
        "linear_growth_rate_1_s": lin,
        "nonlinear_growth_rate_1_s": nonlin,
        "linear_onset_sigma_deg": onset_sigma_deg(sig, lin),
        "nonlinear_onset_sigma_deg": onset_sigma_deg(sig, nonlin),
    }


def trim_points(
    aircraft,
    tables,
    sigma_deg,
    *,
    speed=15.0,
    psi0_deg=0.0,
    rig_guesses=9,
    onset=(ONSET_RELEASE_DEG, ONSET_PERIODS),
    progress=False,
):
    """Trim and linearise both configurations at each sigma.

    ``onset``: (release, deg; periods) of the nonlinear check of each rig oscillation
    (:func:`nonlinear_growth_rate`), or None to skip it.

    Returns
    -------
    list of dict
        One per glide trim point and per rig equilibrium (or failed rig trim): ``config``
        (``"glide"``/``"rig"``), ``sigma_deg``, ``equilibrium`` (index at that sigma),
        ``success``, ``message``, ``residual``, ``variables`` (units in the keys), ``psi_deg``
        (at the moment reference) and, on success, ``modes`` (:func:`flightsim.records.mode_record`,
        flight modes only; the rig's oscillation with the nonlinear growth rate and
        frequency), ``stable`` and, for a rig oscillation, ``nonlinear``.
    """
    from tqdm import tqdm

    block = fs.TableAero(tables, aircraft)
    glide_system = fs.FlightSystem(fs.FreeFlight(aircraft), block)
    out = []
    for s in tqdm(sigma_deg, desc="trim", unit="sigma", disable=not progress):
        sigma = math.radians(s)
        g = fs.trim_glide(glide_system, sigma=sigma)
        out.append(_point("glide", s, 0, g, fs.linearize(glide_system, g) if g.success else None))
        rig = fs.FlightSystem(fs.free_to_roll(aircraft, sigma, speed, math.radians(psi0_deg)), block)
        eqs = fs.rig_equilibria(rig, rig_guesses) if box_ok(tables, s) else ()
        if not eqs:  # say why: the trim from phi_r = 0
            r = fs.trim_rig(rig, 0.0)
            eqs = (r,) if r.success else ()
            if not r.success:
                out.append(_point("rig", s, 0, r, None))
        for k, e in enumerate(eqs):
            lin = fs.linearize(rig, e)
            rec = _point("rig", s, k, e, lin)
            _check_oscillation(rec, rig, e, lin, onset)
            out.append(rec)
    return out


def box_ok(tables, sigma_deg) -> bool:
    """Whether sigma lies on the tables' sigma range."""
    return bool(np.degrees(tables.sigma[0]) - 1e-9 <= sigma_deg <= np.degrees(tables.sigma[-1]) + 1e-9)


def mode_rows(points) -> list:
    """Flat rows (keys of :data:`CSV_COLUMNS`) of the successful points' modes."""
    rows = []
    for p in points:
        if not p["success"]:
            continue
        v = p["variables"]
        base = {
            "config": p["config"],
            "sigma_deg": p["sigma_deg"],
            "equilibrium": p["equilibrium"],
            "phi_r_deg": v.get("phi_r_deg"),
            "speed_m_s": v.get("speed_m_s"),
            "gamma_deg": v.get("gamma_deg"),
            "delta_e_deg": v.get("delta_e_deg"),
        }
        for m in p["modes"]:
            rows.append({**base, **m})
    return rows


def write_csv(path, rows) -> None:
    """``rows`` as CSV with a ``name [unit]`` header; missing / infinite values empty."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([h for _, h in CSV_COLUMNS])
        for r in rows:
            w.writerow(
                [
                    "" if r.get(k) is None else (f"{r[k]:.10g}" if isinstance(r[k], float) else r[k])
                    for k, _ in CSV_COLUMNS
                ]
            )


def _family(name: str) -> str:
    """Colour group of a mode: a pair and its overdamped real roots share one."""
    return name.replace(" (real root)", "")


def _figures(out, rows, sigma_range):
    import matplotlib

    families = sorted({_family(r["name"]) for r in rows})
    colours = {f: matplotlib.colormaps["tab10"](i % 10) for i, f in enumerate(families)}
    norm = matplotlib.colors.Normalize(*sigma_range)
    cmap = matplotlib.colormaps["viridis"]

    fig, axes = figures.subplots(1, 2, figsize=(12.0, 5.0), squeeze=False)
    for ax, config in zip(axes[0], CONFIGS):
        sub = [r for r in rows if r["config"] == config]
        for f in families:
            fr = [r for r in sub if _family(r["name"]) == f]
            if not fr:
                continue
            # one path per branch: the k-th root of the family at each (sigma, equilibrium)
            branches = {}
            for r in fr:
                key = (r["sigma_deg"], r["equilibrium"])
                branches.setdefault(key, []).append(r)
            n_branch = max(len(b) for b in branches.values())
            for k in range(n_branch):
                pts = sorted((b[k] for b in branches.values() if len(b) > k), key=lambda r: r["sigma_deg"])
                re = np.array([r["eigenvalue_real_1_s"] for r in pts])
                im = np.array([r["eigenvalue_imag_1_s"] for r in pts])
                sg = np.array([r["sigma_deg"] for r in pts])
                for sign in (1, -1) if np.any(im > 0) else (1,):
                    ax.plot(re, sign * im, "-", color=colours[f], lw=1.2, label=f if (k == 0 and sign == 1) else None)
                    ax.scatter(
                        re,
                        sign * im,
                        c=sg,
                        cmap=cmap,
                        norm=norm,
                        s=18,
                        edgecolors=[colours[f]],
                        linewidths=0.8,
                        zorder=3,
                    )
        ax.axvline(0.0, color="0.6", lw=0.6)
        ax.axhline(0.0, color="0.8", lw=0.5)
        ax.set_xlabel("Re lambda, 1/s")
        ax.set_ylabel("Im lambda, rad/s")
        ax.set_title("steady glide (free flight)" if config == "glide" else "free-to-roll rig", fontsize=10)
        if sub:
            ax.legend(fontsize=7, loc="best")
        else:
            ax.text(0.5, 0.5, "no successful trim", ha="center", transform=ax.transAxes)
    fig.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap), ax=axes[0].tolist(), label="sigma, deg")
    fig.savefig(out / "stability_eigenvalues.png", dpi=120)

    fig, axes = figures.subplots(2, 2, figsize=(11.0, 7.0), sharex=True, squeeze=False)
    for j, config in enumerate(CONFIGS):
        sub = [r for r in rows if r["config"] == config]
        for i, (key, label) in enumerate(
            (("damping_ratio", "damping ratio zeta"), ("natural_frequency_rad_s", "natural frequency omega_n, rad/s"))
        ):
            ax = axes[i, j]
            names = sorted({r["name"] for r in sub})
            for name in names:
                pts = sorted((r for r in sub if r["name"] == name and r[key] is not None), key=lambda r: r["sigma_deg"])
                ax.plot(
                    [r["sigma_deg"] for r in pts],
                    [r[key] for r in pts],
                    "o" if "real root" in name else "o-",
                    ms=3,
                    lw=1.0,
                    color=colours[_family(name)],
                    label=name,
                    fillstyle="none" if "real" in name else "full",
                )
            ax.axhline(0.0, color="0.7", lw=0.5)
            ax.set_ylabel(label)
            if i == 0:
                ax.set_title("steady glide (free flight)" if config == "glide" else "free-to-roll rig", fontsize=10)
                if names:
                    ax.legend(fontsize=6)
            else:
                ax.set_xlabel("sigma, deg")
    fig.tight_layout()
    fig.savefig(out / "stability_modes.png", dpi=120)


def _onset_figure(path, level):
    """Growth rate of the wings-level rig oscillation against sigma, linear and nonlinear."""

    fig, ax = figures.subplots(figsize=(7.0, 4.2))
    sig = level["sigma_deg"]
    if sig:
        ax.plot(sig, level["linear_growth_rate_1_s"], "-", color="C0", label="linear: Re lambda")
        pts = [(s, g) for s, g in zip(sig, level["nonlinear_growth_rate_1_s"]) if g is not None]
        if pts:
            ax.plot(*zip(*pts), "o", ms=4, mfc="none", color="C3", label="nonlinear: envelope growth rate")
        for s in level["linear_onset_sigma_deg"]:
            ax.axvline(s, color="C0", lw=0.8, ls="--")
        for s in level["nonlinear_onset_sigma_deg"]:
            ax.axvline(s, color="C3", lw=0.8, ls=":")
        ax.legend(fontsize=8)
    else:
        ax.text(0.5, 0.5, "no wings-level rig oscillation", ha="center", transform=ax.transAxes)
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel("sigma, deg")
    ax.set_ylabel("growth rate of the roll amplitude, 1/s")
    ax.set_title("free-to-roll rig, wings level: > 0 is wing rock onset", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def run(args) -> dict:
    """Run the scenario (module docstring); returns the summary written to ``stability.json``."""
    _check_args(args)
    progress = not args.no_progress
    t0 = time.perf_counter()
    aircraft = load_aircraft(args.aircraft, args.aspect_ratio, args.cg)
    if args.tables is not None:
        if not Path(args.tables).is_file():
            raise ValueError(f"tables file {args.tables} does not exist")
        tables, wing = aero.Tables.load(args.tables), None
    else:
        wing, tables = build_tables_from_args(args, progress)
    t_build = time.perf_counter() - t0
    sigma_deg = default_sigma_deg(tables) if args.sigma_deg is None else [float(s) for s in args.sigma_deg]
    args.out.mkdir(parents=True, exist_ok=True)
    t1 = time.perf_counter()
    onset = None if args.no_onset_check else (args.onset_release_deg, args.onset_periods)
    points = trim_points(
        aircraft,
        tables,
        sigma_deg,
        speed=args.speed,
        psi0_deg=args.psi0_deg,
        rig_guesses=args.rig_guesses,
        onset=onset,
        progress=progress,
    )
    t_trim = time.perf_counter() - t1
    rows = mode_rows(points)
    write_csv(args.out / "stability.csv", rows)
    ok = [r["sigma_deg"] for r in rows] or sigma_deg  # colour scale over the points plotted
    _figures(args.out, rows, (min(ok), max(ok) if max(ok) > min(ok) else min(ok) + 1.0))
    level = wings_level_onset(points)
    _onset_figure(args.out / "stability_onset.png", level)
    failures = [
        {"config": p["config"], "sigma_deg": p["sigma_deg"], "message": p["message"]}
        for p in points
        if not p["success"]
    ]
    summary = {
        "settings": {
            "aircraft": aircraft.name,
            "aircraft_file": None if args.aircraft is None else str(args.aircraft),
            "cg_x_over_c": aircraft.cg,
            "sigma_deg": sigma_deg,
            "rig_speed_m_s": args.speed,
            "rig_psi0_deg": args.psi0_deg,
            "rig_guesses": args.rig_guesses,
            "onset_check": None
            if onset is None
            else {"release_deg": onset[0], "periods": onset[1], "steps_per_period": ONSET_STEPS_PER_PERIOD},
            "tables_file": None if args.tables is None else str(args.tables),
            "separation": tables.settings.get("separation", not args.attached) if args.tables else not args.attached,
            "wing": None if wing is None else wing.describe(),
            "table_grid_deg": {"sigma": np.degrees(tables.sigma).tolist(), "psi": np.degrees(tables.psi).tolist()},
        },
        "points": points,
        "wings_level_rig": level,
        "failures": failures,
        "n_modes": len(rows),
        "wall_time_s": {"tables": t_build, "trim_and_linearise": t_trim, "total": time.perf_counter() - t0},
        "files": [
            "stability.csv",
            "stability.json",
            "stability_eigenvalues.png",
            "stability_modes.png",
            "stability_onset.png",
        ],
        "not_flight_modes": "zero roots of position and heading, quaternion-norm root: left out",
    }
    write_summary(args.out / "stability.json", summary, default=finite_or_none, allow_nan=False)
    return summary


def _report(summary, args):
    """Print what the run found (the command line's output)."""
    w = summary["wall_time_s"]
    print(
        f"done in {w['total']:.1f} s (tables {w['tables']:.1f} s, trims {w['trim_and_linearise']:.1f} s); "
        f"{summary['n_modes']} modes in {args.out}/"
    )
    level = summary["wings_level_rig"]
    if level["sigma_deg"]:

        def fmt(v):
            return ", ".join(f"{s:.2f}" for s in v) or "none"

        print(
            f"  wings-level rig oscillation over sigma {level['sigma_deg'][0]:g}..{level['sigma_deg'][-1]:g} deg: "
            f"onset of growth at sigma (deg) linear {fmt(level['linear_onset_sigma_deg'])}, "
            f"nonlinear {fmt(level['nonlinear_onset_sigma_deg'])}"
        )
    for config in CONFIGS:
        failed = [f for f in summary["failures"] if f["config"] == config]
        if not failed:
            continue
        where = ", ".join(f"{f['sigma_deg']:g}" for f in failed)
        print(
            f"  {config}: no trim at {len(failed)} of {len(summary['settings']['sigma_deg'])} sigma "
            f"({where} deg); at {failed[0]['sigma_deg']:g} deg: {failed[0]['message']}"
        )


def main(argv=None) -> int:
    """Command line entry point; returns the exit status (0, 2 bad input, 3 VLM divergence)."""
    return scenario_main(_parser, run, _report, argv)


if __name__ == "__main__":
    sys.exit(main())
