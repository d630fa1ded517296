"""The extraction of the Eq. (1) terms from the runs of the characteristic motions.

The pure maths (:func:`fourier_integrals`, :func:`oscillation_terms`, the paper's Eqs. 4-6 and
8; :func:`coning_fit`, the slope at zero coning rate; :func:`grid_derivative`) and the
assembly of the terms and their diagnostics from the run histories (:func:`extract_terms`,
:func:`summarize_diagnostics`).  The runs and their plan are in :mod:`aero.characteristic`.
Conventions as there: the rate terms are per unit dimensionless rate, rate b / 2U.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vlm import COEFFICIENTS

from .characteristic import KINDS, OscillationPlan, RunRecord
from .tables import PARITY, TERMS


# ---------------------------------------------------------------------------- the maths
@dataclass(frozen=True)
class FourierIntegrals:
    """The Fourier integrals of a signal over one period, as in Eqs. (4)-(6) and (8).

    With theta = omega t: ``mean`` = (1/2pi) int C dtheta, ``sine`` = (1/pi) int C sin(theta)
    dtheta, ``cosine`` = (1/pi) int C cos(theta) dtheta, so that C ~ mean + sine sin(theta) +
    cosine cos(theta).
    """

    mean: float
    sine: float
    cosine: float


def fourier_integrals(values, phase) -> FourierIntegrals:
    """Fourier integrals of a uniformly sampled signal over exactly one period.

    Parameters
    ----------
    values : array_like, shape (N,)
        Samples C(t_j) of any signal.
    phase : array_like, shape (N,)
        theta_j = omega t_j of each sample, rad: uniform, spanning exactly one period
        (theta_{N-1} - theta_0 + dtheta = 2 pi), so the sample times are t_0 + j T / N.

    Returns
    -------
    FourierIntegrals

    Notes
    -----
    Exact-sample quadrature: on N equally spaced samples of one period the rectangle rule (the
    periodic trapezoid rule) integrates every trigonometric polynomial of degree <= N - 2
    exactly, so a signal m + a sin(theta) + b cos(theta) + higher harmonics up to N - 2 gives
    back m, a, b to roundoff, whatever the phase of the first sample.  A window that is not a
    whole period would bias all three; it is refused.
    """
    v = np.asarray(values, dtype=float)
    th = np.asarray(phase, dtype=float)
    if v.ndim != 1 or th.shape != v.shape or v.size < 3:
        raise ValueError(
            f"values and phase must be 1-D arrays of the same length >= 3, got shapes {v.shape} and {th.shape}"
        )
    if not (np.all(np.isfinite(v)) and np.all(np.isfinite(th))):
        raise ValueError("values and phase must be finite")
    n = v.size
    step = 2.0 * np.pi / n
    spacing = np.diff(th)
    if np.max(np.abs(spacing - step)) > 1e-9 * max(1.0, float(np.max(np.abs(th)))):
        raise ValueError(
            f"phase must be uniform and span exactly one period: {n} samples need a spacing of 2 pi / {n} = "
            f"{step:.6g} rad, got spacings {spacing.min():.6g} .. {spacing.max():.6g} rad "
            "(choose a period of a whole number of samples)"
        )
    return FourierIntegrals(
        float(np.mean(v)), float(2.0 * np.mean(v * np.sin(th))), float(2.0 * np.mean(v * np.cos(th)))
    )


@dataclass(frozen=True)
class OscillationTerms:
    """Eqs. (4)-(6) / (8) for one coefficient over one cycle.

    Attributes
    ----------
    mean : float
        Eq. (4): the mean, which estimates C_k(inf; sigma0, psi0).
    slope : float
        Eq. (5): the in-phase part per unit amplitude, which estimates dC_k/dsigma (pitch) or
        dC_k/dpsi (roll), per rad.
    rate : float
        Eq. (6) / (8): the out-of-phase part per unit dimensionless rate amplitude, C_k,sigmadot
        or C_k,psidot.
    """

    mean: float
    slope: float
    rate: float


def oscillation_terms(f: FourierIntegrals, amplitude: float, reduced_frequency: float) -> OscillationTerms:
    """Eqs. (4)-(6), (8): mean, slope = sine / amplitude, rate = cosine / (amplitude k), from
    the Fourier integrals ``f`` of an oscillation of ``amplitude`` (rad) at
    ``reduced_frequency`` k = omega b / 2U.

    The dimensionless rate of x = x0 + a sin(omega t) is x_dot b/2U = a k cos(omega t) with
    k = omega b / 2U, hence the division by a k (Eq. 6: 2U / (pi b omega sigma1) int C cos).
    """
    return OscillationTerms(f.mean, f.sine / amplitude, f.cosine / (amplitude * reduced_frequency))


def cycle_terms(record: RunRecord, plan: OscillationPlan, coefficient: str) -> list:
    """:class:`OscillationTerms` of each analysed cycle of an oscillation run, oldest first."""
    n, need = plan.steps_per_cycle, plan.total_steps
    if record.time.size != need:
        raise ValueError(f"{plan.axis} oscillation record has {record.time.size} samples, its plan {need}")
    values = record.coefficients[coefficient]
    out = []
    for c in range(plan.cycles):
        window = slice(plan.transient_steps + c * n, plan.transient_steps + (c + 1) * n)
        f = fourier_integrals(values[window], plan.omega * record.time[window])
        out.append(oscillation_terms(f, plan.amplitude, plan.reduced_frequency))
    return out


@dataclass(frozen=True)
class ConingFit:
    """Least-squares line C = intercept + slope x through (0, steady) and the coning runs.

    Attributes
    ----------
    slope : float
        dC/d(phi_dot b/2U), the coning term.
    intercept : float
    r_squared : float
        Coefficient of determination (1 for an exact line; NaN with only two points, which
        always lie on a line; 1 when the values do not vary at all).
    residual : float
        Root-mean-square deviation from the line (NaN with only two points).
    """

    slope: float
    intercept: float
    r_squared: float
    residual: float


def coning_fit(rates, values, steady: float) -> ConingFit:
    """Slope at zero coning rate from the steady value and coning runs at ``rates``.

    Parameters
    ----------
    rates : array_like, shape (m,)
        Dimensionless coning rates phi_dot b / 2U of the runs, distinct and non-zero.
    values : array_like, shape (m,)
        The coefficient of each coning run.
    steady : float
        The coefficient of the steady run (rate 0).

    With one rate this is the one-sided difference (values - steady) / rate.
    """
    x = np.concatenate([[0.0], np.asarray(rates, dtype=float).reshape(-1)])
    y = np.concatenate([[float(steady)], np.asarray(values, dtype=float).reshape(-1)])
    if x.size != y.size or x.size < 2:
        raise ValueError(
            f"coning_fit needs as many values as rates (>= 1), got {x.size - 1} rates and {y.size - 1} values"
        )
    if np.unique(x).size != x.size:
        raise ValueError(f"coning rates must be distinct and non-zero, got {x[1:].tolist()}")
    xm, ym = x.mean(), y.mean()
    dx, dy = x - xm, y - ym
    slope = float(np.sum(dx * dy) / np.sum(dx * dx))
    intercept = float(ym - slope * xm)
    if x.size == 2:
        return ConingFit(slope, intercept, math.nan, math.nan)
    res = y - (intercept + slope * x)
    ss_res, ss_tot = float(np.sum(res * res)), float(np.sum(dy * dy))
    r2 = 1.0 if ss_tot == 0.0 else 1.0 - ss_res / ss_tot
    return ConingFit(slope, intercept, r2, math.sqrt(ss_res / x.size))


def grid_derivative(values, grid, axis: int, parity: int | None = None):
    """Finite-difference derivative of tabulated values along one grid axis.

    Parameters
    ----------
    values : ndarray, shape (n_sigma, n_psi)
    grid : ndarray
        The coordinates along ``axis``, strictly increasing, rad.
    axis : int
        0 (sigma) or 1 (psi).
    parity : +1, -1 or None
        Along psi, the term's parity (``aero.PARITY``): a grid on psi >= 0 is first completed to
        negative psi, so that psi = 0 gets a central difference.

    Returns
    -------
    ndarray, shape of ``values``, per rad: second-order central differences inside, first
    order at the ends (``numpy.gradient``); NaN where the axis has a single point.
    """
    a = np.asarray(values, dtype=float)
    g = np.asarray(grid, dtype=float)
    n = g.size
    if parity is not None and axis == 1 and g[0] >= 0.0:
        start = 1 if g[0] == 0.0 else 0
        g = np.concatenate([-g[::-1][: n - start], g])
        a = np.concatenate([parity * a[:, ::-1][:, : n - start], a], axis=1)
    if g.size < 2:
        return np.full(np.shape(values), np.nan)
    d = np.gradient(a, g, axis=axis)
    return d[:, -n:] if axis == 1 else d


# ---------------------------------------------------------------------------- assembly
@dataclass(frozen=True, eq=False)
class ExtractedTerms:
    """The four Eq. (1) terms and the per-point diagnostics of a build.

    Attributes
    ----------
    terms : dict
        term name ("static", "sigma_dot", "psi_dot", "phi_dot") -> coefficient -> ndarray,
        shape (n_sigma, n_psi); ready for ``aero.Tables``.
    diagnostics : dict of str -> ndarray, shape (n_sigma, n_psi)
        See :func:`extract_terms`.
    """

    terms: dict
    diagnostics: dict = field(default_factory=dict)


def _mirror_partners(psi) -> np.ndarray:
    """For each psi column the column of -psi, or -1 (psi = 0 is its own partner)."""
    psi = np.asarray(psi, dtype=float)
    out = np.full(psi.size, -1, dtype=int)
    for j, p in enumerate(psi):
        hit = np.nonzero(np.abs(psi + p) <= 1e-12)[0]
        if hit.size:
            out[j] = int(hit[0])
    return out


def extract_terms(sigma, psi, runs: list, records: list, enforce_parity: bool = True) -> ExtractedTerms:
    """Assemble the Eq. (1) terms and the diagnostics from the records of :func:`plan_runs`' runs.

    Parameters
    ----------
    sigma, psi : (n_sigma,), (n_psi,) float
        The grid, rad.
    runs : list of CharacteristicRun
    records : list of RunRecord
        One per run, same order.
    enforce_parity : bool
        At psi = 0 set the terms that mirror symmetry makes odd in psi (``aero.PARITY``) to
        zero, and where the grid holds both psi and -psi replace each value by its
        parity-symmetric part.  The raw deviation is always kept in the diagnostics.

    Returns
    -------
    ExtractedTerms
        Terms: static = the steady run's settled value (:meth:`RunRecord.settled`: its last
        sample, or the mean of its last chords when it did not settle); phi_dot =
        :func:`coning_fit` slope of the coning runs' settled values;
        sigma_dot, psi_dot = the ``rate`` of :func:`oscillation_terms` over the last cycle.
        Diagnostics (all of shape (n_sigma, n_psi)):

        - ``steady/met`` (bool), ``steady/travel`` (chords): the steady run's test and length;
        - ``coning/met`` (bool, every coning run met the test), ``coning/travel`` (chords, the
          longest); with several rates ``coning/r_squared/<k>`` and ``coning/residual/<k>``;
        - for ``m`` in pitch, roll and every coefficient ``k``: ``m/cycle_change/<k>``
          = |rate term of the last cycle - of the one before|, ``m/cycle_drift/<k>`` = the same
          for the mean; ``m/mean_error/<k>`` = oscillation mean (Eq. 4) - steady value;
          ``m/slope/<k>`` = in-phase slope (Eq. 5), per rad; ``m/slope_error/<k>`` = that
          slope - the finite-difference derivative of the static term along sigma (pitch)
          or psi (roll) (:func:`grid_derivative`; absent where the grid has one point);
        - ``parity/<term>/<k>``: where psi and -psi are both on the grid (psi = 0 included),
          (C(psi) - P C(-psi)) / 2 with P the parity: at psi = 0 simply the raw value of an odd
          term, which mirror symmetry makes zero; NaN at columns without a partner.  Only
          arrays that are not trivially zero are kept.
    """
    sigma = np.asarray(sigma, dtype=float)
    psi = np.asarray(psi, dtype=float)
    shape = (sigma.size, psi.size)
    if len(runs) != len(records):
        raise ValueError(f"extract_terms needs one record per run, got {len(runs)} runs and {len(records)} records")
    by_point = {}
    for run, rec in zip(runs, records):
        by_point.setdefault(tuple(run.index), []).append((run, rec))
    if set(by_point) != {(i, j) for i in range(shape[0]) for j in range(shape[1])}:
        raise ValueError("extract_terms needs runs at every grid point")

    terms = {t: {k: np.zeros(shape) for k in COEFFICIENTS} for t in TERMS}
    diag = {
        "steady/met": np.zeros(shape, dtype=bool),
        "steady/travel": np.zeros(shape),
        "coning/met": np.zeros(shape, dtype=bool),
        "coning/travel": np.zeros(shape),
    }
    n_rates = None
    osc = {
        m: {q: {k: np.zeros(shape) for k in COEFFICIENTS} for q in ("mean", "slope", "change", "drift")}
        for m in ("pitch", "roll")
    }
    coning_quality = {q: {k: np.zeros(shape) for k in COEFFICIENTS} for q in ("r_squared", "residual")}

    for (i, j), items in sorted(by_point.items()):
        kinds = {}
        for run, rec in items:
            kinds.setdefault(run.kind, []).append((run, rec))
        if set(kinds) != set(KINDS) or len(kinds["steady"]) != 1 or len(kinds["pitch"]) != 1 or len(kinds["roll"]) != 1:
            raise ValueError(
                f"grid point {(i, j)} needs one steady, pitch and roll run and >= 1 coning run, got "
                f"{ {k: len(v) for k, v in kinds.items()} }"
            )
        _, steady = kinds["steady"][0]
        coning = sorted(kinds["coning"], key=lambda rr: rr[0].rate)
        n_rates = len(coning) if n_rates is None else n_rates
        diag["steady/met"][i, j] = bool(steady.steady)
        diag["steady/travel"][i, j] = steady.travel[-1]
        diag["coning/met"][i, j] = all(bool(rec.steady) for _, rec in coning)
        diag["coning/travel"][i, j] = max(rec.travel[-1] for _, rec in coning)
        rates = [run.rate for run, _ in coning]
        for k in COEFFICIENTS:
            c0 = steady.settled(k)
            terms["static"][k][i, j] = c0
            fit = coning_fit(rates, [rec.settled(k) for _, rec in coning], c0)
            terms["phi_dot"][k][i, j] = fit.slope
            coning_quality["r_squared"][k][i, j] = fit.r_squared
            coning_quality["residual"][k][i, j] = fit.residual
            for m, term in (("pitch", "sigma_dot"), ("roll", "psi_dot")):
                run, rec = kinds[m][0]
                cyc = cycle_terms(rec, run.plan, k)
                last, prev = cyc[-1], cyc[-2]
                terms[term][k][i, j] = last.rate
                osc[m]["mean"][k][i, j] = last.mean
                osc[m]["slope"][k][i, j] = last.slope
                osc[m]["change"][k][i, j] = abs(last.rate - prev.rate)
                osc[m]["drift"][k][i, j] = abs(last.mean - prev.mean)

    if n_rates and n_rates > 1:
        for q in ("r_squared", "residual"):
            for k in COEFFICIENTS:
                diag[f"coning/{q}/{k}"] = coning_quality[q][k]
    for m, axis, grid in (("pitch", 0, sigma), ("roll", 1, psi)):
        for k in COEFFICIENTS:
            static = terms["static"][k]
            diag[f"{m}/cycle_change/{k}"] = osc[m]["change"][k]
            diag[f"{m}/cycle_drift/{k}"] = osc[m]["drift"][k]
            diag[f"{m}/mean_error/{k}"] = osc[m]["mean"][k] - static
            diag[f"{m}/slope/{k}"] = osc[m]["slope"][k]
            fd = grid_derivative(static, grid, axis, PARITY["static"][k] if axis == 1 else None)
            if np.any(np.isfinite(fd)):
                diag[f"{m}/slope_error/{k}"] = osc[m]["slope"][k] - fd

    partners = _mirror_partners(psi)
    if np.any(partners >= 0):
        for t in TERMS:
            for k in COEFFICIENTS:
                a, p = terms[t][k], PARITY[t][k]
                res = np.full(shape, np.nan)
                for j, jj in enumerate(partners):
                    if jj >= 0:
                        res[:, j] = 0.5 * (a[:, j] - p * a[:, jj])
                trivial = all(jj < 0 or (jj == j and p == 1) for j, jj in enumerate(partners))
                if not trivial:
                    diag[f"parity/{t}/{k}"] = res
                if enforce_parity:
                    cols = partners >= 0
                    a[:, cols] = a[:, cols] - np.nan_to_num(res[:, cols])
    return ExtractedTerms(terms, diag)


def summarize_diagnostics(diagnostics: dict) -> str:
    """A few lines of text on the worst diagnostics of a build (``Tables.diagnostics``)."""
    d = diagnostics
    lines = []
    for run in ("steady", "coning"):
        if f"{run}/met" in d:
            met = np.asarray(d[f"{run}/met"], dtype=bool)
            travel = np.asarray(d[f"{run}/travel"], dtype=float)
            lines.append(
                f"{run} runs: steady-state test met at {int(met.sum())} of {met.size} points; "
                f"travel {travel.min():.3g} .. {travel.max():.3g} chords"
            )
    for m in ("pitch", "roll"):
        parts = []
        for k in COEFFICIENTS:
            name = f"{m}/cycle_change/{k}"
            if name in d:
                parts.append(f"{k} {np.nanmax(np.abs(d[name])):.3g}")
        if parts:
            lines.append(f"{m}: largest cycle-to-cycle change of the rate term: " + ", ".join(parts))
        parts = [
            f"{k} {np.nanmax(np.abs(d[f'{m}/mean_error/{k}'])):.3g}" for k in COEFFICIENTS if f"{m}/mean_error/{k}" in d
        ]
        if parts:
            lines.append(f"{m}: largest |mean - steady|: " + ", ".join(parts))
        parts = [
            f"{k} {np.nanmax(np.abs(d[f'{m}/slope_error/{k}'])):.3g}"
            for k in COEFFICIENTS
            if f"{m}/slope_error/{k}" in d
        ]
        if parts:
            lines.append(f"{m}: largest |in-phase slope - finite-difference slope| (per rad): " + ", ".join(parts))
    parity = {n: np.nanmax(np.abs(a)) for n, a in d.items() if n.startswith("parity/") and np.any(np.isfinite(a))}
    if parity:
        worst = sorted(parity.items(), key=lambda kv: -kv[1])[:4]
        lines.append(
            "parity residuals (raw, before enforcement), largest: " + ", ".join(f"{n[7:]} {v:.3g}" for n, v in worst)
        )
    for name in sorted(n for n in d if n.startswith("coning/r_squared/")):
        lines.append(f"coning linearity {name[17:]}: R^2 min {np.nanmin(d[name]):.6g}")
    return "\n".join(lines)
