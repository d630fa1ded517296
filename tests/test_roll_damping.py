"""Roll damping of the separated delta wings at psi = 0 against the wing-rock experiments.

The paper remarks that its VLM's roll damping "should probably have a positive value at
psi = 0, as discussed in Ref. 24" (Nguyen, Yip & Chambers, AIAA 81-1883, 1981: forced
oscillations of an 80 deg delta, roll damping unstable at small amplitude at high
incidence, the driver of wing rock).  Levin & Katz (J. Aircraft 21(1), 1984) found that an
80 deg delta rocks on a free-to-roll rig and a 76 deg one (AR 1) does not in their range.
Asserted on separated 5-row tables with the default motions (docs/flightsim.md section 12):
d Cl / d(psi_dot b/2U) at psi = 0 is stable (negative) below and unstable (positive) above,
at sigma 30 / 40 deg for AR 1, and the 80 deg delta is already unstable at 30 deg, where the
AR 1 wing is stable, and stable at 20 deg.  (Above 30 deg the 80 deg delta's coning runs do
not settle on this lattice and its roll damping there changes sign with the fourth digit of
the aspect ratio: no assertion there.)  About 3 s.
"""

from __future__ import annotations

import numpy as np
import pytest

import aero
import vlm


def _roll_damping(aspect_ratio, sigma_deg):
    tables = aero.build_tables(
        vlm.delta_wing(aspect_ratio, rows=5),
        np.radians(sigma_deg),
        np.radians([0.0]),
        aero.SerialExecutor(),
        progress=False,
    )
    return tables.psi_dot["Cl"][:, 0]


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_roll_damping_turns_unstable_at_high_incidence():
    low, high = _roll_damping(1.0, [30.0, 40.0])
    assert low < 0.0 < high, (low, high)
    low80, high80 = _roll_damping(4.0 / np.tan(np.radians(80.0)), [20.0, 30.0])
    assert low80 < 0.0 < high80, (low80, high80)
