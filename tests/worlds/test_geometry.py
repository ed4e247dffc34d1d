from __future__ import annotations

import math

import numpy as np

from worlds.geometry2d import (
    corners_in_polygon,
    overlap_depth,
    point_in_polygon,
    rect_corners,
    rectilinear_rectangles,
)

L_SHAPE = ((0.0, 0.0), (4.0, 0.0), (4.0, 2.0), (2.0, 2.0), (2.0, 4.0), (0.0, 4.0))


def test_rect_corners_rotate_about_the_centre() -> None:
    c = rect_corners(1.0, 2.0, 2.0, 1.0, math.pi / 2)  # width now along y
    assert np.allclose(c.min(axis=0), [0.5, 1.0]) and np.allclose(c.max(axis=0), [1.5, 3.0])


def test_overlap_depth_of_axis_aligned_boxes() -> None:
    a = rect_corners(0.0, 0.0, 2.0, 2.0, 0.0)
    assert math.isclose(overlap_depth(a, rect_corners(1.5, 0.0, 2.0, 2.0, 0.0)), 0.5)
    assert overlap_depth(a, rect_corners(2.5, 0.0, 1.0, 1.0, 0.0)) <= 0.0
    # A diamond whose corner reaches 0.1 m into the box along x.
    diamond = rect_corners(1.0 + math.sqrt(0.5) - 0.1, 0.0, 1.0, 1.0, math.pi / 4)
    assert math.isclose(overlap_depth(a, diamond), 0.1, abs_tol=1e-9)


def test_point_in_l_shape() -> None:
    assert point_in_polygon(1.0, 3.0, L_SHAPE)
    assert point_in_polygon(3.0, 1.0, L_SHAPE)
    assert not point_in_polygon(3.0, 3.0, L_SHAPE)  # the notch
    assert point_in_polygon(4.0, 1.0, L_SHAPE)  # on the boundary


def test_rect_across_the_notch_is_not_inside() -> None:
    assert corners_in_polygon(rect_corners(1.0, 1.0, 1.0, 1.0, 0.0), L_SHAPE)
    assert not corners_in_polygon(rect_corners(2.5, 2.5, 1.5, 1.5, 0.0), L_SHAPE)


def test_rectilinear_rectangles_tile_an_l() -> None:
    rects = rectilinear_rectangles(L_SHAPE)
    assert rects == [(0.0, 0.0, 2.0, 4.0), (2.0, 0.0, 4.0, 2.0)]
    assert sum((x1 - x0) * (y1 - y0) for x0, y0, x1, y1 in rects) == 12.0
