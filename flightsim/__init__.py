"""6-DOF flight simulation at high angle of attack with a pluggable aerodynamic block.

* :mod:`flightsim.rigid_body`: the 6-DOF equations of a rigid aircraft (flat earth, still
  air); the 13 states and their units (:data:`STATES`).
* :mod:`flightsim.aircraft`: :class:`Aircraft` (mass, inertia, reference geometry, centre
  of mass, fin / friction / effector increments), :func:`default_aircraft`, TOML files.
* :mod:`flightsim.airdata`: the one definition of the Eq. (1) inputs from the motion.
* :mod:`flightsim.aero_blocks`: :class:`TableAero` (Eq. (1), the paper's Fig. 1b),
  :class:`CoupledVLMAero` (the VLM stepped with the body, Fig. 1a), :class:`NoAero`.
* :mod:`flightsim.rigs`: :class:`FreeFlight`, the wind-tunnel rigs (:func:`free_to_roll`,
  :func:`free_to_pitch`, :class:`OneAxisRig`) and :class:`Forced` motion.
* :mod:`flightsim.system`: :class:`FlightSystem`, a rig and a block as one ODE
  ``rhs(t, x, u, params)`` (python-control's signature; :meth:`FlightSystem.nlsys`).
* :mod:`flightsim.integrate`: :func:`simulate` (solve_ivp with events, compiled RK4, the
  fixed-step coupled mode) and its options.
* :mod:`flightsim.trajectory`: :class:`Trajectory` and its CSV file.
* :mod:`flightsim.trim`: equilibria with ipopt inside the tables' range (:func:`trim_glide`,
  :func:`trim_rig`, :func:`rig_equilibria`, :func:`trim_spin`) and :class:`TrimResult`.
* :mod:`flightsim.linearize`: Jacobians by automatic differentiation, a named
  ``control.StateSpace`` and the modes (:func:`linearize`, :class:`Linearization`).

Conventions: docs/conventions.md.  Design and checks: docs/flightsim.md.
"""

from .aero_blocks import (
    AeroBlock,
    AeroLoads,
    CoupledVLMAero,
    NoAero,
    Step,
    SteppedAero,
    SymbolicAero,
    TableAero,
)
from .aircraft import (
    INCREMENT_NAMES,
    Aircraft,
    centre_of_pressure,
    default_aircraft,
    inertia_tensor,
)
from .airdata import AIRDATA, airdata, eq1_inputs_sym
from .derivatives import StabilityDerivatives, angle_rate_derivatives, derivatives_from_model, derivatives_from_vlm
from .integrate import CouplingOptions, IntegrationOptions, Limits, simulate
from .linearize import Linearization, Mode, linearize
from .rigid_body import (
    STATE_NAMES,
    STATE_UNITS,
    STATES,
    euler_from_quaternion,
    quaternion_from_euler,
)
from .rigs import Forced, FreeFlight, OneAxisRig, Rig, free_to_pitch, free_to_roll
from .system import FlightSystem
from .trajectory import Trajectory
from .trim import TrimResult, rig_equilibria, trim_glide, trim_rig, trim_spin

__all__ = [
    "AIRDATA",
    "INCREMENT_NAMES",
    "STATES",
    "STATE_NAMES",
    "STATE_UNITS",
    "AeroBlock",
    "AeroLoads",
    "Aircraft",
    "CoupledVLMAero",
    "CouplingOptions",
    "FlightSystem",
    "Forced",
    "FreeFlight",
    "IntegrationOptions",
    "Limits",
    "Linearization",
    "Mode",
    "NoAero",
    "OneAxisRig",
    "Rig",
    "StabilityDerivatives",
    "Step",
    "SteppedAero",
    "SymbolicAero",
    "TableAero",
    "Trajectory",
    "TrimResult",
    "airdata",
    "angle_rate_derivatives",
    "centre_of_pressure",
    "default_aircraft",
    "derivatives_from_model",
    "derivatives_from_vlm",
    "eq1_inputs_sym",
    "euler_from_quaternion",
    "free_to_pitch",
    "free_to_roll",
    "inertia_tensor",
    "linearize",
    "quaternion_from_euler",
    "rig_equilibria",
    "simulate",
    "trim_glide",
    "trim_rig",
    "trim_spin",
]
