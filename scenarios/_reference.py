"""Published reference values the scenarios share: the paper's table grid, and the measured
normal force of the AR 1 sharp delta with the suction analogy's."""

from __future__ import annotations

import numpy as np

#: The paper's table grid (Katz & Schiff), deg.
PAPER_SIGMA_DEG = (20.0, 25.0, 30.0)
PAPER_PSI_DEG = (0.0, 5.0, 10.0)
#: Polhamus TN D-3767 Fig. 12 (AR 1 sharp delta): (alpha deg, CL).
EXPERIMENT = ((20.1, 0.708), (25.1, 0.916))
#: The suction analogy's potential and vortex-lift constants for that wing (Polhamus).
KP, KV = 1.293, 3.137


def suction_analogy_cn(alpha):
    """Polhamus's suction analogy: CN = Kp sin(a) cos(a) + Kv sin(a)^2 (normal force)."""
    return KP * np.sin(alpha) * np.cos(alpha) + KV * np.sin(alpha) ** 2
