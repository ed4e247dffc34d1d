"""Property tests for the one world <-> cell conversion (GridSpec) and its sub-grids."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from finder.mapping.grid import GridSpec

specs = st.builds(
    GridSpec,
    st.floats(-50, 50),
    st.floats(-50, 50),
    st.sampled_from([0.02, 0.05, 0.1, 0.25]),
    st.integers(1, 500),
    st.integers(1, 500),
)


@given(specs, st.data())
def test_cell_centres_map_back_to_their_cell(spec: GridSpec, data: st.DataObject) -> None:
    r = data.draw(st.integers(0, spec.height_cells - 1))
    c = data.draw(st.integers(0, spec.width_cells - 1))
    x, y = spec.cell_to_world(r, c)
    assert spec.world_to_cell(x, y) == (r, c)
    assert spec.contains_world(x, y)


@given(specs, st.floats(0, 1), st.floats(0, 1))
def test_a_point_lies_inside_the_bounds_of_its_cell(spec: GridSpec, fx: float, fy: float) -> None:
    x = spec.origin_x_m + fx * (spec.max_x_m - spec.origin_x_m)
    y = spec.origin_y_m + fy * (spec.max_y_m - spec.origin_y_m)
    r, c = spec.world_to_cell(x, y)
    cx, cy = spec.cell_to_world(r, c)
    half = spec.resolution_m / 2 + 1e-9 * max(1.0, abs(x), abs(y))
    assert abs(x - cx) <= half and abs(y - cy) <= half


@given(specs, st.data())
def test_subgrid_cells_are_the_parent_cells(spec: GridSpec, data: st.DataObject) -> None:
    r0 = data.draw(st.integers(0, spec.height_cells - 1))
    c0 = data.draw(st.integers(0, spec.width_cells - 1))
    sub = spec.subgrid(r0, c0, spec.height_cells - r0, spec.width_cells - c0)
    r = data.draw(st.integers(0, sub.height_cells - 1))
    c = data.draw(st.integers(0, sub.width_cells - 1))
    np.testing.assert_allclose(sub.cell_to_world(r, c), spec.cell_to_world(r + r0, c + c0), atol=1e-9)
