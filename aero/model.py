"""The Tobak–Schiff aerodynamic model of the paper's Eq. (1), numeric and symbolic from one definition.

For each coefficient k in CX, CY, CN, Cl, Cm, Cn (docs/conventions.md, section 5):

    C_k = C_k(inf; sigma, psi) + (sigma_dot b/2U) C_k,sigmadot(sigma, psi)
        + (psi_dot b/2U) C_k,psidot(sigma, psi) + (phi_dot b/2U) C_k,phidot(inf; sigma, psi)

with sigma the resultant angle of attack and psi the aerodynamic roll angle (rad), and the
three rates already dimensionless (rate b / 2U).  Forces are in body axes (CX forward, CY to
starboard, CN up, i.e. along -z_B); moments are about the moment reference point on the root
chord (Cl, Cn over q S b, Cm over q S c).

The model is built once, from casadi primitives, as one :class:`casadi.Function`
(:meth:`TobakSchiffModel.casadi_function`): one tensor-product B-spline interpolant carries
all 24 tables (4 terms x 6 coefficients) over the (sigma, psi) grid, completed to negative
psi through the mirror parities (:meth:`aero.Tables.mirrored`).  Trim and linearisation
differentiate that Function; :meth:`TobakSchiffModel.evaluate` calls the same Function with
numbers, through casadi's zero-copy ``Function.buffer`` (bound once to scratch arrays), so
there is no second implementation of the interpolation to keep in step.

Interpolation degree per axis (``interpolation="spline"``, the default): cubic with >= 4
points, quadratic with 3, linear with 2 (continuous first derivatives wherever the axis has
3 or more points); an axis of one point is constant.  ``interpolation="linear"`` is
(bi)linear on every axis.  Both interpolate the table values at the grid nodes.

Out-of-range policy (docs/model.md): :meth:`TobakSchiffModel.evaluate` raises ``ValueError``
outside the grid or beyond ``max_rate`` by default and clamps with one
:class:`OutOfRangeWarning` per call when built with ``out_of_range="clamp"``.  The casadi
Function cannot raise: it clamps sigma and psi to the grid (casadi's bspline alone returns 0
outside its grid, and ipopt evaluates slightly outside its bounds) and is linear in the rates
everywhere; :attr:`TobakSchiffModel.bounds` gives the valid box for ipopt.

Moving the moment reference (:func:`transfer_moments`, :func:`transfer_tables`) is exact for
the static term and a documented approximation for the rate terms (docs/conventions.md).
"""

from __future__ import annotations

import math
import threading
import warnings
from dataclasses import asdict, dataclass

import casadi as ca
import numpy as np

from vlm import _checks

from vlm import COEFFICIENTS

from .tables import TERMS, Tables

#: Names of the model's inputs, in call order: angles in rad, rates dimensionless (rate b/2U).
INPUTS = ("sigma", "psi", "sigma_dot", "psi_dot", "phi_dot")
OUT_OF_RANGE = ("raise", "clamp")
INTERPOLATIONS = ("spline", "linear")
#: Default bound on |rate b/2U|: twice the paper's largest rate (0.15).
DEFAULT_MAX_RATE = 0.3
#: Points per casadi map call in batched evaluation (measured: per-block overhead ~3 us).
_BLOCK = 64


class OutOfRangeWarning(UserWarning):
    """Issued by :meth:`TobakSchiffModel.evaluate` when ``out_of_range="clamp"`` clamps inputs."""


@dataclass(frozen=True)
class ModelOptions:
    """Settings of a :class:`TobakSchiffModel`.

    Attributes
    ----------
    out_of_range : {"raise", "clamp"}
        What :meth:`TobakSchiffModel.evaluate` does with sigma, psi outside the grid and rates
        beyond ``max_rate``: raise ``ValueError`` (default), or clamp to the valid box and
        warn once per call (:class:`OutOfRangeWarning`).
    interpolation : {"spline", "linear"}
        ``"spline"``: B-spline of degree min(n - 1, 3) on an axis of n points; ``"linear"``:
        (bi)linear.  An axis of one point is constant either way.
    max_rate : float or None
        Bound on |sigma_dot|, |psi_dot|, |phi_dot| (dimensionless, rate b / 2U); ``None``
        for no bound.  Default 0.3, twice the paper's largest rate: Eq. (1) is linear in the
        rates and the rate terms come from small-amplitude motions, so larger rates are an
        extrapolation.
    moment_reference : float or None
        Moment reference point, x / c aft of the apex on the root chord; ``None`` keeps the
        tables' own.  Another value transfers the tables (:func:`transfer_tables`).
    """

    out_of_range: str = "raise"
    interpolation: str = "spline"
    max_rate: float | None = DEFAULT_MAX_RATE
    moment_reference: float | None = None

    def __post_init__(self):
        if self.out_of_range not in OUT_OF_RANGE:
            raise ValueError(f"out_of_range must be one of {OUT_OF_RANGE}, got {self.out_of_range!r}")
        if self.interpolation not in INTERPOLATIONS:
            raise ValueError(f"interpolation must be one of {INTERPOLATIONS}, got {self.interpolation!r}")
        if self.max_rate is not None:
            if isinstance(self.max_rate, bool) or not isinstance(self.max_rate, (int, float)):
                raise TypeError(f"max_rate must be a positive number (rate b/2U) or None, got {self.max_rate!r}")
            if not (math.isfinite(self.max_rate) and self.max_rate > 0):
                raise ValueError(
                    f"max_rate must be a positive finite number (rate b/2U) or None, got {self.max_rate!r}"
                )
            object.__setattr__(self, "max_rate", float(self.max_rate))
        if self.moment_reference is not None:
            if isinstance(self.moment_reference, bool) or not isinstance(self.moment_reference, (int, float)):
                raise TypeError(
                    f"moment_reference must be a number (x/c aft of the apex) or None, got {self.moment_reference!r}"
                )
            if not math.isfinite(self.moment_reference):
                raise ValueError(
                    f"moment_reference must be finite (x/c aft of the apex), got {self.moment_reference!r}"
                )
            object.__setattr__(self, "moment_reference", float(self.moment_reference))


# ---------------------------------------------------------------------------- moment transfer
def transfer_moments(coefficients, from_reference, to_reference, *, span, root_chord):
    """Move the moment reference point along the root chord.

    With body axes x forward, z down and the forces unchanged, the moment about the new point
    B is M_B = M_A + (r_A - r_B) x F, where r_A - r_B = ((h_B - h_A) c, 0, 0).  In
    coefficients (Cm over q S c, Cl and Cn over q S b, CN = -F_z / q S, CY = F_y / q S):

        Cl_B = Cl_A
        Cm_B = Cm_A + (h_B - h_A) CN
        Cn_B = Cn_A + (h_B - h_A) (c / b) CY

    Exact for static loads.  Applied to the rate terms of Eq. (1) it is an approximation:
    they describe rotation about A, and rotation about B adds a plunge that Eq. (1) does not
    model (docs/conventions.md).

    Parameters
    ----------
    coefficients : mapping of str -> array_like or casadi expression
        The six coefficients (or one Eq. (1) term of them) about ``from_reference``; any
        shapes that broadcast.  Only arithmetic is applied, so casadi expressions work too.
    from_reference, to_reference : float
        Old and new moment reference, x / c aft of the apex on the root chord.
    span, root_chord : float
        b and c, m.

    Returns
    -------
    dict of str -> same type as the inputs
        The six coefficients about ``to_reference`` (forces and Cl unchanged).
    """
    missing = [k for k in COEFFICIENTS if k not in coefficients]
    if missing:
        raise ValueError(f"coefficients must hold {COEFFICIENTS}, missing {missing}")
    for name, v in (
        ("from_reference", from_reference),
        ("to_reference", to_reference),
        ("span", span),
        ("root_chord", root_chord),
    ):
        _checks.real(name, v)
    if span <= 0 or root_chord <= 0:
        raise ValueError(f"span and root_chord must be positive, got span = {span!r}, root_chord = {root_chord!r}")
    dh = float(to_reference) - float(from_reference)
    out = {k: coefficients[k] for k in COEFFICIENTS}
    out["Cm"] = coefficients["Cm"] + dh * coefficients["CN"]
    out["Cn"] = coefficients["Cn"] + (dh * float(root_chord) / float(span)) * coefficients["CY"]
    return out


def transfer_tables(tables: Tables, moment_reference: float) -> Tables:
    """The same tables about another moment reference point, ``moment_reference`` (x / c aft of
    the apex).

    Every term goes through :func:`transfer_moments`: exact for the static term, an
    approximation for the three rate terms (rotation about the new point adds a plunge that
    Eq. (1) does not model; docs/conventions.md).  The transfer is recorded in
    ``settings["moment_transfer"]`` as ``{"from": ..., "to": ...}`` (the first "from" is kept
    when tables are transferred again; the record is dropped when they come back).
    """
    if not isinstance(tables, Tables):
        raise TypeError(f"tables must be aero.Tables, got {type(tables).__name__}")
    ref = _checks.real("moment_reference", moment_reference, what=" (x/c aft of the apex)")
    if ref == tables.moment_reference:
        return tables
    terms = {
        t: transfer_moments(
            tables.term(t), tables.moment_reference, ref, span=tables.span, root_chord=tables.root_chord
        )
        for t in TERMS
    }
    settings = dict(tables.settings)
    origin = settings.pop("moment_transfer", {}).get("from", tables.moment_reference)
    if origin != ref:
        settings["moment_transfer"] = {
            "from": origin,
            "to": ref,
            "rate_terms": "transferred like static loads (approximation)",
        }
    return Tables(
        tables.sigma,
        tables.psi,
        **terms,
        wing=tables.wing,
        moment_reference=ref,
        settings=settings,
        diagnostics=tables.diagnostics,
        version=tables.version,
    )


# ---------------------------------------------------------------------------- casadi model
def _degrees(n_points: int, interpolation: str) -> int:
    """Interpolation degree on an axis of ``n_points`` points (0: constant along the axis)."""
    if interpolation == "linear":
        return min(n_points - 1, 1)
    return min(n_points - 1, 3)


def _build_function(tables: Tables, interpolation: str):
    """The Eq. (1) model as a casadi Function of scalar SX inputs (INPUTS -> COEFFICIENTS).

    The 24 tables share one interpolant with a 24-vector output, entry t * 6 + k for term t
    and coefficient k, so the basis functions are computed once per evaluation.
    """
    grids = (tables.sigma, tables.psi)
    x = [ca.SX.sym(n) for n in INPUTS]
    # values[i, j, t * 6 + k]: term t, coefficient k at (sigma_i, psi_j)
    values = np.stack([tables.term(t)[k] for t in TERMS for k in COEFFICIENTS], axis=-1)
    axes = [a for a in (0, 1) if grids[a].size > 1]
    if axes:
        coords = []
        for a in axes:
            lo, hi = float(grids[a][0]), float(grids[a][-1])
            coords.append(ca.fmin(ca.fmax(x[a], lo), hi))
        v = values if len(axes) == 2 else values.reshape(grids[axes[0]].size, values.shape[-1])
        # casadi's layout: output index fastest, then the axes in column-major order
        flat = np.moveaxis(v, -1, 0).ravel(order="F")
        g = [grids[a] for a in axes]
        if interpolation == "linear":
            interp = ca.interpolant("tables", "linear", g, flat)
        else:
            interp = ca.interpolant(
                "tables", "bspline", g, flat, {"degree": [_degrees(grids[a].size, "spline") for a in axes]}
            )
        terms = ca.reshape(interp(ca.vertcat(*coords)), len(COEFFICIENTS), len(TERMS))
    else:
        terms = ca.reshape(ca.DM(values.reshape(-1)), len(COEFFICIENTS), len(TERMS))
    c = terms[:, 0] + x[2] * terms[:, 1] + x[3] * terms[:, 2] + x[4] * terms[:, 3]
    # NaN in, NaN out: fmax(NaN, lo) is lo, so the clamp alone would turn a NaN angle into the
    # grid's edge.  (x != x folds to 0 symbolically; "neither <= 0 nor > 0" does not.)
    nan_in = ca.logic_not(ca.logic_or(x[0] <= 0, x[0] > 0))
    for v in x[1:]:
        nan_in = ca.logic_or(nan_in, ca.logic_not(ca.logic_or(v <= 0, v > 0)))
    out = [ca.if_else(nan_in, math.nan, c[i]) for i in range(len(COEFFICIENTS))]
    return ca.Function("tobak_schiff", x, out, list(INPUTS), list(COEFFICIENTS))


class _Buffer:
    """Scratch arrays bound once to a casadi Function (or its map) through Function.buffer."""

    def __init__(self, function, n: int):
        f = function if n == 1 else function.map(n)
        self.n = n
        self.x = np.zeros((len(INPUTS), n))
        self.y = np.zeros((len(COEFFICIENTS), n))
        self.buffer, self.trigger = f.buffer()
        for i in range(len(INPUTS)):
            self.buffer.set_arg(i, memoryview(self.x[i]))
        for k in range(len(COEFFICIENTS)):
            self.buffer.set_res(k, memoryview(self.y[k]))
        # An SX Function of arithmetic, fmin/fmax and an interpolant has no failure mode, so
        # the status (a ~1 us call) is checked once here, not on every evaluation.
        self.trigger()
        if self.buffer.ret() != 0:
            raise RuntimeError(f"casadi evaluation of the Eq. (1) model failed (status {self.buffer.ret()})")


def _restore(tables, options):
    return TobakSchiffModel(tables, **options)


class TobakSchiffModel:
    """The paper's Eq. (1): body-axis force and moment coefficients from tables.

    Parameters
    ----------
    tables : aero.Tables
        The four terms on a (sigma, psi) grid.  A grid on psi >= 0 is completed to
        -psi_max..psi_max through the mirror parities (:meth:`aero.Tables.mirrored`).
    out_of_range : {"raise", "clamp"}, optional
        Policy of :meth:`evaluate` outside :attr:`bounds` (:class:`ModelOptions`).
    moment_reference : float or None, optional
        Moment reference, x / c aft of the apex; ``None`` keeps the tables'.  The static
        term is transferred exactly, the rate terms approximately (:func:`transfer_tables`).
    interpolation : {"spline", "linear"}, optional
        See :class:`ModelOptions`.
    max_rate : float or None, optional
        Bound on the dimensionless rates (default 0.3); ``None`` for none.

    Notes
    -----
    Thread-safe: :meth:`evaluate` guards the instance's scratch buffers with a lock.
    Picklable: a pickle holds the tables and options, and the Function is rebuilt on load.
    """

    def __init__(
        self,
        tables: Tables,
        *,
        out_of_range: str = "raise",
        moment_reference: float | None = None,
        interpolation: str = "spline",
        max_rate: float | None = DEFAULT_MAX_RATE,
    ):
        if not isinstance(tables, Tables):
            raise TypeError(f"tables must be aero.Tables, got {type(tables).__name__}")
        self._options = ModelOptions(
            out_of_range=out_of_range, interpolation=interpolation, max_rate=max_rate, moment_reference=moment_reference
        )
        self._source = tables
        moved = tables if moment_reference is None else transfer_tables(tables, self._options.moment_reference)
        self._tables = moved.mirrored()
        self._function = _build_function(self._tables, interpolation)
        sigma, psi = self._tables.sigma, self._tables.psi
        rate = math.inf if max_rate is None else self._options.max_rate
        self._low = np.array([sigma[0], psi[0], -rate, -rate, -rate])
        self._high = np.array([sigma[-1], psi[-1], rate, rate, rate])
        self._lo = tuple(float(v) for v in self._low)
        self._hi = tuple(float(v) for v in self._high)
        # the fast path's bounds also refuse +-inf (comparisons are False for NaN)
        big = np.finfo(float).max
        self._fast_lo = tuple(max(v, -big) for v in self._lo)
        self._fast_hi = tuple(min(v, big) for v in self._hi)
        self._clamp = self._options.out_of_range == "clamp"
        self._lock = threading.Lock()
        self._one = _Buffer(self._function, 1)
        self._block = _Buffer(self._function, _BLOCK)

    # ------------------------------------------------------------------ description
    @property
    def options(self) -> ModelOptions:
        """The settings the model was built with."""
        return self._options

    @property
    def tables(self) -> Tables:
        """The tables the model evaluates: transferred to :attr:`moment_reference`, mirrored to psi < 0."""
        return self._tables

    @property
    def source_tables(self) -> Tables:
        """The tables as given to the constructor."""
        return self._source

    @property
    def moment_reference(self) -> float:
        """Moment reference point of the coefficients, x / c aft of the apex."""
        return self._tables.moment_reference

    @property
    def degrees(self) -> dict:
        """Interpolation degree per axis, ``{"sigma": d, "psi": d}`` (0: constant along it)."""
        interp = self._options.interpolation
        return {"sigma": _degrees(self._tables.sigma.size, interp), "psi": _degrees(self._tables.psi.size, interp)}

    @property
    def bounds(self) -> dict:
        """The valid box, ``{name: (low, high)}`` for each of :data:`INPUTS`.

        Angles in rad (the grid's range after mirroring), rates dimensionless
        (+-``max_rate``, or +-inf without a bound).  A one-point axis gives low == high.
        These are the ipopt bounds for trim with :meth:`casadi_function`.
        """
        return {n: (lo, hi) for n, lo, hi in zip(INPUTS, self._lo, self._hi)}

    def casadi_function(self) -> ca.Function:
        """Eq. (1) as a casadi Function: the definition :meth:`evaluate` runs.

        Inputs ``sigma``, ``psi`` (rad) and ``sigma_dot``, ``psi_dot``, ``phi_dot``
        (dimensionless, rate b / 2U), each a scalar; outputs ``CX``, ``CY``, ``CN``, ``Cl``,
        ``Cm``, ``Cn``, each a scalar.  Call it positionally or by name
        (``f(sigma=s, psi=p, sigma_dot=0, psi_dot=0, phi_dot=0)["CN"]``), with numbers, SX
        or MX; ``f.map(n)`` evaluates n points given as 1 x n rows.

        Outside the grid the Function clamps sigma and psi to :attr:`bounds` (constant
        extension, zero derivative) instead of raising; it stays linear in the rates for any
        value.  Keep trim unknowns inside :attr:`bounds`.
        """
        return self._function

    def __repr__(self):
        s, p = np.degrees(self._tables.sigma), np.degrees(self._tables.psi)
        return (
            f"TobakSchiffModel(sigma {s[0]:.4g}..{s[-1]:.4g} deg x {s.size}, psi {p[0]:.4g}..{p[-1]:.4g} deg "
            f"x {p.size}, degrees {self.degrees}, moment_reference {self.moment_reference:.4g}, "
            f"out_of_range={self._options.out_of_range!r}, max_rate={self._options.max_rate!r})"
        )

    def __reduce__(self):
        return _restore, (self._source, asdict(self._options))

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, sigma, psi, sigma_dot, psi_dot, phi_dot) -> dict:
        """Eq. (1) at given angles and dimensionless rates.

        Parameters
        ----------
        sigma, psi : float or array_like
            Resultant angle of attack and aerodynamic roll angle, rad.
        sigma_dot, psi_dot, phi_dot : float or array_like
            Dimensionless rates: sigma_dot b / 2U, psi_dot b / 2U, phi_dot b / 2U.
            All five broadcast against each other (numpy rules).

        Returns
        -------
        dict of str -> ndarray
            ``CX, CY, CN, Cl, Cm, Cn``, each of the broadcast shape (numpy float64 scalars
            when every input is a scalar, as numpy's ufuncs return).  Moments about
            :attr:`moment_reference`.

        Raises
        ------
        TypeError
            An input that is not real numbers (strings, None, complex, casadi symbols).
        ValueError
            NaN or infinite inputs, shapes that do not broadcast, and, with
            ``out_of_range="raise"``, values outside :attr:`bounds` (the message names the
            variable, the worst value, in degrees for the angles, and the valid range).

        Warns
        -----
        OutOfRangeWarning
            With ``out_of_range="clamp"``, once per call naming every clamped input.
        """
        args = (sigma, psi, sigma_dot, psi_dot, phi_dot)
        lo, hi = self._fast_lo, self._fast_hi
        # fast path for an integrator: five Python (or numpy) floats, all in range
        if (
            isinstance(sigma, float)
            and isinstance(psi, float)
            and isinstance(sigma_dot, float)
            and isinstance(psi_dot, float)
            and isinstance(phi_dot, float)
            and lo[0] <= sigma <= hi[0]
            and lo[1] <= psi <= hi[1]
            and lo[2] <= sigma_dot <= hi[2]
            and lo[3] <= psi_dot <= hi[3]
            and lo[4] <= phi_dot <= hi[4]
        ):
            one = self._one
            with self._lock:
                one.x[0, 0], one.x[1, 0], one.x[2, 0], one.x[3, 0], one.x[4, 0] = args
                one.trigger()
                y = one.y[:, 0].copy()
            return dict(zip(COEFFICIENTS, y))
        x, shape = self._prepare(args)
        y = self._run(x)
        if shape == ():
            return {k: y[i, 0] for i, k in enumerate(COEFFICIENTS)}
        return {k: y[i].reshape(shape) for i, k in enumerate(COEFFICIENTS)}

    def _prepare(self, args):
        """Validate, broadcast and range-check the inputs: (5, n) float array and the shape."""
        arrays = []
        for name, a in zip(INPUTS, args):
            try:
                arr = np.asarray(a)
            except ValueError as exc:
                raise ValueError(f"{name} is not a regular array of numbers ({exc})") from None
            if arr.dtype.kind not in "iuf":
                hint = " (use casadi_function() for casadi symbols)" if arr.dtype.kind == "O" else ""
                raise TypeError(
                    f"{name} must be a real number or an array of real numbers, got "
                    f"{type(a).__name__} of dtype {arr.dtype}{hint}"
                )
            arrays.append(arr)
        try:
            b = np.broadcast_arrays(*arrays)
        except ValueError:
            shapes = ", ".join(f"{n} {a.shape}" for n, a in zip(INPUTS, arrays))
            raise ValueError(f"inputs do not broadcast together: {shapes}") from None
        shape = b[0].shape
        x = np.empty((len(INPUTS), b[0].size))
        for i, a in enumerate(b):
            x[i] = a.reshape(-1)
        finite = np.isfinite(x)
        if not finite.all():
            i = int(np.argmin(finite.all(axis=1)))
            n_bad = int((~finite[i]).sum())
            raise ValueError(
                f"{INPUTS[i]} must be finite, got {float(x[i][~finite[i]][0])!r} ({n_bad} of {x.shape[1]} values)"
            )
        low, high = self._low[:, None], self._high[:, None]
        outside = (x < low) | (x > high)
        if outside.any():
            if not self._clamp:
                i = int(np.argmax(outside.any(axis=1)))
                raise ValueError(
                    self._describe(i, x[i], outside[i]) + "; pass out_of_range='clamp' to clamp with a warning"
                )
            rows = np.flatnonzero(outside.any(axis=1))
            warnings.warn(
                "clamped to the model's valid box: " + "; ".join(self._describe(i, x[i], outside[i]) for i in rows),
                OutOfRangeWarning,
                stacklevel=3,
            )
            x = np.clip(x, low, high)
        return x, shape

    def _describe(self, i, row, outside):
        """'name = worst value is outside the range lo..hi (m of n values)' for input i."""
        lo, hi = self._lo[i], self._hi[i]
        excess = np.where(row < lo, lo - row, row - hi)
        worst = row[np.argmax(np.where(outside, excess, -np.inf))]
        count = f"{int(outside.sum())} of {row.size} values"
        if i < 2:
            return (
                f"{INPUTS[i]} = {math.degrees(worst):.6g} deg is outside the table range "
                f"{math.degrees(lo):.6g}..{math.degrees(hi):.6g} deg ({count})"
            )
        return (
            f"{INPUTS[i]} = {worst:.6g} (rate b/2U) is beyond max_rate = {hi:.6g} ({count}; "
            f"max_rate=None removes the bound)"
        )

    def _run(self, x):
        """Evaluate the casadi Function on a (5, n) array of valid points: (6, n) array."""
        n = x.shape[1]
        y = np.empty((len(COEFFICIENTS), n))
        with self._lock:
            if n == 1:
                self._one.x[:] = x
                self._one.trigger()
                y[:] = self._one.y
                return y
            blk = self._block
            for start in range(0, n, _BLOCK):
                stop = min(start + _BLOCK, n)
                m = stop - start
                # stale entries beyond m are valid earlier points: the Function never fails on them
                blk.x[:, :m] = x[:, start:stop]
                blk.trigger()
                y[:, start:stop] = blk.y[:, :m]
        return y
