"""Results of a simulation: the trajectory with its derived air data and loads, and its CSV file.

Frames: body axes B for velocities, rates, forces and moments (moments about the centre of
mass); the air data are those of the aero block's moment reference point (the Eq. (1)
inputs; :mod:`flightsim.airdata`).  Units: SI and radians; the three Eq. (1) rates are
dimensionless (rate b / 2U).
"""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass, field

import numpy as np

from vlm import COEFFICIENTS
from vlm.kinematics import alpha_beta

from .airdata import AIRDATA, AIRDATA_UNITS

#: Status codes of :attr:`Trajectory.status` (as scipy.integrate.solve_ivp's).
FINISHED, EVENT, FAILED = 0, 1, -1


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A simulated trajectory, sampled at ``time``.

    Attributes
    ----------
    time : ndarray (n,)
        s.
    states : ndarray (n, n_x)
        The rig's states (``state_names``, ``state_units``); (n, 0) for a forced motion.
    inputs : ndarray (n, n_u)
        Control inputs at the samples, rad (``input_names``).
    v_cg_b, omega_b : ndarray (n, 3)
        Velocity of the centre of mass through the air (m/s) and body rates (rad/s), B.
    force_b, moment_b : ndarray (n, 3)
        Aerodynamic force (N) and moment about the centre of mass (N m), B.
    coefficients : dict of str -> ndarray (n,)
        Total coefficients about the centre of mass (docs/conventions.md section 5).
    wing_coefficients : dict of str -> ndarray (n,)
        The wing's own coefficients about its moment reference point (Eq. (1) or VLM).
    airdata : dict of str -> ndarray (n,)
        sigma, psi (rad), sigma_dot, psi_dot, phi_dot (rate b/2U), airspeed (m/s) of the
        moment reference point.
    status : int
        0: reached the final time; 1: a terminal event stopped it; -1: the integration failed.
    message : str
        What happened (the event and where, or the failure).
    event : str or None
        Name of the terminal event (``ground``, ``table range``, ``divergence``, ``vlm``, ...).
    mode : str
        ``"table"``, ``"coupled"``, ``"forced table"`` or ``"forced coupled"``.
    chord, reference_speed : float
        c (m) and the speed (m/s) of :attr:`travel`.
    info : dict
        Integrator details (method, steps, evaluations, sub-iterations ...).
    initial_state : ndarray (n_x,)
        State at t = 0 (coupled runs start their samples at the first VLM step).
    """

    time: np.ndarray
    states: np.ndarray
    state_names: tuple
    state_units: tuple
    inputs: np.ndarray
    input_names: tuple
    v_cg_b: np.ndarray
    omega_b: np.ndarray
    force_b: np.ndarray
    moment_b: np.ndarray
    coefficients: dict
    wing_coefficients: dict
    airdata: dict
    status: int
    message: str
    event: str | None
    mode: str
    chord: float
    reference_speed: float
    info: dict = field(default_factory=dict)
    initial_state: np.ndarray | None = None

    # ------------------------------------------------------------------ derived
    @property
    def sigma(self) -> np.ndarray:
        return self.airdata["sigma"]

    @property
    def psi(self) -> np.ndarray:
        return self.airdata["psi"]

    @property
    def alpha(self) -> np.ndarray:
        """Classical angle of attack of the reference point, rad (atan(tan sigma cos psi))."""
        return alpha_beta(self.sigma, self.psi)[0]

    @property
    def beta(self) -> np.ndarray:
        """Sideslip of the reference point, rad (asin(sin sigma sin psi))."""
        return alpha_beta(self.sigma, self.psi)[1]

    @property
    def travel(self) -> np.ndarray:
        """Chords travelled, U t / c, at the reference speed."""
        return self.time * self.reference_speed / self.chord

    @property
    def success(self) -> bool:
        """True when the run reached its final time."""
        return self.status == FINISHED

    def state(self, name: str) -> np.ndarray:
        """One state's history by name."""
        if name not in self.state_names:
            raise KeyError(f"no state {name!r}; states: {self.state_names}")
        return self.states[:, self.state_names.index(name)]

    def __len__(self):
        return self.time.size

    # ------------------------------------------------------------------ other layouts
    @property
    def t(self) -> np.ndarray:
        """Sample times, s (scipy's ``solve_ivp`` name): :attr:`time`."""
        return self.time

    @property
    def y(self) -> np.ndarray:
        """States in scipy's (state, time) layout, shape (n_x, n): ``states.T``."""
        return self.states.T

    def to_time_response(self):
        """The trajectory as a ``control.TimeResponseData`` (python-control's (signal, time)
        layout): the states are both its states and its outputs, with their names as labels,
        and the inputs are its inputs; ``success`` and ``message`` carry :attr:`status` and
        :attr:`message`."""
        import control

        return control.TimeResponseData(
            self.time,
            self.states.T,
            states=self.states.T,
            inputs=self.inputs.T,
            output_labels=list(self.state_names),
            state_labels=list(self.state_names),
            input_labels=list(self.input_names),
            success=self.success,
            message=self.message,
            sysname=self.mode,
        )

    # ------------------------------------------------------------------ files
    def columns(self) -> list:
        """``(header, values)`` of every CSV column; headers name the units: ``"name [unit]"``."""
        cols = [("t [s]", self.time), ("travel [c]", self.travel)]
        cols += [(f"{n} [{u}]", self.states[:, i]) for i, (n, u) in enumerate(zip(self.state_names, self.state_units))]
        cols += [(f"{n} [rad]", self.inputs[:, i]) for i, n in enumerate(self.input_names)]
        cols += [(f"{k} [{u}]", self.airdata[k]) for k, u in zip(AIRDATA, AIRDATA_UNITS)]
        cols += [("alpha [rad]", self.alpha), ("beta [rad]", self.beta)]
        for name, a, unit in (
            ("v_cg", self.v_cg_b, "m/s"),
            ("omega", self.omega_b, "rad/s"),
            ("force", self.force_b, "N"),
            ("moment", self.moment_b, "N m"),
        ):
            cols += [(f"{name}_{axis}_b [{unit}]", a[:, i]) for i, axis in enumerate("xyz")]
        cols += [(f"{k} [1]", self.coefficients[k]) for k in COEFFICIENTS]
        cols += [(f"{k}_wing [1]", self.wing_coefficients[k]) for k in COEFFICIENTS]
        return cols

    def to_csv(self, path) -> None:
        """Write the trajectory as CSV: one header row ``name [unit]``, one row per sample.

        Columns: time, chords travelled, the states, the inputs, the air data (sigma, psi,
        the three Eq. (1) rates in units of b/2U, airspeed), alpha, beta, the centre of
        mass's velocity, the body rates, force and moment about the centre of mass (B), the
        total coefficients and the wing's coefficients (``<k>_wing``, about its reference).
        Numbers are written with 17 significant digits (they read back exactly).
        """
        cols = self.columns()
        folder = os.path.dirname(os.path.abspath(os.fspath(path)))
        os.makedirs(folder, exist_ok=True)
        with open(path, "w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow([h for h, _ in cols])
            data = (
                np.column_stack([np.asarray(v, dtype=float) for _, v in cols])
                if len(self)
                else np.zeros((0, len(cols)))
            )
            for row in data:
                writer.writerow([repr(float(v)) for v in row])

    def __repr__(self):
        return (
            f"Trajectory({self.mode}, {len(self)} samples, t = 0..{self.time[-1] if len(self) else 0:.4g} s, "
            f"status {self.status}: {self.message})"
        )
