"""Biot-Savart kernels against closed forms, and their determinism."""

import numpy as np
import pytest

from vlm import kernels


def test_finite_segment_matches_the_closed_form():
    """Straight segment on the z axis from z = -1 to z = 2, point at distance h on the x axis.

    Biot-Savart closed form (e.g. Katz & Plotkin eq. 2.68): |u| = Gamma / (4 pi h)
    (cos t1 - cos t2), t the angles between the segment and the lines to its ends, direction
    l x r = +y for a segment along +z and a point on +x.
    """
    h, gamma = 0.7, 2.3
    a, b = np.array([[0.0, 0.0, -1.0]]), np.array([[0.0, 0.0, 2.0]])
    p = np.array([[h, 0.0, 0.0]])
    cos1 = 1.0 / np.hypot(1.0, h)
    cos2 = -2.0 / np.hypot(2.0, h)
    expected = gamma / (4 * np.pi * h) * (cos1 - cos2)
    out = np.zeros((1, 3))
    kernels.add_velocity(p, a, b, np.array([gamma]), 0.0, out)
    np.testing.assert_allclose(out[0], [0.0, expected, 0.0], rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("core", [0.0, 0.1, 0.5])
def test_long_segment_gives_the_scully_swirl(core):
    """A very long segment is an infinite line: swirl Gamma h / (2 pi (h^2 + core^2))."""
    h, gamma = 0.3, 1.0
    a, b = np.array([[0.0, 0.0, -1e5]]), np.array([[0.0, 0.0, 1e5]])
    out = np.zeros((1, 3))
    kernels.add_velocity(np.array([[h, 0.0, 0.0]]), a, b, np.array([gamma]), core, out)
    np.testing.assert_allclose(out[0, 1], gamma * h / (2 * np.pi * (h * h + core * core)), rtol=1e-8)


def test_points_on_a_segment_or_its_ends_get_no_velocity_from_it():
    a, b = np.array([[0.0, 0.0, 0.0]]), np.array([[1.0, 0.0, 0.0]])
    pts = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.0, 0.0], [2.0, 0.0, 0.0]])
    out = np.zeros((4, 3))
    kernels.add_velocity(pts, a, b, np.array([1.0]), 0.0, out)
    assert np.all(out == 0.0)


def _random_segments(rng, n_targets, n_segments, zero_every):
    """Random targets and segments (lengths about 0.3), every ``zero_every``-th of zero circulation."""
    t = rng.normal(size=(n_targets, 3))
    a = rng.normal(size=(n_segments, 3))
    b = a + 0.3 * rng.normal(size=(n_segments, 3))
    g = rng.normal(size=n_segments)
    g[::zero_every] = 0.0
    return t, a, b, g


def test_hot_kernel_agrees_with_the_reference_law_and_is_thread_count_independent():
    """The vectorised kernel equals the per-pair reference law to round-off; serial and
    threaded kernels give bitwise identical sums (each target's sum on one thread)."""
    rng = np.random.default_rng(3)
    t, a, b, g = _random_segments(rng, 300, 700, zero_every=5)
    for core in (0.0, 0.05):
        ref = np.einsum("pmk,m->pk", kernels.unit_velocities(t, a, b, core), g)
        args = kernels.soa_args(t, a, b, g, core)
        serial, threaded = np.zeros_like(t), np.zeros_like(t)
        kernels._velocity_serial(*args, serial)
        kernels._velocity_parallel(*args, threaded)
        np.testing.assert_allclose(serial, ref, rtol=1e-11, atol=1e-13)
        assert np.array_equal(serial, threaded)


def test_single_precision_kernel_is_within_its_stated_error():
    """``add_velocity(single=True)`` sums in float32: within ``SINGLE_PRECISION_ERROR`` of the
    float64 sum (as a fraction of the largest velocity), with and without a core and with
    10,000 segments (a 20-row wake's size), and still thread-count independent."""
    rng = np.random.default_rng(11)
    t, a, b, g = _random_segments(rng, 200, 10_000, zero_every=7)
    for core in (0.0, 0.05):
        double, single = np.zeros_like(t), np.zeros_like(t)
        kernels.add_velocity(t, a, b, g, core, double)
        kernels.add_velocity(t, a, b, g, core, single, single=True)
        err = np.max(np.abs(single - double)) / np.max(np.abs(double))
        assert 1e-9 < err < kernels.SINGLE_PRECISION_ERROR  # really single, and within its bound
        args = kernels.soa_args(t, a, b, g, core, np.float32)
        serial, threaded = np.zeros_like(t), np.zeros_like(t)
        kernels._velocity_serial(*args, serial)
        kernels._velocity_parallel(*args, threaded)
        assert np.array_equal(serial, threaded)


def test_per_segment_cores_are_each_segments_own():
    """A core radius per segment (NumericalScheme.shed_core: the core grows with the age of the
    vorticity) gives the sum of each segment's law with its own core, zero-circulation
    segments dropped together with their cores; for each segment the Scully swirl of a long
    line, Gamma h / (2 pi (h^2 + core^2)), checks the pairing of segment and core."""
    rng = np.random.default_rng(5)
    t, a, b, g = _random_segments(rng, 40, 90, zero_every=4)
    cores = rng.uniform(0.0, 0.2, size=90)
    out = np.zeros_like(t)
    kernels.add_velocity(t, a, b, g, cores, out)
    ref = sum(kernels.unit_velocities(t, a[m : m + 1], b[m : m + 1], cores[m])[:, 0] * g[m] for m in range(90))
    np.testing.assert_allclose(out, ref, rtol=1e-11, atol=1e-13)

    h = 0.3
    lines_a = np.array([[0.0, 0.0, -1e5], [0.0, 0.0, -1e5]])
    lines_b = -lines_a
    for c1, c2 in ((0.1, 0.5), (0.5, 0.1)):
        out = np.zeros((1, 3))
        kernels.add_velocity(np.array([[h, 0.0, 0.0]]), lines_a, lines_b, np.array([0.0, 1.0]), np.array([c1, c2]), out)
        np.testing.assert_allclose(out[0, 1], h / (2 * np.pi * (h * h + c2 * c2)), rtol=1e-8)


def test_packed_lattice_segments_are_the_segments_of_the_wake_and_the_bound_lattice():
    """pack_lattice_segments + add_packed_velocity give the sum over the same segments written
    out one by one (cross, streamwise, bound; zero circulations skipped) to round-off."""
    rng = np.random.default_rng(3)
    n_rows, n_q = 4, 5
    sep_a, sep_b = np.arange(4), np.arange(1, 5)
    wake = rng.normal(size=(n_rows + 2, n_q, 3))
    cross, stream = rng.normal(size=(n_rows, 4)), rng.normal(size=(n_rows, n_q))
    cross[1, 2] = stream[0, 3] = 0.0
    cross_core, stream_core = rng.uniform(0.05, 0.2, n_rows * 4), rng.uniform(0.05, 0.2, n_rows * n_q)
    bound_a, bound_b, bound_g = rng.normal(size=(3, 3)), rng.normal(size=(3, 3)), rng.normal(size=3)
    a, b, g, c = [], [], [], []
    for r in range(n_rows):
        for s in range(4):
            (
                a.append(wake[r + 1, sep_a[s]]),
                b.append(wake[r + 1, sep_b[s]]),
                g.append(cross[r, s]),
                c.append(cross_core[r * 4 + s]),
            )
    for r in range(n_rows):
        for q in range(n_q):
            a.append(wake[r, q]), b.append(wake[r + 1, q]), g.append(stream[r, q]), c.append(stream_core[r * n_q + q])
    a, b, g, c = (
        np.array(a + list(bound_a)),
        np.array(b + list(bound_b)),
        np.array(g + list(bound_g)),
        np.array(c + [0.07] * 3),
    )
    targets = rng.normal(size=(6, 3))
    expected = np.zeros((6, 3))
    kernels.add_velocity(targets, a, b, g, c, expected)
    packed = np.zeros((9, g.size))
    k = kernels.pack_lattice_segments(
        wake, n_rows, sep_a, sep_b, cross, stream, cross_core, stream_core, bound_a, bound_b, bound_g, 0.07, packed
    )
    assert k == g.size - 2
    out = np.zeros((6, 3))
    kernels.add_packed_velocity(targets, packed, k, out)
    np.testing.assert_allclose(out, expected, rtol=1e-13, atol=1e-15)
