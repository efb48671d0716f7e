"""The planar geometry room: the NumPy hull and margin, and their compiled twins (which the
walker's stability margin runs) agreeing on random point sets, collinear and repeated points
included."""

from __future__ import annotations

import numpy as np
import pytest

from leglab.geometry import convex_hull, polygon_margin
from leglab.geometry._kernel import boundary_margin, insert_point, monotone_chain


def _compiled(points: np.ndarray, q: np.ndarray, tol: float) -> tuple[np.ndarray, float]:
    """The hull (M, 2) and the margin of q as the compiled kernels give them."""
    K = len(points)
    xs, ys = np.empty(K), np.empty(K)
    hx, hy = np.empty(2 * K + 1), np.empty(2 * K + 1)
    n = 0
    for x, y in points:
        n = insert_point(xs, ys, n, float(x), float(y), 1e-12)
    h = monotone_chain(xs, ys, n, hx, hy, tol)
    return np.column_stack([hx[:h], hy[:h]]), boundary_margin(hx, hy, h, float(q[0]), float(q[1]))


def _point_sets(seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    sets = []
    for K in (1, 2, 3, 4, 5, 8, 12, 30):
        sets.append(rng.uniform(-1, 1, (K, 2)))
        grid = rng.integers(-2, 3, (K, 2)).astype(float)  # on a grid: many collinear and repeated points
        sets.append(grid)
        t = rng.uniform(0, 1, K)
        sets.append(np.column_stack([0.3 + 2 * t, -0.1 + t]))  # all on one line
        p = rng.uniform(-1, 1, (K, 2))
        sets.append(np.vstack([p, p[: max(1, K // 2)]]))  # repeated points
    return sets


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_compiled_hull_and_margin_agree_with_numpy(seed):
    rng = np.random.default_rng(100 + seed)
    for pts in _point_sets(seed):
        for q in (rng.uniform(-1.5, 1.5, 2), pts.mean(axis=0), pts[0]):
            hull, margin = _compiled(pts, q, 1e-18)
            want = convex_hull(pts, tol=1e-18)
            np.testing.assert_array_equal(hull, want)
            assert margin == polygon_margin(want, q)


def test_hull_is_counter_clockwise_without_collinear_or_repeated_vertices():
    square = [[0, 0], [2, 0], [2, 1], [0, 1]]
    pts = np.vstack([square, [[1, 0], [2, 0.5], [1, 0.5], [0, 0]]])
    hull = convex_hull(pts)
    assert hull.tolist() == [[0, 0], [2, 0], [2, 1], [0, 1]]
    x, y = hull[:, 0], hull[:, 1]
    assert 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) == pytest.approx(2.0)
    assert convex_hull([[0, 0], [1, 1], [2, 2], [1, 1]]).tolist() == [[0, 0], [2, 2]]
    assert convex_hull([[1, 1], [1, 1]]).tolist() == [[1, 1]]
    assert convex_hull(np.empty((0, 2))).shape == (0, 2)


def test_relative_tolerance_drops_a_nearly_collinear_vertex():
    pts = [[0, 0], [1, -1e-12], [2, 0], [1, 1]]
    assert len(convex_hull(pts)) == 4
    assert convex_hull(pts, rel_tol=1e-9).tolist() == [[0, 0], [2, 0], [1, 1]]


def test_polygon_margin_signs_and_distances():
    sq = convex_hull([[0, 0], [2, 0], [2, 2], [0, 2]])
    assert polygon_margin(sq, [1, 0.5]) == 0.5
    assert polygon_margin(sq, [3, 1]) == -1.0
    assert polygon_margin(sq, [1, 2]) == 0.0
    assert polygon_margin([[0, 0], [2, 0]], [1, 1]) == -1.0  # a segment: never inside
    assert polygon_margin([[1, 1]], [1, 4]) == -3.0
    assert polygon_margin(np.empty((0, 2)), [0, 0]) == -np.inf


def test_the_stability_margin_is_the_polygon_margin_of_the_feet_down():
    from leglab.walker.quasistatic import support_margin

    rng = np.random.default_rng(7)
    px, py = rng.uniform(-1, 1, (50, 6)), rng.uniform(-1, 1, (50, 6))
    contact = rng.uniform(size=(50, 6)) < 0.6
    qx, qy = rng.uniform(-1, 1, 50), rng.uniform(-1, 1, 50)
    got = support_margin(px, py, contact, qx, qy)
    for m in range(50):
        pts = np.column_stack([px[m, contact[m]], py[m, contact[m]]])
        assert got[m] == polygon_margin(convex_hull(pts, tol=1e-18), [qx[m], qy[m]])
