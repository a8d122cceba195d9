"""Support polygons: the hull and a point's distance outside it."""

import numpy as np

from strider_plan.polygon import convex_hull, outside_distance


def test_hull_is_counter_clockwise_and_drops_inner_points():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5], [0.2, 0.7]])
    hull = convex_hull(pts)
    assert len(hull) == 4
    x, y = hull[:, 0], hull[:, 1]
    assert 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0.0  # positive area: counter-clockwise


def test_outside_distance_is_zero_inside_and_the_edge_distance_outside():
    hull = convex_hull(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]))
    assert outside_distance(hull, np.array([0.5, 0.5])) == 0.0
    assert np.isclose(outside_distance(hull, np.array([1.3, 0.5])), 0.3)
    assert np.isclose(outside_distance(hull, np.array([0.5, -0.2])), 0.2)
