"""Robot.from_urdf(srdf=...): MoveIt's disable_collisions; the disk cache of computed pairs."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import simpnet

# links: 0 world (+ base_link, base), 1 shoulder ... 6 wrist_3 (+ ee_link, tool0, the gripper).
FIXTURE_PAIRS = [(0, 1), (0, 2), (1, 2), (2, 3), (3, 4), (3, 5), (4, 5), (4, 6), (5, 6)]


@pytest.fixture(scope="module")
def urdf(data_dir):
    return data_dir / "urdf" / "ur5_robotiq.urdf"


@pytest.fixture(scope="module")
def srdf(data_dir):
    return data_dir / "urdf" / "ur5_robotiq.srdf"


def test_srdf_path_text_and_pathlike_give_the_mapped_pairs(urdf, srdf):
    for given in (srdf, str(srdf), srdf.read_text()):
        robot = simpnet.Robot.from_urdf(urdf, srdf=given)
        assert robot.self_collision_source == "srdf"
        assert robot.self_collision_skip == FIXTURE_PAIRS
    from_string = simpnet.Robot.from_urdf_string(urdf.read_text(), srdf=srdf)
    assert from_string.self_collision_skip == FIXTURE_PAIRS


def test_srdf_decides_what_is_checked(urdf, srdf):
    text = srdf.read_text()
    strict = simpnet.Robot.from_urdf(urdf, srdf=text)
    loose = simpnet.Robot.from_urdf(
        urdf, srdf=text.replace("</robot>", '<disable_default_collisions link="left_finger_tip"/></robot>'))
    assert all((a, 6) in loose.self_collision_skip for a in range(6))
    rng = np.random.default_rng(2)
    q = rng.uniform(strict.lower, strict.upper, size=(3000, 6))
    a = simpnet.CollisionChecker(strict, simpnet.Scene()).is_valid_batch(q)
    b = simpnet.CollisionChecker(loose, simpnet.Scene()).is_valid_batch(q)
    assert not np.any(a & ~b)          # disabling more never invalidates
    assert np.any(b & ~a)              # states folding the gripper onto the arm become valid
    # An SRDF that disables nothing: adjacent links touch at their joints, nothing is valid.
    none = simpnet.Robot.from_urdf(urdf, srdf='<robot name="x"/>')
    assert none.self_collision_skip == []
    assert not simpnet.CollisionChecker(none, simpnet.Scene()).is_valid([0, -1.2, 1.2, -1.57, -1.57, 0])


def test_bad_srdf_is_a_value_error_naming_it(urdf, tmp_path):
    with pytest.raises(ValueError, match="'no_such_link'"):
        simpnet.Robot.from_urdf(urdf, srdf='<robot><disable_collisions link1="tool0" link2="no_such_link"/></robot>')
    with pytest.raises(ValueError, match="link2"):
        simpnet.Robot.from_urdf(urdf, srdf='<robot><disable_collisions link1="tool0"/></robot>')
    with pytest.raises(ValueError, match="srdf"):
        simpnet.Robot.from_urdf(urdf, srdf="<robot><disable_collisions")
    with pytest.raises(ValueError, match="<robot>"):
        simpnet.Robot.from_urdf(urdf, srdf="<launch/>")
    with pytest.raises(FileNotFoundError, match="srdf"):
        simpnet.Robot.from_urdf(urdf, srdf=tmp_path / "missing.srdf")
    with pytest.raises(ValueError, match="srdf"):
        simpnet.Robot.from_urdf(urdf, srdf=3)
    with pytest.raises(ValueError, match="srdf"):
        simpnet.Robot.from_urdf(urdf, srdf="")


# --- the disk cache: a fresh process per load (the in-process robot cache would answer first) ---

_LOAD = """
import sys, simpnet
r = simpnet.Robot.from_urdf(sys.argv[1])
print(r.self_collision_source, r.self_collision_skip)
"""


def _load(urdf, cache_dir, env_name="SIMPNET_CACHE_DIR"):
    env = {k: v for k, v in os.environ.items() if k not in ("SIMPNET_CACHE_DIR", "XDG_CACHE_HOME")}
    env[env_name] = str(cache_dir)
    out = subprocess.run([sys.executable, "-c", _LOAD, str(urdf)], capture_output=True, text=True,
                         env=env, check=True).stdout.split(" ", 1)
    return out[0], out[1].strip()


def test_computed_pairs_are_cached_on_disk_and_a_bad_file_is_rewritten(urdf, tmp_path):
    cache = tmp_path / "cache"
    source, computed = _load(urdf, cache)
    assert source == "computed"
    files = list(cache.iterdir())
    assert len(files) == 1 and files[0].name.startswith("self_collision_")
    good = files[0].read_text()
    assert _load(urdf, cache) == ("cache", computed)
    # Truncated, edited (checksum off) or garbage: recomputed, the same pairs, the file rewritten.
    for bad in (good[: len(good) // 2], good.replace("5 6\n", "4 6\n"), "garbage", ""):
        files[0].write_text(bad)
        assert _load(urdf, cache) == ("computed", computed)
        assert files[0].read_text() == good
    # A file that checks out is what the load uses (it is read, not recomputed).
    assert _load(urdf, cache)[0] == "cache"
    # XDG_CACHE_HOME/simpnet when SIMPNET_CACHE_DIR is not set.
    assert _load(urdf, tmp_path / "xdg", "XDG_CACHE_HOME")[0] == "computed"
    assert len(list((tmp_path / "xdg" / "simpnet").iterdir())) == 1


def test_another_urdf_or_options_is_another_cache_entry(urdf, tmp_path):
    cache = tmp_path / "cache"
    _load(urdf, cache)
    other = tmp_path / "other.urdf"
    other.write_text(urdf.read_text().replace("ur5_robotiq", "ur5_robotiq_copy"))
    assert _load(other, cache)[0] == "computed"
    assert len(list(cache.iterdir())) == 2
