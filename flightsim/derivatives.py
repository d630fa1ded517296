"""Stability derivatives in the form an AVL or DATCOM user reads, from the VLM or the tables.

Two routes give the same result object, :class:`StabilityDerivatives`:

* :func:`derivatives_from_vlm`: central differences of **steady** vortex-lattice runs.  Each
  run holds the body-axis velocity v_b and angular velocity omega_b constant
  (``vlm.UnsteadyVLM.step``), a steady curvilinear flight whose wake is steady in body axes:
  the quasi-steady rate derivatives of AVL.  Angles are perturbed at a fixed rate of zero,
  rates at the fixed reference angles.
* :func:`derivatives_from_model`: the exact derivatives (casadi) of the interpolated Eq. (1)
  model (:class:`aero.TobakSchiffModel`) through :class:`flightsim.TableAero`, i.e. the
  project's one conversion of the motion into the model's inputs
  (:func:`flightsim.airdata.eq1_inputs_sym`) and, with an aircraft, its increments and the
  transfer to its centre of mass.  The rate derivatives are then those of the characteristic
  motions, which are not all quasi-steady (for example the q column is C_q + C_alpha_dot, as
  a pitch oscillation measures it): docs/flightsim.md, "15. Stability derivatives".

Variables (:data:`VARIABLES`): alpha = atan2(w, u) and beta = asin(v / V) (rad) of the moment
reference point (the VLM's, or the aircraft's centre of mass), and the body rates p, q, r.
Reference lengths (docs/conventions.md, "5. Coefficients"): S the planform area, b the span
(Cl, Cn), c the **root chord** (Cm).  Two scalings of the rates (:data:`SCALINGS`):

* ``"avl"``: p b/2V, q c/2V, r b/2V (AVL's, with c the root chord);
* ``"project"``: every rate b/2V (the paper's Eq. 1 and the aircraft increments).

Two axis systems (:data:`AXES`), both with the origin at the moment reference point:

* ``"body"``: x forward along the root chord, y starboard, z down; coefficients CX (forward),
  CY, CN (up, -z), Cl, Cm, Cn; rates p, q, r.
* ``"stability"`` (AVL's): x' along the projection of the velocity on the plane of symmetry
  (body axes rotated by alpha about y), z' down; CL = CN cos alpha + CX sin alpha (up, normal
  to x'), CD = CN sin alpha - CX cos alpha (along -x'), CY; Cl', Cn' about x' and z', Cm;
  rates p' and r' about x' and z'.  The axes follow alpha: the alpha column is the total
  derivative (CL_alpha is the lift-curve slope), the other columns are at the reference alpha.

Conventions: docs/conventions.md.  Relations: docs/flightsim.md, "15. Stability
derivatives"; measured values: docs/results.md, "Stability derivatives".
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from vlm import _checks

import aero
from vlm import COEFFICIENTS
from vlm.kinematics import alpha_beta

from .aero_blocks import TableAero
from .aircraft import Aircraft

#: The perturbation variables, in column order: angles (rad) and body rates (dimensionless).
VARIABLES = ("alpha", "beta", "p", "q", "r")
#: Body-axis coefficients (rows of the body matrix): vlm.COEFFICIENTS.
BODY_COEFFICIENTS = COEFFICIENTS
#: Stability-axis coefficients (rows of the stability matrix); Cl, Cn about x', z'.
STABILITY_COEFFICIENTS = ("CL", "CD", "CY", "Cl", "Cm", "Cn")
AXES = ("stability", "body")
SCALINGS = ("avl", "project")
#: Default central-difference steps of the VLM route: 0.5 deg of alpha and beta, 0.005 of
#: rate b/2V (justified by measurement in docs/flightsim.md, "15. Stability derivatives").
DEFAULT_ANGLE_STEP = math.radians(0.5)
DEFAULT_RATE_STEP = 0.005
#: Steady-state test of the VLM route's runs: every coefficient varies by less than this over
#: one chord (far below vlm.simulate's 1e-3, which would be the derivatives' noise).
DEFAULT_STEADY_TOLERANCE = 1e-7
#: Chords after which a run that has not passed the test stops (its loads: the mean of the
#: last aero.characteristic.UNSETTLED_WINDOW chords, with a warning).
DEFAULT_MAX_TRAVEL = 40.0


# ---------------------------------------------------------------------------- inputs
def flight_condition(sigma: float, beta: float = 0.0) -> tuple[float, float]:
    """``(psi, alpha)`` of the flight at resultant angle of attack ``sigma`` and sideslip
    ``beta`` (rad): sin beta = sin sigma sin psi, tan alpha = tan sigma cos psi, with
    |psi| <= pi/2 (docs/conventions.md, "3. Velocity and angles").  A negative sigma is the
    up-down mirror (alpha < 0).

    Raises ValueError for angles that look like degrees and for |beta| > |sigma|, which no
    roll angle reaches.
    """
    sigma = _checks.real("sigma", sigma, what=" (rad)")
    beta = _checks.real("beta", beta, what=" (rad)")
    for name, v in (("sigma", sigma), ("beta", beta)):
        if not abs(v) < 0.5 * math.pi:
            raise ValueError(f"{name} must be in (-pi/2, pi/2) rad, got {v!r}; degrees given? use numpy.radians")
    ratio = 0.0 if beta == 0.0 else math.sin(beta) / math.sin(sigma) if sigma != 0.0 else math.inf
    if abs(ratio) > 1.0 + 1e-12:
        raise ValueError(
            f"beta = {math.degrees(beta):.6g} deg needs |sigma| >= |beta|, got sigma = "
            f"{math.degrees(sigma):.6g} deg (sin beta = sin sigma sin psi)"
        )
    psi = math.asin(max(-1.0, min(1.0, ratio)))
    alpha = float(alpha_beta(sigma, psi)[0])
    return psi, alpha


def velocity_from_alpha_beta(alpha, beta, speed=1.0):
    """Body-axis velocity V (cos alpha cos beta, sin beta, sin alpha cos beta) (numbers or
    casadi expressions), the inverse of alpha = atan2(w, u), beta = asin(v / V)."""
    cos, sin = (ca.cos, ca.sin) if isinstance(alpha, (ca.SX, ca.MX)) else (math.cos, math.sin)
    return (speed * cos(alpha) * cos(beta), speed * sin(beta), speed * sin(alpha) * cos(beta))


def _check_choice(name, value, choices):
    if value not in choices:
        raise ValueError(f"{name} must be one of {choices}, got {value!r}")


# ---------------------------------------------------------------------------- axes and scalings
def stability_axes(coefficients, jacobian, alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """Stability-axis coefficients and derivatives from body-axis ones (module docstring).

    Parameters
    ----------
    coefficients : (6,) body coefficients CX, CY, CN, Cl, Cm, Cn.
    jacobian : (6, 5) their derivatives against :data:`VARIABLES` (body rates).
    alpha : float, rad.

    Returns
    -------
    (6,) CL, CD, CY, Cl', Cm, Cn' and (6, 5) their derivatives against alpha, beta, p', q, r'
    (the same rate scaling as ``jacobian``).
    """
    c = np.asarray(coefficients, dtype=float).reshape(6)
    jb = np.asarray(jacobian, dtype=float).reshape(6, 5)
    ca_, sa = math.cos(alpha), math.sin(alpha)
    # rows: CL, CD, CY, Cl', Cm, Cn' from CX, CY, CN, Cl, Cm, Cn
    t = np.array(
        [
            [sa, 0, ca_, 0, 0, 0],
            [-ca_, 0, sa, 0, 0, 0],
            [0, 1, 0, 0, 0, 0],
            [0, 0, 0, ca_, 0, sa],
            [0, 0, 0, 0, 1, 0],
            [0, 0, 0, -sa, 0, ca_],
        ],
        dtype=float,
    )
    cs = t @ c
    js = t @ jb
    # the axes turn with alpha: d(T c)/d alpha = T dc/d alpha + (dT/d alpha) c
    js[:, 0] += np.array([-cs[1], cs[0], 0.0, cs[5], 0.0, -cs[3]])
    # stability-axis rates: p = p' cos a - r' sin a, r = p' sin a + r' cos a
    p, r = js[:, 2].copy(), js[:, 4].copy()
    js[:, 2] = ca_ * p + sa * r
    js[:, 4] = -sa * p + ca_ * r
    return cs, js


# ---------------------------------------------------------------------------- the result
@dataclass(frozen=True, eq=False)
class StabilityDerivatives:
    """Stability derivatives at one flight condition (module docstring for axes and scalings).

    Attributes
    ----------
    source : {"vlm", "tables"}
    sigma, beta, psi, alpha : float
        The flight condition, rad (sigma, beta given; psi and alpha follow).
    moment_reference : float
        Moment reference point and centre of the rotations, x / c aft of the apex on the
        root chord.
    area, span, chord : float
        S (m^2), b (m) and the root chord c (m) of the coefficients.
    body_coefficients : dict
        CX, CY, CN, Cl, Cm, Cn at the condition.
    body_jacobian : ndarray, shape (6, 5)
        d(body coefficient) / d(:data:`VARIABLES`), body rates, every rate b/2V (the stored
        form; :meth:`matrix` gives the others).
    settings : dict
        How they were obtained (JSON-friendly): solver, steps and runs, or tables and
        aircraft.
    """

    source: str
    sigma: float
    beta: float
    psi: float
    alpha: float
    moment_reference: float
    area: float
    span: float
    chord: float
    body_coefficients: dict
    body_jacobian: np.ndarray
    settings: dict = field(default_factory=dict)

    def __post_init__(self):
        j = np.array(self.body_jacobian, dtype=float).reshape(6, 5)
        j.setflags(write=False)
        object.__setattr__(self, "body_jacobian", j)
        object.__setattr__(self, "body_coefficients", {k: float(self.body_coefficients[k]) for k in COEFFICIENTS})

    def coefficients(self, axes: str = "stability") -> dict:
        """The six coefficients at the condition, in ``axes``."""
        _check_choice("axes", axes, AXES)
        if axes == "body":
            return dict(self.body_coefficients)
        cs, _ = stability_axes([self.body_coefficients[k] for k in COEFFICIENTS], self.body_jacobian, self.alpha)
        return dict(zip(STABILITY_COEFFICIENTS, cs.tolist()))

    def matrix(self, axes: str = "stability", scaling: str = "avl") -> np.ndarray:
        """(6, 5) derivatives: rows the coefficients of ``axes``, columns :data:`VARIABLES`
        (rates in ``axes``: p', q, r' in stability axes), rates scaled as ``scaling``."""
        _check_choice("axes", axes, AXES)
        _check_choice("scaling", scaling, SCALINGS)
        m = self.body_jacobian.copy()
        if axes == "stability":
            m = stability_axes([self.body_coefficients[k] for k in COEFFICIENTS], m, self.alpha)[1]
        if scaling == "avl":
            m[:, 3] *= self.span / self.chord  # d/d(q c/2V) = (b/c) d/d(q b/2V)
        return m

    def derivatives(self, axes: str = "stability", scaling: str = "avl") -> dict:
        """``{coefficient: {variable: value}}`` of :meth:`matrix`."""
        rows = STABILITY_COEFFICIENTS if axes == "stability" else COEFFICIENTS
        m = self.matrix(axes, scaling)
        return {k: dict(zip(VARIABLES, m[i].tolist())) for i, k in enumerate(rows)}

    def derivative(self, coefficient: str, variable: str, axes: str = "stability", scaling: str = "avl") -> float:
        """One derivative, e.g. ``derivative("Cl", "p")`` (Cl' per p' b/2V, stability axes)."""
        _check_choice("axes", axes, AXES)
        rows = STABILITY_COEFFICIENTS if axes == "stability" else COEFFICIENTS
        _check_choice(f"coefficient ({axes} axes)", coefficient, rows)
        _check_choice("variable", variable, VARIABLES)
        return float(self.matrix(axes, scaling)[rows.index(coefficient), VARIABLES.index(variable)])

    @property
    def neutral_point(self) -> float:
        """x / c of the root-chord point about which Cm_alpha = 0: h - Cm_alpha / CN_alpha
        (exact for loads in the wing plane, whose moments move with CN; docs/conventions.md)."""
        j = self.body_jacobian
        cn_a = j[COEFFICIENTS.index("CN"), 0]
        return float(self.moment_reference - j[COEFFICIENTS.index("Cm"), 0] / cn_a) if cn_a != 0 else math.nan

    def reference(self) -> dict:
        """The reference point, lengths, axes and scalings, in words and numbers."""
        return {
            "moment_reference_x_c": self.moment_reference,
            "moment_reference": f"x/c = {self.moment_reference:.6g} aft of the apex on the root chord "
            "(moments and rotations about it)",
            "area_m2": self.area,
            "span_m": self.span,
            "chord_m": self.chord,
            "lengths": "Cl, Cn over q S b; Cm over q S c, c the root chord",
            "axes": {
                "body": "x forward along the root chord, y starboard, z down; CN = -Z (up); rates p, q, r",
                "stability": "body axes turned by alpha about y (x' along the velocity's projection on "
                "the plane of symmetry); CL up, CD along -x'; Cl, Cn about x', z'; "
                "rates p', r'; the alpha column follows the axes",
            },
            "scaling": {
                "avl": {"alpha": "per rad", "beta": "per rad", "p": "per p b/2V", "q": "per q c/2V", "r": "per r b/2V"},
                "project": {
                    "alpha": "per rad",
                    "beta": "per rad",
                    "p": "per p b/2V",
                    "q": "per q b/2V",
                    "r": "per r b/2V",
                },
            },
        }

    def to_dict(self) -> dict:
        """JSON-friendly: condition, reference, coefficients and every matrix (both axes,
        both scalings), the neutral point and the settings."""
        return {
            "source": self.source,
            "condition": {
                "sigma_deg": math.degrees(self.sigma),
                "beta_deg": math.degrees(self.beta),
                "alpha_deg": math.degrees(self.alpha),
                "psi_deg": math.degrees(self.psi),
            },
            "reference": self.reference(),
            "coefficients": {axes: self.coefficients(axes) for axes in AXES},
            "derivatives": {axes: {s: self.derivatives(axes, s) for s in SCALINGS} for axes in AXES},
            "neutral_point_x_c": _finite_or_none(self.neutral_point),
            "settings": json.loads(json.dumps(self.settings, default=_json_default)),
        }

    def table(self, scaling: str = "avl") -> str:
        """The derivatives as text: condition, reference, then the stability- and body-axis
        matrices (``scaling`` of the rates)."""
        _check_choice("scaling", scaling, SCALINGS)
        ref = self.reference()
        units = ref["scaling"][scaling]
        lines = [
            f"stability derivatives from {self.settings.get('description', self.source)}",
            f"flight condition: sigma = {math.degrees(self.sigma):.6g} deg, "
            f"beta = {math.degrees(self.beta):.6g} deg (alpha = {math.degrees(self.alpha):.6g} deg, "
            f"psi = {math.degrees(self.psi):.6g} deg)",
            f"reference: {ref['moment_reference']}; S = {self.area:.6g} m^2, b = {self.span:.6g} m, "
            f"c = {self.chord:.6g} m ({ref['lengths']})",
            "scaling: alpha, beta per rad; "
            + ", ".join(f"{v} {units[v]}" for v in ("p", "q", "r"))
            + ("" if scaling == "project" else " (the project's scaling: every rate b/2V)"),
            f"stability axes: {ref['axes']['stability']}",
            f"body axes: {ref['axes']['body']}",
        ]
        for note in self.settings.get("notes", ()):
            lines.append(f"note: {note}")
        stability = (("CL", "CD", "CY", "Cl'", "Cm", "Cn'"), ("alpha", "beta", "p'", "q", "r'"))
        for axes, (rows, cols) in zip(AXES, (stability, (COEFFICIENTS, VARIABLES))):
            c = self.coefficients(axes)
            lines.append("")
            lines.append(
                f"coefficients ({axes} axes): " + "  ".join(f"{r} = {v + 0.0:.6g}" for r, v in zip(rows, c.values()))
            )
            lines.append(f"{'d/d':6s}" + "".join(f"{h:>14s}" for h in cols))
            for r, row in zip(rows, self.matrix(axes, scaling)):
                lines.append(f"{r:6s}" + "".join(f"{v + 0.0:14.6g}" for v in row))
        lines.append("")
        lines.append(f"neutral point (Cm_alpha = 0): x/c = {self.neutral_point:.6g} aft of the apex")
        return "\n".join(lines)


def _finite_or_none(v):
    return float(v) if math.isfinite(v) else None


def _json_default(value):
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)


# ---------------------------------------------------------------------------- the tables route
#: What the tables' rate columns are (docs/flightsim.md, "15. Stability derivatives"), at beta = 0.
TABLE_RATE_NOTES = (
    "q column = C_q + C_alpha_dot (the pitch oscillation's sigma_dot term)",
    "stability axes, beta = 0: p' column = coning (phi_dot) term, quasi-steady; r' column = C_r' - C_beta_dot",
    "body axes, beta = 0: p column = C_p + sin(alpha) C_beta_dot (the roll oscillation's psi_dot term); "
    "r column = C_r - cos(alpha) C_beta_dot",
)


def derivatives_from_model(
    model_or_tables,
    sigma: float,
    beta: float = 0.0,
    *,
    aircraft: Aircraft | None = None,
    moment_reference: float | None = None,
) -> StabilityDerivatives:
    """Stability derivatives implied by the Eq. (1) model (exact derivatives of its interpolant).

    The body variables go into the model through :class:`flightsim.TableAero` (the project's
    conversion of v_b and omega_b into sigma, psi and the rates b/2U, docs/flightsim.md,
    "4. Air data"), so the rate columns are combinations of the Eq. (1) rate terms
    (:data:`TABLE_RATE_NOTES`; docs/flightsim.md, "15. Stability derivatives").

    Parameters
    ----------
    model_or_tables : aero.TobakSchiffModel or aero.Tables
    sigma, beta : float
        The flight condition, rad (:func:`flight_condition`), of the moment reference point.
    aircraft : flightsim.Aircraft, optional
        Give it for the whole aircraft's derivatives: about its centre of mass, with its
        increments (fin, friction drag) and its reference lengths.  Default: the wing alone.
    moment_reference : float, optional
        The wing alone about another point, x / c (default the tables'): rotations about it
        are rotation about the tables' point plus its translation, exactly as the simulator
        evaluates them (the tables' rate terms are never transferred).
    """
    if isinstance(model_or_tables, aero.Tables):
        model = aero.TobakSchiffModel(model_or_tables)
    elif isinstance(model_or_tables, aero.TobakSchiffModel):
        model = model_or_tables
    else:
        raise ValueError(
            f"model_or_tables must be aero.TobakSchiffModel or aero.Tables, got {type(model_or_tables).__name__}"
        )
    psi, alpha = flight_condition(sigma, beta)
    sigma, beta = float(sigma), float(beta)
    wing = model.tables.wing
    if aircraft is None:
        ref = (
            model.moment_reference
            if moment_reference is None
            else _checks.real("moment_reference", moment_reference, what=" (x/c aft of the apex)")
        )
        aircraft = Aircraft(
            name="wing alone",
            area=float(wing["area"]),
            span=float(wing["span"]),
            chord=float(wing["root_chord"]),
            cg=ref,
        )
        who = "wing alone"
    elif not isinstance(aircraft, Aircraft):
        raise ValueError(f"aircraft must be a flightsim.Aircraft, got {type(aircraft).__name__}")
    elif moment_reference is not None:
        raise ValueError(
            "moment_reference is for the wing alone; an aircraft's derivatives are about its centre of "
            f"mass (aircraft.replace(cg=...)), got moment_reference = {moment_reference!r}"
        )
    else:
        who = f"aircraft {aircraft.name!r} (increments included)"
    block = TableAero(model, aircraft)
    v0 = np.array(velocity_from_alpha_beta(alpha, beta))
    air = block.loads(0.0, v0, np.zeros(3)).airdata  # ValueError naming sigma or psi outside the tables
    for name in ("sigma", "psi"):
        lo, hi = block.bounds[name]
        if lo < hi and not lo + 1e-9 < air[name] < hi - 1e-9:
            raise ValueError(
                f"{name} = {math.degrees(air[name]):.6g} deg lies on the edge of the tables' range "
                f"{math.degrees(lo):.6g}..{math.degrees(hi):.6g} deg, where the model is clamped and its "
                f"derivatives one-sided: choose a condition inside the range or tables that extend beyond it"
            )
    x = ca.SX.sym("x", 5)
    out = block.symbolic(
        ca.vertcat(*velocity_from_alpha_beta(x[0], x[1])),
        (2.0 / aircraft.span) * x[2:],
        ca.DM.zeros(len(block.control_names)),
    )
    f = ca.Function("derivatives", [x], [out["coefficients"], ca.jacobian(out["coefficients"], x)])
    c, jac = (np.asarray(v, dtype=float) for v in f([alpha, beta, 0.0, 0.0, 0.0]))
    source = model.source_tables
    settings = {
        "description": f"the Eq. (1) tables ({'separated' if source.settings.get('separation', True) else 'attached'} "
        f"flow), {who}",
        "who": who,
        "aircraft": None if who == "wing alone" else aircraft.to_dict(),
        "tables": {
            "wing": dict(source.wing),
            "sigma_deg": np.degrees(source.sigma).tolist(),
            "psi_deg": np.degrees(source.psi).tolist(),
            "moment_reference": source.moment_reference,
            "separation": source.settings.get("separation"),
            "interpolation": model.options.interpolation,
            "degrees": model.degrees,
        },
        "eq1_inputs": {k: float(v) for k, v in air.items()},
        "notes": list(TABLE_RATE_NOTES),
    }
    return StabilityDerivatives(
        "tables",
        sigma,
        beta,
        psi,
        alpha,
        float(aircraft.cg),
        float(aircraft.area),
        float(aircraft.span),
        float(aircraft.chord),
        dict(zip(COEFFICIENTS, c.reshape(-1))),
        jac.reshape(6, 5),
        settings,
    )


# ---------------------------------------------------------------------------- both routes
def angle_rate_derivatives(
    quasi_steady: StabilityDerivatives, tables: StabilityDerivatives, scaling: str = "avl"
) -> dict:
    """The alpha_dot and beta_dot derivatives that the two routes imply together (stability axes).

    At beta = 0 the tables' q column is C_q + C_alpha_dot and their r' column C_r' - C_beta_dot
    (docs/flightsim.md, "15. Stability derivatives"), while the VLM route gives C_q and C_r' alone, so

        C_alpha_dot = C_q(tables) - C_q(vlm),    C_beta_dot = C_r'(vlm) - C_r'(tables),

    at the tables' reduced frequency (their oscillations' k), per alpha_dot scaled as q
    (``scaling``: c/2V for "avl", b/2V for "project") and per beta_dot b/2V.

    Returns ``{"alpha_dot": {coefficient: value}, "beta_dot": {coefficient: value}}`` over
    :data:`STABILITY_COEFFICIENTS`.  Raises ValueError unless ``quasi_steady`` is from
    :func:`derivatives_from_vlm` and ``tables`` from :func:`derivatives_from_model` for the
    wing alone about the tables' own point, at the same condition (beta = 0), reference point
    and geometry.
    """
    if not (isinstance(quasi_steady, StabilityDerivatives) and quasi_steady.source == "vlm"):
        raise ValueError(f"quasi_steady must come from derivatives_from_vlm, got {quasi_steady!r:.80}")
    if not (isinstance(tables, StabilityDerivatives) and tables.source == "tables"):
        raise ValueError(f"tables must come from derivatives_from_model, got {tables!r:.80}")
    if (
        tables.settings.get("who") != "wing alone"
        or tables.moment_reference != tables.settings["tables"]["moment_reference"]
    ):
        raise ValueError("tables must be the wing alone about the tables' own moment reference (the rate terms' point)")
    for name in ("sigma", "beta", "moment_reference", "area", "span", "chord"):
        a, b = getattr(quasi_steady, name), getattr(tables, name)
        if not math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12):
            raise ValueError(f"the two results differ in {name}: {a!r} (vlm) and {b!r} (tables)")
    if quasi_steady.beta != 0.0:
        raise ValueError(f"the relations hold at beta = 0, got beta = {math.degrees(quasi_steady.beta):.6g} deg")
    qs, tb = quasi_steady.matrix("stability", scaling), tables.matrix("stability", scaling)
    q, r = VARIABLES.index("q"), VARIABLES.index("r")
    return {
        "alpha_dot": dict(zip(STABILITY_COEFFICIENTS, (tb[:, q] - qs[:, q]).tolist())),
        "beta_dot": dict(zip(STABILITY_COEFFICIENTS, (qs[:, r] - tb[:, r]).tolist())),
    }


# The VLM route, in its own module; re-exported here (at the end: it builds on the result
# object above).
from .derivatives_vlm import derivatives_from_vlm  # noqa: E402, F401
