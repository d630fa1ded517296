"""The rate terms of Eq. (1) are linear in the characteristic oscillations' amplitude.

Katz & Schiff's reduction divides the out-of-phase response of a small pitch or roll
oscillation by its amplitude and frequency: the quotient is a property of the flow only if
the response is linear in the amplitude, as it is for any smooth discretisation at small
amplitude.  Separated flow on the paper's lattice (5 rows, sigma 25 deg, psi 0).

A lift of every newly launched leading-edge node to the clearance layer, as the solver once
did, is a non-smooth constraint on the young sheet: the terms then changed several-fold
between 0.5 and 1.9 deg (docs/method.md, "The clearance layer").  With the default options
(launched nodes go where the flow puts them, convected ones keep the layer) and without the
layer they agree to 1 % on the paper's lattice.  On 8 rows only the run without the layer
does: the lift of convected nodes is non-smooth too (a strict expected failure).
"""

from __future__ import annotations

import numpy as np
import pytest

import aero
import vlm

AMPLITUDES_DEG = (0.5, 1.9)


def _rate_terms(options, rows=vlm.PAPER_ROWS):
    out = []
    for amp in np.radians(AMPLITUDES_DEG):
        motions = aero.CharacteristicMotions(pitch_amplitude=amp, roll_amplitude=amp)
        t = aero.build_tables(
            vlm.delta_wing(rows=rows),
            np.radians([25.0]),
            np.radians([0.0]),
            aero.SerialExecutor(),
            motions=motions,
            options=options,
            progress=False,
            cache_dir=False,
        )
        out.append(np.array([t.sigma_dot["CN"][0, 0], t.sigma_dot["Cm"][0, 0], t.psi_dot["Cl"][0, 0]]))
    return out


@pytest.mark.parametrize(
    "options",
    [vlm.SolverOptions(), vlm.SolverOptions(scheme=vlm.NumericalScheme(clearance=0.0))],
    ids=["default", "no layer"],
)
def test_rate_terms_are_linear_in_the_amplitude(options):
    small, large = _rate_terms(options)
    # each term against the largest of the three in size, so that a term near zero is not
    # held to a relative tolerance it cannot meet
    np.testing.assert_allclose(small, large, rtol=0.01, atol=0.01 * float(np.max(np.abs(large))))


NO_LAYER = vlm.SolverOptions(scheme=vlm.NumericalScheme(clearance=0.0))


@pytest.mark.parametrize(
    "options",
    [
        pytest.param(
            vlm.SolverOptions(),
            marks=pytest.mark.xfail(
                strict=True,
                reason=(
                    "on 8 rows and more the clearance layer's lift of convected nodes is a non-smooth constraint on the "
                    "oscillating sheet: the terms depend on the amplitude (docs/tables.md, 'Rate terms against the lattice')"
                ),
            ),
        ),
        NO_LAYER,
    ],
    ids=["default", "no layer"],
)
def test_rate_terms_are_linear_in_the_amplitude_on_a_finer_lattice(options):
    """The same check on 8 rows.  Without the layer the discretisation stays linear in the
    amplitude; with it the pitch terms move by several per cent and the near-neutral roll
    damping by much more of itself (docs/results.md, "Characteristic-motion parameters")."""
    small, large = _rate_terms(options, rows=8)
    np.testing.assert_allclose(small, large, rtol=0.01, atol=0.01 * float(np.max(np.abs(large))))
