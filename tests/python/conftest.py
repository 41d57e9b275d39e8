import numpy as np
import pytest

import simpnet


@pytest.fixture(scope="session")
def robot():
    return simpnet.Robot.ur5e()


@pytest.fixture(scope="session")
def table_scene():
    scene = simpnet.Scene()
    scene.add_box([0, 0.6, -0.075], [2.0, 1.2, 0.1], name="table_left")
    scene.add_box([0, -0.6, -0.075], [2.0, 1.2, 0.1], name="table_right")
    return scene


@pytest.fixture
def rng():
    return np.random.default_rng(1234)
