import atexit
import importlib.util
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest

# The computed self-collision pairs are cached on disk: the tests use a folder of their own, not
# the user's ~/.cache/simpnet (set before any robot loads).
_CACHE_DIR = tempfile.mkdtemp(prefix="simpnet-test-cache-")
os.environ["SIMPNET_CACHE_DIR"] = _CACHE_DIR
atexit.register(shutil.rmtree, _CACHE_DIR, True)

import simpnet  # noqa: E402


@pytest.fixture(scope="session")
def repo_module():
    """load(relative_path): a file of this repository outside the package (scripts/, bench/,
    fuzz/), imported as a module named after its stem."""
    root = Path(__file__).resolve().parents[2]

    def load(relative: str):
        path = root / relative
        spec = importlib.util.spec_from_file_location(path.stem, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module

    return load


@pytest.fixture(scope="session")
def data_dir():
    """tests/data."""
    from pathlib import Path

    return Path(__file__).resolve().parents[1] / "data"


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


# A 7-joint test arm (alternating joint frames, cylinder links, a sphere tip): proves nothing is
# tied to the UR5e's 6 joints.
SEVEN_DOF_URDF = """<?xml version="1.0"?>
<robot name="seven">
  <link name="base"><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
""" + "".join(f"""
  <joint name="j{i}" type="revolute"><parent link="{f'l{i - 1}' if i > 1 else 'base'}"/><child link="l{i}"/>
    <origin xyz="0 0 {0.2 if i > 1 else 0.1}" rpy="{1.5708 if i % 2 else 0} 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="1" velocity="1"/></joint>
  <link name="l{i}"><collision><origin xyz="0 0 0.1"/><geometry><cylinder radius="0.03" length="0.15"/></geometry></collision></link>
""" for i in range(1, 8)) + """
  <joint name="tip_joint" type="fixed"><parent link="l7"/><child link="tip"/><origin xyz="0 0 0.1"/></joint>
  <link name="tip"><collision><geometry><sphere radius="0.04"/></geometry></collision></link>
</robot>
"""


@pytest.fixture(scope="session")
def seven_dof_urdf():
    """The URDF text of the 7-joint test arm."""
    return SEVEN_DOF_URDF


@pytest.fixture(scope="session")
def seven_urdf(tmp_path_factory):
    """The 7-joint test arm as a URDF file."""
    path = tmp_path_factory.mktemp("seven") / "seven.urdf"
    path.write_text(SEVEN_DOF_URDF)
    return path
