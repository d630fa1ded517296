"""Figures in the manner of the paper's Figs. 5-14 (matplotlib, written to files).

Angles are shown in degrees, time as chords travelled U t / c, rates as b / 2U.
"""

from __future__ import annotations

import numpy as np

#: Coefficients the paper shows, in its order (its figures omit CX, CY, Cn, ~0 for a flat plate).
PAPER_COEFFICIENTS = ("Cm", "Cl", "CN")
TERM_LABELS = {
    "static": r"$C_k(\infty;\sigma,\psi)$",
    "sigma_dot": r"$C_{k\dot\sigma}$",
    "psi_dot": r"$C_{k\dot\psi}$",
    "phi_dot": r"$C_{k\dot\phi}(\infty;\sigma,\psi)$",
}


def subplots(*args, **kwargs):
    """``(figure, axes)`` like ``pyplot.subplots``, on a figure with its own Agg canvas: no
    pyplot, no change to the global backend (a notebook's or an application's stays as it
    is), nothing to close."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=kwargs.pop("figsize", None))
    FigureCanvasAgg(fig)
    return fig, fig.subplots(*args, **kwargs)


def fourier_figure(path, travel, values, reconstruction, title):
    """Fig. 5: one cycle of a pitch-oscillation response and its Fourier reconstruction."""
    fig, ax = subplots(figsize=(6.4, 3.6))
    ax.plot(travel, values, "k-", label="VLM")
    ax.plot(travel, reconstruction, "k:", label="mean + in-phase + out-of-phase")
    ax.set_xlabel("U t / c")
    ax.set_ylabel("CN")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def terms_figure(path, tables, coefficient):
    """Figs. 6-8: the four Eq. (1) terms of one coefficient against sigma, one line per psi."""
    fig, axes = subplots(2, 2, figsize=(8.0, 6.0), sharex=True)
    sigma_deg = np.degrees(tables.sigma)
    for ax, term in zip(axes.ravel(), ("static", "sigma_dot", "psi_dot", "phi_dot")):
        values = tables.term(term)[coefficient]
        for j, psi in enumerate(tables.psi):
            ax.plot(sigma_deg, values[:, j], "o-", ms=3, label=f"psi = {np.degrees(psi):.0f} deg")
        ax.set_title(f"{TERM_LABELS[term]}, k = {coefficient}", fontsize=9)
        ax.axhline(0.0, color="0.7", lw=0.5)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("sigma, deg")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"{coefficient}: terms of Eq. (1) from the characteristic motions", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def comparison_figure(path, comparison):
    """Figs. 9-14: model (dotted) against direct VLM (solid) histories of Cm, Cl, CN."""
    fig, axes = subplots(len(PAPER_COEFFICIENTS), 1, figsize=(6.4, 7.0), sharex=True)
    c = comparison
    for ax, k in zip(axes, PAPER_COEFFICIENTS):
        ax.plot(c.travel, c.direct[k], "k-", lw=1.2, label="direct VLM")
        ax.plot(c.travel, c.model[k], "k:", lw=1.5, label="model, Eq. (1)")
        ax.axvspan(c.travel[0], c.case.transient, color="0.9", lw=0)
        ax.set_ylabel(k)
        ax.grid(alpha=0.3)
        ax.text(
            0.99,
            0.04,
            f"RMS {c.rms[k]:.3g}, max {c.max_abs[k]:.3g}",
            transform=ax.transAxes,
            ha="right",
            va="bottom",
            fontsize=7,
            bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8},
        )
    axes[0].legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("U t / c (shaded: start-up transient, excluded from the errors)")
    fig.suptitle(f"{c.case.name}: {c.case.title}", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
