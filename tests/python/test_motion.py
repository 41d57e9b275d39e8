import numpy as np
import pytest

import simpnet


def test_wrap_angle():
    assert simpnet.wrap_angle(0.0) == 0.0
    assert simpnet.wrap_angle(np.pi) == pytest.approx(-np.pi)
    assert simpnet.wrap_angle(3 * np.pi / 2) == pytest.approx(-np.pi / 2)
    assert simpnet.wrap_angle(-3 * np.pi / 2) == pytest.approx(np.pi / 2)


def test_path_cost_and_length():
    path = np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 4.0]])
    assert simpnet.path_length(path) == pytest.approx(5.0)
    # Unwrapped (SPEC 5.6): the 4 rad step costs 4, not 4 - 2 pi; cost equals length.
    assert simpnet.path_cost(path) == pytest.approx(5.0)
    direct = np.zeros((2, 6))
    direct[0, 0], direct[1, 0] = -2.48, 2.48  # once scored 2 pi - 4.96
    assert simpnet.path_cost(direct) == pytest.approx(4.96)
    assert simpnet.path_cost(np.zeros((1, 6))) == 0.0
    small = np.array([[0.0, 0.0], [0.3, 0.4]])
    assert simpnet.path_cost(small) == pytest.approx(0.5)


def test_interpolate_path():
    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.25]])
    dense = simpnet.interpolate_path(path, resolution=0.1)
    assert dense.shape == (1 + 10 + 3, 2)
    np.testing.assert_allclose(dense[0], path[0])
    np.testing.assert_allclose(dense[10], path[1])
    np.testing.assert_allclose(dense[-1], path[-1])
    steps = np.linalg.norm(np.diff(dense, axis=0), axis=1)
    assert steps.max() <= 0.1 + 1e-12
    assert simpnet.segment_steps(1.0, 0.05) == 20
    assert simpnet.segment_steps(0.0, 0.05) == 1
    with pytest.raises(ValueError, match="resolution"):
        simpnet.interpolate_path(path, resolution=0)
    with pytest.raises(ValueError, match="path: expected finite"):
        simpnet.path_cost([[0.0, np.nan]])
