"""Pictures of vortex-lattice runs: coefficient histories and the rolled-up wake.

Figures are drawn on matplotlib's Agg canvas directly (no pyplot, no screen, no change to
the global backend), so the functions work on headless machines and inside test runs.
matplotlib is imported only when a picture is drawn.

* :func:`plot_histories` - the six coefficients against chords travelled U t / c, and the
  motion angles sigma, psi, phi.
* :func:`plot_wake` - a 3-D view of the wing and its free vortex sheets at one step, like
  Fig. 3 of Katz & Schiff: leading-edge sheets and trailing-edge wake in different colours,
  z flipped so that "up" is up, equal scales on the three axes.
* :func:`plot_crossflow` - the leading-edge sheets cut by crossflow planes at a few chord
  stations: the spiral over the wing and its circulation-weighted core.
* :func:`plot_spanwise_loading` - the spanwise distribution of the normal force of one or
  more runs (separated against attached).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .geometry import LEADING, SIDE, TRAILING
from .motion import CombinedMotion, Coning, PitchOscillation, PrescribedMotion, RollOscillation, Steady

#: Colour and legend label of each separation-segment kind (lattice kinds; -1 = bridge link).
SHEET_STYLE = {
    LEADING: ("tab:blue", "leading-edge sheet"),
    TRAILING: ("tab:red", "trailing-edge wake"),
    SIDE: ("tab:green", "side-edge sheet"),
    -1: ("0.55", "leading/trailing link"),
}

_COEFFICIENT_LABELS = {
    "CX": "axial force C_X",
    "CY": "side force C_Y",
    "CN": "normal force C_N",
    "Cl": "rolling moment C_l",
    "Cm": "pitching moment C_m",
    "Cn": "yawing moment C_n",
}


def _deg(x) -> float:
    return float(np.degrees(x))


def describe_motion(motion, wing=None, speed: float = 1.0) -> str:
    """One-line description of a motion in degrees and dimensionless rates.

    With ``wing`` (and the flight ``speed``, m/s) rates are given as the paper's
    dimensionless numbers: coning rate phi_dot b / (2U), reduced frequency k = omega c / (2U);
    without it, in rad/s.
    """

    def rate(w):
        return f"phi_dot b/2U = {w * wing.span / (2.0 * speed):.4g}" if wing is not None else f"phi_dot = {w:.4g} rad/s"

    def freq(w, name="k"):
        return f"{name} = {w * wing.root_chord / (2.0 * speed):.4g}" if wing is not None else f"omega = {w:.4g} rad/s"

    if isinstance(motion, Steady):
        return f"steady, sigma = {_deg(motion.sigma):.4g} deg, psi = {_deg(motion.psi):.4g} deg"
    if isinstance(motion, Coning):
        return f"steady coning, sigma = {_deg(motion.sigma):.4g} deg, psi = {_deg(motion.psi):.4g} deg, " + rate(
            motion.rate
        )
    if isinstance(motion, PitchOscillation):
        return (
            f"pitch oscillation, sigma = {_deg(motion.sigma0):.4g} + {_deg(motion.amplitude):.4g} sin(omega t) deg, "
            f"psi = {_deg(motion.psi0):.4g} deg, " + freq(motion.omega)
        )
    if isinstance(motion, RollOscillation):
        return (
            f"roll oscillation, psi = {_deg(motion.psi0):.4g} + {_deg(motion.amplitude):.4g} sin(omega t) deg, "
            f"sigma = {_deg(motion.sigma0):.4g} deg, " + freq(motion.omega)
        )
    if isinstance(motion, CombinedMotion):
        return (
            f"combined motion, sigma = {_deg(motion.sigma0):.4g} + {_deg(motion.sigma1):.4g} sin(omega1 t) deg, "
            f"psi = {_deg(motion.psi0):.4g} + {_deg(motion.psi1):.4g} sin(omega2 t) deg, "
            + ", ".join([freq(motion.omega1, "k1"), freq(motion.omega2, "k2"), rate(motion.omega3)])
        )
    if isinstance(motion, PrescribedMotion):
        return "prescribed motion"
    return type(motion).__name__


def _new_figure(figsize):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig, path) -> Path:
    path = Path(path)
    fmt = None if path.suffix else "png"
    fig.savefig(path, dpi=120, format=fmt)
    return path


def plot_histories(result, path) -> Path:
    """Draw the six coefficient histories and the motion angles of a run; return ``path``.

    Parameters
    ----------
    result : vlm.VLMResult
    path : str or Path
        Output file; the format follows the extension (PNG when there is none).
    """
    fig = _new_figure((10.0, 10.0))
    grid = fig.add_gridspec(4, 2, height_ratios=[1, 1, 1, 1.1])
    travel = np.asarray(result.travel)
    axes = {}
    for i, (left, right) in enumerate((("CX", "Cl"), ("CY", "Cm"), ("CN", "Cn"))):
        for j, key in enumerate((left, right)):
            ax = fig.add_subplot(grid[i, j], sharex=axes.get("CX"))
            axes[key] = ax
            ax.plot(
                travel,
                result.coefficients[key],
                color="tab:blue" if j == 0 else "tab:purple",
                lw=1.4,
                marker="." if travel.size <= 60 else None,
            )
            ax.set_ylabel(f"{key} [-]")
            ax.set_title(_COEFFICIENT_LABELS[key], fontsize=9, loc="left")
            ax.grid(True, alpha=0.3)
            ax.ticklabel_format(axis="y", useOffset=False)
            peak = float(np.max(np.abs(result.coefficients[key]))) if travel.size else 0.0
            if peak < 1e-10:  # zero to round-off: do not blow the noise up to full scale
                ax.set_ylim(-0.05, 0.05)
                ax.text(
                    0.98,
                    0.9,
                    f"zero to round-off (|{key}| < 1e-10)",
                    transform=ax.transAxes,
                    ha="right",
                    va="top",
                    fontsize=8,
                    color="0.4",
                )
    ax = fig.add_subplot(grid[3, :], sharex=axes["CX"])
    ax.plot(travel, np.degrees(result.sigma), color="tab:orange", lw=1.6, label="sigma (resultant angle of attack)")
    ax.plot(travel, np.degrees(result.psi), color="tab:green", lw=1.6, label="psi (aerodynamic roll)")
    ax.set_ylabel("sigma, psi [deg]")
    ax.set_xlabel("travel U t / c [chords]")
    ax.grid(True, alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    phi = np.degrees(result.phi)
    if np.any(phi != 0.0):
        ax2 = ax.twinx()
        ax2.plot(travel, phi, color="tab:gray", lw=1.2, ls="--", label="phi (coning angle)")
        ax2.set_ylabel("phi [deg]")
        h2, l2 = ax2.get_legend_handles_labels()
        handles, labels = handles + h2, labels + l2
    ax.legend(handles, labels, fontsize=8, loc="best")
    for key in ("CN", "Cn"):
        axes[key].set_xlabel("travel U t / c [chords]")
    flow = "leading-edge separation" if result.separation else "attached flow"
    steady = {True: ", steady state reached", False: ", steady state NOT reached", None: ""}[result.steady]
    fig.suptitle(
        f"{describe_motion(result.motion, result.wing, result.speed)}\n{result.wing.name}, {flow}{steady}",
        fontsize=10,
    )
    return _save(fig, path)


def plot_wake(snapshot, wing, path, title: str | None = None, elevation: float = 28.0, azimuth: float = -125.0) -> Path:
    """Draw the wing and its free vortex sheets at one step in 3-D; return ``path``.

    Parameters
    ----------
    snapshot : vlm.WakeSnapshot
        Wake node rows in body axes (origin at the moment reference point, z down), m.
    wing : vlm.Wing
        The planform (its outline is in the apex frame); its ``moment_reference`` places the
        body-axis wake on it.
    path : str or Path
        Output file; the format follows the extension (PNG when there is none).
    title : str, optional
        First title line (for instance the motion); the travel is always added.
    elevation, azimuth : float
        Viewing angles, deg.

    The picture uses apex-frame coordinates in root chords: x forward from the apex,
    y to starboard, and -z, so that up is up.  Every separation segment's sheet is drawn as
    its rows (cross lines) and columns (streamwise lines), coloured by the edge that sheds it.
    """
    from matplotlib.lines import Line2D
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    c = wing.root_chord
    nodes = np.asarray(snapshot.nodes, dtype=float).copy()
    nodes[..., 0] -= wing.moment_reference * c  # body axes -> apex frame
    nodes /= c
    nodes[..., 2] *= -1.0  # z down -> up
    sep_a, sep_b, kinds = (np.asarray(v, dtype=int) for v in (snapshot.sep_a, snapshot.sep_b, snapshot.sep_kind))

    fig = _new_figure((10.0, 7.5))
    ax = fig.add_subplot(projection="3d")
    outline = np.column_stack([wing.outline / c, np.zeros(len(wing.outline))])
    ax.add_collection3d(Poly3DCollection([outline], facecolor="0.85", edgecolor="k", linewidth=1.5, alpha=0.6))

    handles = [Line2D([], [], color="k", lw=1.5, label="wing")]
    n_rows = nodes.shape[0] - 1
    order = [k for k in SHEET_STYLE if k in kinds] + sorted(set(kinds.tolist()) - set(SHEET_STYLE))
    for kind in order:
        colour, label = SHEET_STYLE.get(kind, ("tab:olive", f"kind {kind} sheet"))
        s = np.nonzero(kinds == kind)[0]
        if s.size == 0 or n_rows < 1:
            continue
        # Cross lines: each node row r >= 1 along the segment a -> b.
        cross = np.stack([nodes[1:, sep_a[s]], nodes[1:, sep_b[s]]], axis=-2).reshape(-1, 2, 3)
        # Streamwise lines: each node column of the segments, row r -> r + 1.
        cols = np.unique(np.concatenate([sep_a[s], sep_b[s]]))
        stream = np.stack([nodes[:-1, cols], nodes[1:, cols]], axis=-2).reshape(-1, 2, 3)
        lw = 0.6 if kind == -1 else 0.9
        ax.add_collection3d(Line3DCollection(np.concatenate([cross, stream]), colors=colour, linewidths=lw))
        handles.append(Line2D([], [], color=colour, lw=1.5, label=label))
    ax.scatter([-wing.moment_reference], [0.0], [0.0], color="k", marker="+", s=40)

    pts = np.concatenate([nodes.reshape(-1, 3), outline])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.05 * max(float(np.max(hi - lo)), 1e-6)
    lo, hi = lo - pad, hi + pad
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    # Equal scales: a box shaped like the data (a flat attached wake gets a thin box).
    ax.set_box_aspect(np.maximum(hi - lo, 0.15 * float(np.max(hi - lo))), zoom=1.1)
    ax.view_init(elev=elevation, azim=azimuth)
    ax.set_xlabel("x / c (forward, 0 at the nose) [-]")
    ax.set_ylabel("y / c (starboard) [-]")
    ax.set_zlabel("-z / c (up) [-]")
    ax.legend(handles=handles, loc="upper left", fontsize=8)
    head = title + "\n" if title else ""
    ax.set_title(
        f"{head}{wing.name}: wake after {snapshot.travel:.3g} chords (step {snapshot.step}, {n_rows} rows), body axes",
        fontsize=10,
    )
    return _save(fig, path)


def plot_crossflow(snapshot, wing, path, stations=(0.5, 0.8, 1.0), title: str | None = None) -> Path:
    """Draw the leading-edge sheets where they cross planes normal to the root chord; return
    ``path``.

    Parameters
    ----------
    snapshot : vlm.WakeSnapshot
        Wake node rows in body axes (origin at the moment reference point, z down), m.
    wing : vlm.Wing
        The planform; its ``moment_reference`` places the body-axis wake on it.
    path : str or Path
        Output file; the format follows the extension (PNG when there is none).
    stations : sequence of float
        The planes, x / c aft of the apex (one panel each).
    title : str, optional
        First title line; the travel is always added.

    Each panel shows, in units of the local semispan s (the planform's half-width at the
    station; the root semispan aft of the wing), y / s to starboard and -z / s up: the wing's
    section, each sheet's cut (:meth:`vlm.WakeSnapshot.crossflow`: from the edge inward in
    the order the sheet left the edge, so a rolled-up sheet shows as a spiral) and the
    circulation-weighted centroid of all free vorticity crossing the plane on each side.
    """
    c = wing.root_chord
    xs = np.asarray(stations, dtype=float).reshape(-1)
    if xs.size == 0 or not np.all(np.isfinite(xs)) or np.any(xs <= 0.0):
        raise ValueError(f"stations must be x / c > 0 aft of the apex, got {stations!r}")
    fig = _new_figure((4.2 * xs.size, 4.2))
    axes = fig.subplots(1, xs.size, squeeze=False)[0]
    y = np.linspace(-wing.span, wing.span, 4001)
    for ax, x in zip(axes, xs):
        inside = wing.contains(np.full(y.size, -x * c), y)
        semispan = float(np.max(np.abs(y[inside]))) if np.any(inside) else 0.5 * wing.span
        if np.any(inside):
            ax.plot([-1.0, 1.0], [0.0, 0.0], color="k", lw=2.5, label="wing")
        cut = snapshot.crossflow((wing.moment_reference - x) * c)
        for side in ("starboard", "port"):
            trace, (yc, zc, gamma) = cut[side]["trace"], cut[side]["core"]
            if trace.size:
                ax.plot(
                    trace[:, 0] / semispan,
                    -trace[:, 1] / semispan,
                    "o-",
                    color=SHEET_STYLE[LEADING][0],
                    ms=2.5,
                    lw=1.0,
                    label="leading-edge sheet" if side == "starboard" else None,
                )
            if np.isfinite(yc):
                ax.plot(
                    yc / semispan,
                    -zc / semispan,
                    "x",
                    color="tab:red",
                    ms=9,
                    mew=2,
                    label="circulation centroid" if side == "starboard" else None,
                )
                ax.annotate(
                    f"Gamma {abs(gamma):.3g}",
                    (yc / semispan, -zc / semispan),
                    textcoords="offset points",
                    xytext=(0, 8),
                    ha="center",
                    fontsize=7,
                )
        ax.set_aspect("equal")
        ax.set_xlim(-1.5, 1.5)
        ax.set_ylim(-0.5, 1.5)
        ax.grid(True, alpha=0.3)
        ax.set_xlabel("y / s (starboard) [-]")
        ax.set_title(f"x / c = {x:.3g} (s = {semispan / c:.3g} c)", fontsize=9)
    axes[0].set_ylabel("-z / s (up) [-]")
    axes[0].legend(loc="upper left", fontsize=7)
    head = title + "\n" if title else ""
    fig.suptitle(
        f"{head}{wing.name}: crossflow cuts after {snapshot.travel:.3g} chords (step {snapshot.step})", fontsize=10
    )
    return _save(fig, path)


def plot_spanwise_loading(results, path, title: str | None = None) -> Path:
    """Draw the spanwise loading c_n c / c_mean against eta = 2 y / b at the last step of each
    run (``VLMResult.spanwise``, one strip per chordwise row); return ``path``.

    ``results``: a mapping label -> :class:`vlm.VLMResult`.  Each run is drawn as steps (one
    value per strip) with its CN, the strips' mean, in the legend.
    """
    fig = _new_figure((7.0, 4.2))
    ax = fig.add_subplot()
    for label, result in results.items():
        if result.spanwise is None:
            raise ValueError(f"run {label!r} has no spanwise loading")
        eta, load = result.spanwise
        edges = np.concatenate(
            [
                [eta[0] - 0.5 * (eta[1] - eta[0]) if eta.size > 1 else -1.0],
                0.5 * (eta[1:] + eta[:-1]),
                [eta[-1] + 0.5 * (eta[-1] - eta[-2]) if eta.size > 1 else 1.0],
            ]
        )
        ax.stairs(load, edges, lw=1.8, label=f"{label} (CN {result.final()['CN']:.3f})")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlim(-1.0, 1.0)
    ax.set_xlabel("eta = 2 y / b (starboard) [-]")
    ax.set_ylabel("c_n c / c_mean [-]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(
        (title + "\n" if title else "") + "spanwise loading at the last step (mean over the span = CN)", fontsize=10
    )
    return _save(fig, path)
