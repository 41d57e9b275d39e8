"""Bad input at every public entry point: one table row per case, each must raise the documented
exception (ValueError, or FileNotFoundError for a missing file) with a message that names the
argument and what was expected. Outcomes that are statuses (an end in collision or out of
bounds) are checked as statuses, and inputs that are merely unusual (an empty scene) must work.

Files (scene JSON, query sets, suites, shards, manifests, URDF, sampler files) are covered for
truncation, wrong type, wrong version and hostile sizes; test_fuzz.py mutates them at random.
"""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

import simpnet
from simpnet import _core, neural, workspaces
from simpnet.data import load_manifest, read_shard
from simpnet.data import shards as shard_io

NAN, INF = float("nan"), float("inf")
Q0 = np.array([0.0, -1.2, 1.2, -1.57, -1.57, 0.0])
Q1 = np.array([0.5, -1.2, 1.2, -1.57, -1.57, 0.0])

# A two-joint robot, formatted per case: {jt} joint type, {axis}, {lo}/{hi} limits, {geom}.
URDF = """<robot name="two">
 <link name="base"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
 <link name="l1"><collision><origin xyz="0 0 0.1"/><geometry>{geom}</geometry></collision></link>
 <link name="l2"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
 <joint name="j1" type="{jt}"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/>
  <axis xyz="{axis}"/><limit lower="{lo}" upper="{hi}" effort="1" velocity="1"/></joint>
 <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.2"/>
  <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"""


def structure(joints: str, links: str = "") -> str:
    """A URDF of links root, a, b, c (+ `links`) and `joints`."""
    return f'<robot name="s"><link name="root"/><link name="a"/><link name="b"/><link name="c"/>{links}{joints}</robot>'


def joint(name: str, parent: str, child: str) -> str:
    return (f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
            '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')


chain = joint("ra", "root", "a") + joint("ab", "a", "b") + joint("bc", "b", "c")


def urdf(**kw: str) -> str:
    fields = {"jt": "revolute", "axis": "0 0 1", "lo": "-1", "hi": "1",
              "geom": '<cylinder radius="0.05" length="0.2"/>'}
    fields.update(kw)
    return URDF.format(**fields)


class Ctx:
    """Objects the cases act on, built once per module."""

    def __init__(self, tmp: Path):
        self.tmp = tmp
        self.robot = simpnet.Robot.ur5e()
        self.scene = simpnet.Scene()
        self.scene.add_box([0.0, 0.0, -0.075], [2.0, 2.0, 0.1], name="floor")
        self.checker = simpnet.CollisionChecker(self.robot, self.scene)
        self.empty = simpnet.CollisionChecker(self.robot, simpnet.Scene())

    def file(self, name: str, content: str | bytes) -> Path:
        path = self.tmp / name
        if isinstance(content, str):
            path.write_text(content, encoding="utf-8")
        else:
            path.write_bytes(content)
        return path


@pytest.fixture(scope="module")
def ctx(tmp_path_factory):
    return Ctx(tmp_path_factory.mktemp("bad_input"))


def plan(c: Ctx, start=Q0, goal=Q1, planner="rrt-connect", **kw):
    kw.setdefault("time_limit", 1.0)
    return simpnet.plan(start, goal, c.checker, planner, **kw)


def scene_dict(**ob):
    return {"format": "simpnet.scene", "version": 1, "obstacles": [ob]}


def npz(**arrays) -> bytes:
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    return buffer.getvalue()


def good_shard(**override) -> dict:
    arrays = {"waypoints": np.zeros((4, 6)), "offsets": np.array([0, 2, 4]),
              "queries": np.zeros((2, 2, 6)), "attempted": np.int64(2), "boxes": np.zeros((1, 6)),
              "scene": np.array("{}"), "meta": np.array(json.dumps({"version": shard_io.SHARD_VERSION}))}
    arrays.update(override)
    return arrays


def hostile_npz() -> bytes:
    """An .npz whose `waypoints` header declares 10**12 x 6 doubles (48 TB) over a few bytes."""
    header = {"descr": "<f8", "fortran_order": False, "shape": (10**12, 6)}
    member = io.BytesIO()
    np.lib.format.write_array_header_1_0(member, header)
    member.write(b"\0" * 64)
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as z:
        z.writestr("waypoints.npy", member.getvalue())
        for name, array in good_shard().items():
            if name != "waypoints":
                item = io.BytesIO()
                np.lib.format.write_array(item, np.asanyarray(array))
                z.writestr(f"{name}.npy", item.getvalue())
    return buffer.getvalue()


def query_set_dict(c: Ctx) -> dict:
    return {"format": workspaces.QUERY_SET_FORMAT, "version": workspaces.QUERY_SET_VERSION,
            "family": "simple", "seed": 0, "robot": "ur5e", "dof": 6, "query_seed": 1,
            "resolution": 0.05, "scene": simpnet.Scene().to_dict(),
            "queries": [[Q0.tolist(), Q1.tolist()]], "hard": [False]}


def with_(d: dict, **kw) -> dict:
    return {**d, **kw}


# (id, call(ctx), exception, message regex). The message must name the argument.
CASES = [
    # ---- Robot loading
    ("urdf-missing-file", lambda c: simpnet.Robot.from_urdf(c.tmp / "nope.urdf"), FileNotFoundError, "urdf"),
    ("urdf-empty", lambda c: simpnet.Robot.from_urdf_string(""), ValueError, "malformed URDF"),
    ("urdf-not-xml", lambda c: simpnet.Robot.from_urdf_string("hello"), ValueError, "malformed URDF"),
    ("urdf-truncated", lambda c: simpnet.Robot.from_urdf_string(urdf()[:200]), ValueError, "malformed URDF"),
    ("urdf-wrong-root", lambda c: simpnet.Robot.from_urdf_string("<scene/>"), ValueError, "malformed URDF"),
    ("urdf-file-truncated", lambda c: simpnet.Robot.from_urdf(c.file("t.urdf", urdf()[:300])), ValueError,
     "t.urdf: malformed"),
    ("urdf-mesh", lambda c: simpnet.Robot.from_urdf_string(urdf(geom='<mesh filename="a.stl"/>')), ValueError,
     "link 'l1'.*'a.stl'.*base_dir"),
    ("urdf-zero-box", lambda c: simpnet.Robot.from_urdf_string(urdf(geom='<box size="0 0.1 0.1"/>')), ValueError,
     "non-positive size"),
    ("urdf-negative-radius", lambda c: simpnet.Robot.from_urdf_string(
        urdf(geom='<cylinder radius="-0.05" length="0.2"/>')), ValueError, "non-positive size|malformed"),
    ("urdf-zero-axis", lambda c: simpnet.Robot.from_urdf_string(urdf(axis="0 0 0")), ValueError, "axis"),
    ("urdf-nan-limit", lambda c: simpnet.Robot.from_urdf_string(urdf(lo="nan")), ValueError, "malformed"),
    ("urdf-inverted-limits", lambda c: simpnet.Robot.from_urdf_string(urdf(lo="1", hi="-1")), ValueError,
     "lower >= upper"),
    ("urdf-hostile-limits", lambda c: simpnet.Robot.from_urdf_string(urdf(jt="prismatic", lo="-1e308", hi="1e308")),
     ValueError, "too far apart"),
    ("urdf-huge-box", lambda c: simpnet.Robot.from_urdf_string(urdf(geom='<box size="1e7 1 1"/>')), ValueError,
     "larger or farther than 1e6 m"),
    ("urdf-far-origin", lambda c: simpnet.Robot.from_urdf_string(
        urdf().replace('<origin xyz="0 0 0.1"/>\n  <axis', '<origin xyz="1e300 0 0.1"/>\n  <axis')), ValueError,
     "origin farther than 1e6 m"),
    ("urdf-no-movable-joint", lambda c: simpnet.Robot.from_urdf_string(urdf(jt="fixed"), tip_link="l1"),
     ValueError, "no movable joint"),
    ("urdf-unknown-base", lambda c: simpnet.Robot.from_urdf_string(urdf(), base_link="nope"), ValueError,
     "base_link: no link named 'nope'"),
    ("urdf-unknown-tip", lambda c: simpnet.Robot.from_urdf_string(urdf(), tip_link="nope"), ValueError,
     "tip_link: no link named 'nope'"),
    ("urdf-tip-above-base", lambda c: simpnet.Robot.from_urdf_string(urdf(), base_link="l2", tip_link="base"),
     ValueError, "tip_link: 'base' is not below"),
    # ---- URDF structure (issue 17): refused naming the offence, never a crash or a hang
    ("urdf-two-parents", lambda c: simpnet.Robot.from_urdf_string(structure(chain + joint("ca", "c", "a"))),
     ValueError, "link 'a' is the child of two joints, 'ra' and 'ca'"),
    ("urdf-two-parents-tip", lambda c: simpnet.Robot.from_urdf_string(structure(chain + joint("ca", "c", "a")),
                                                                      tip_link="c"),
     ValueError, "link 'a' is the child of two joints"),
    ("urdf-loop", lambda c: simpnet.Robot.from_urdf_string(structure(
        joint("ab", "a", "b") + joint("bc", "b", "c") + joint("ca", "c", "a"))),
     ValueError, r"kinematic loop through links a -> b -> c -> a \(joint 'ca' closes it\)"),
    ("urdf-dangling-child", lambda c: simpnet.Robot.from_urdf_string(structure(chain + joint("cd", "c", "d"))),
     ValueError, "joint 'cd' names child link 'd', which does not exist"),
    ("urdf-dangling-parent", lambda c: simpnet.Robot.from_urdf_string(structure(joint("xa", "x", "a") + chain)),
     ValueError, "joint 'xa' names parent link 'x', which does not exist"),
    ("urdf-duplicate-link", lambda c: simpnet.Robot.from_urdf_string(structure(chain, '<link name="b"/>')),
     ValueError, "two links are named 'b'"),
    ("urdf-duplicate-joint", lambda c: simpnet.Robot.from_urdf_string(
        structure(chain + joint("ab", "c", "d"), '<link name="d"/>')), ValueError, "two joints are named 'ab'"),
    ("urdf-two-roots", lambda c: simpnet.Robot.from_urdf_string(structure(joint("ra", "root", "a"))),
     ValueError, "both have no parent joint; a URDF has one root link"),
    ("urdf-floating", lambda c: simpnet.Robot.from_urdf_string(urdf(jt="floating")), ValueError,
     "joint 'j1' is floating; expected revolute, continuous, prismatic or fixed"),
    ("urdf-planar", lambda c: simpnet.Robot.from_urdf_string(urdf(jt="planar")), ValueError, "joint 'j1' is planar"),
    ("urdf-floating-ur5e", lambda c: simpnet.Robot.from_urdf_string(
        Path(c.robot.urdf_path).read_text().replace('"shoulder_pan_joint" type="revolute"',
                                                    '"shoulder_pan_joint" type="floating"')),
     ValueError, "joint 'shoulder_pan_joint' is floating"),
    ("urdf-no-joints", lambda c: simpnet.Robot.from_urdf_string('<robot name="one"><link name="a"/></robot>'),
     ValueError, "the URDF has no joints; a robot needs at least one revolute, continuous or prismatic joint"),
    ("urdf-base-not-str", lambda c: simpnet.Robot.from_urdf_string(urdf(), base_link=3), ValueError,
     "base_link: expected a string"),
    ("urdf-samples-negative", lambda c: simpnet.Robot.from_urdf_string(urdf(), self_collision_samples=-1),
     ValueError, "self_collision.samples"),
    # ---- Robot methods: joint counts, shapes, dtypes, NaN/inf
    ("fk-short", lambda c: c.robot.joint_positions(np.zeros(5)), ValueError, r"q: expected shape \(6,\)"),
    ("fk-long", lambda c: c.robot.joint_positions(np.zeros(7)), ValueError, r"q: expected shape \(6,\), got \(7,\)"),
    ("fk-2d", lambda c: c.robot.joint_positions(np.zeros((1, 6))), ValueError, r"q: expected shape \(6,\)"),
    ("fk-nan", lambda c: c.robot.joint_positions([NAN, 0, 0, 0, 0, 0]), ValueError, "q: expected finite"),
    ("fk-inf", lambda c: c.robot.joint_positions([INF, 0, 0, 0, 0, 0]), ValueError, "q: expected finite"),
    ("fk-str", lambda c: c.robot.joint_positions(["a"] * 6), ValueError, "q: expected an array of numbers"),
    ("fk-none", lambda c: c.robot.joint_positions(None), ValueError, "q: expected an array of numbers, got None"),
    ("fk-object", lambda c: c.robot.joint_positions([{}, 0, 0, 0, 0, 0]), ValueError, "q: expected an array"),
    ("fk-ragged", lambda c: c.robot.joint_positions([[0, 0], [0]]), ValueError, "q: expected an array"),
    ("fk-batch-1d", lambda c: c.robot.joint_positions_batch(np.zeros(6)), ValueError, r"q: expected shape \(N, 6\)"),
    ("fk-batch-cols", lambda c: c.robot.joint_positions_batch(np.zeros((3, 5))), ValueError, r"q: expected shape \(N, 6\)"),
    ("fk-batch-nan", lambda c: c.robot.joint_positions_batch(np.full((2, 6), NAN)), ValueError, "q: expected finite"),
    ("ee-short", lambda c: c.robot.ee_position(np.zeros(3)), ValueError, "q: expected shape"),
    ("frames-nan", lambda c: c.robot.link_frames(np.full(6, NAN)), ValueError, "q: expected finite"),
    ("in-bounds-short", lambda c: c.robot.in_bounds(np.zeros(2)), ValueError, "q: expected shape"),
    ("set-bounds-huge", lambda c: simpnet.Robot.ur5e().set_bounds(np.full(6, -1e300), np.full(6, 1e300)),
     ValueError, r"lower, upper: expected bounds within \+-1000"),
    ("set-bounds-inverted", lambda c: simpnet.Robot.ur5e().set_bounds(np.ones(6), np.zeros(6)), ValueError,
     "lower, upper: expected lower < upper"),
    ("set-bounds-shape", lambda c: simpnet.Robot.ur5e().set_bounds(np.zeros(5), np.ones(6)), ValueError, "lower: expected shape"),
    ("set-bounds-nan", lambda c: simpnet.Robot.ur5e().set_bounds(np.zeros(6), np.full(6, NAN)), ValueError,
     "upper: expected finite"),
    # ---- Scene: zero-size or negative boxes, NaN, quaternions, names
    ("box-zero", lambda c: simpnet.Scene().add_box([0, 0, 0], [0, 1, 1]), ValueError, "size: expected 3 finite full extents > 0"),
    ("box-negative", lambda c: simpnet.Scene().add_box([0, 0, 0], [1, -1, 1]), ValueError, "size: expected"),
    ("box-inf-size", lambda c: simpnet.Scene().add_box([0, 0, 0], [1, INF, 1]), ValueError, "size: expected finite"),
    ("box-nan-center", lambda c: simpnet.Scene().add_box([0, NAN, 0], [1, 1, 1]), ValueError, "center: expected finite"),
    ("box-center-shape", lambda c: simpnet.Scene().add_box([0, 0], [1, 1, 1]), ValueError, r"center: expected shape \(3,\)"),
    ("box-size-str", lambda c: simpnet.Scene().add_box([0, 0, 0], "big"), ValueError, "size: expected an array of numbers"),
    ("box-quat-zero", lambda c: simpnet.Scene().add_box([0, 0, 0], [1, 1, 1], [0, 0, 0, 0]), ValueError,
     "quat_xyzw: expected a finite, non-zero"),
    ("box-quat-nan", lambda c: simpnet.Scene().add_box([0, 0, 0], [1, 1, 1], [0, 0, NAN, 1]), ValueError, "quat_xyzw: expected finite"),
    ("box-quat-shape", lambda c: simpnet.Scene().add_box([0, 0, 0], [1, 1, 1], [0, 0, 1]), ValueError, r"quat_xyzw: expected shape \(4,\)"),
    ("box-name-int", lambda c: simpnet.Scene().add_box([0, 0, 0], [1, 1, 1], name=5), ValueError, "name: expected a string"),
    ("box-hostile-size", lambda c: simpnet.Scene().add_box([0, 0, 0], [1.6e11, 1, 1]), ValueError, "size: expected .* <= 1e6 m"),
    ("box-hostile-center", lambda c: simpnet.Scene().add_box([-2.25e157, 0, 0], [1, 1, 1]), ValueError,
     "center: expected 3 finite values within 1e6 m"),
    ("sphere-hostile-radius", lambda c: simpnet.Scene().add_sphere([0, 0, 0], 1.38e306), ValueError, "radius: expected .* <= 1e6 m"),
    ("cylinder-zero-radius", lambda c: simpnet.Scene().add_cylinder([0, 0, 0], 0.0, 1.0), ValueError, "radius: expected a finite value > 0"),
    ("cylinder-negative-length", lambda c: simpnet.Scene().add_cylinder([0, 0, 0], 0.1, -1.0), ValueError, "length: expected a finite value > 0"),
    ("cylinder-nan-length", lambda c: simpnet.Scene().add_cylinder([0, 0, 0], 0.1, NAN), ValueError, "length: expected a finite value > 0"),
    ("cylinder-radius-str", lambda c: simpnet.Scene().add_cylinder([0, 0, 0], "r", 1.0), ValueError, "radius: expected a number"),
    ("sphere-inf", lambda c: simpnet.Scene().add_sphere([0, 0, 0], INF), ValueError, "radius: expected a finite value > 0"),
    ("sphere-negative", lambda c: simpnet.Scene().add_sphere([0, 0, 0], -0.1), ValueError, "radius: expected a finite value > 0"),
    ("sphere-radius-none", lambda c: simpnet.Scene().add_sphere([0, 0, 0], None), ValueError, "radius: expected a number"),
    ("sphere-radius-array", lambda c: simpnet.Scene().add_sphere([0, 0, 0], np.ones(2)), ValueError, "radius: expected a number"),
    ("sphere-radius-bool", lambda c: simpnet.Scene().add_sphere([0, 0, 0], True), ValueError, "radius: expected a number"),
    # ---- Checker: joint counts, NaN, resolutions <= 0
    ("valid-short", lambda c: c.checker.is_valid(np.zeros(5)), ValueError, r"q: expected shape \(6,\)"),
    ("valid-nan", lambda c: c.checker.is_valid(np.full(6, NAN)), ValueError, "q: expected finite"),
    ("valid-batch-1d", lambda c: c.checker.is_valid_batch(np.zeros(6)), ValueError, r"q: expected shape \(N, 6\)"),
    ("valid-batch-cols", lambda c: c.checker.is_valid_batch(np.zeros((2, 7))), ValueError, r"q: expected shape \(N, 6\)"),
    ("valid-batch-inf", lambda c: c.checker.is_valid_batch(np.full((2, 6), -INF)), ValueError, "q: expected finite"),
    ("scene-free-short", lambda c: c.checker.is_collision_free_with_scene(np.zeros(1)), ValueError, "q: expected shape"),
    ("self-free-nan", lambda c: c.checker.is_self_collision_free(np.full(6, NAN)), ValueError, "q: expected finite"),
    ("motion-q0-short", lambda c: c.checker.check_motion(np.zeros(5), Q1), ValueError, "q0: expected shape"),
    ("motion-q1-nan", lambda c: c.checker.check_motion(Q0, np.full(6, NAN)), ValueError, "q1: expected finite"),
    ("motion-resolution-zero", lambda c: c.checker.check_motion(Q0, Q1, 0.0), ValueError, "resolution: expected a finite value >= 0.0001 rad"),
    ("motion-resolution-negative", lambda c: c.checker.check_motion(Q0, Q1, -0.1), ValueError, "resolution: expected a finite value >= 0.0001 rad"),
    ("motion-resolution-nan", lambda c: c.checker.check_motion(Q0, Q1, NAN), ValueError, "resolution: expected a finite value >= 0.0001 rad"),
    ("motion-resolution-inf", lambda c: c.checker.check_motion(Q0, Q1, INF), ValueError, "resolution: expected a finite value >= 0.0001 rad"),
    ("motion-resolution-tiny", lambda c: c.checker.check_motion(Q0, Q1, 1e-300), ValueError, "resolution: expected a finite value >= 0.0001 rad, got 1e-300"),
    ("motion-resolution-str", lambda c: c.checker.check_motion(Q0, Q1, "fine"), ValueError, "resolution: expected a number"),
    ("path-empty", lambda c: c.checker.check_path(np.zeros((0, 6))), ValueError, r"path: expected shape \(N >= 1, 6\)"),
    ("path-1d", lambda c: c.checker.check_path(Q0), ValueError, r"path: expected shape \(N >= 1, 6\)"),
    ("path-cols", lambda c: c.checker.check_path(np.zeros((3, 5))), ValueError, r"path: expected shape"),
    ("path-nan", lambda c: c.checker.check_path(np.stack([Q0, np.full(6, NAN)])), ValueError, "path: expected finite"),
    ("path-resolution-zero", lambda c: c.checker.check_path(np.stack([Q0, Q1]), 0), ValueError, "resolution: expected a finite value >= 0.0001 rad"),
    ("first-invalid-resolution", lambda c: c.checker.first_invalid_segment(np.stack([Q0, Q1]), -1), ValueError, "resolution"),
    ("checker-args", lambda c: simpnet.CollisionChecker(None, c.scene), TypeError, "robot: simpnet._core.Robot"),
    # ---- Motion helpers
    ("cost-empty", lambda c: simpnet.path_cost(np.zeros((0, 6))), ValueError, r"path: expected shape \(N >= 1, M\)"),
    ("length-nan", lambda c: simpnet.path_length(np.array([[NAN]])), ValueError, "path: expected finite"),
    ("interpolate-resolution-zero", lambda c: simpnet.interpolate_path(np.zeros((2, 6)), 0.0), ValueError,
     "resolution: expected a finite value >= 0.0001 rad"),
    ("interpolate-hostile", lambda c: simpnet.interpolate_path(np.array([[0.0], [1e6]]), 1e-4), ValueError,
     "resolution: 0.0001 needs more than"),
    ("segment-steps-nan", lambda c: simpnet.segment_steps(NAN, 0.05), ValueError, "length: expected a finite value >= 0"),
    ("segment-steps-negative", lambda c: simpnet.segment_steps(-1.0, 0.05), ValueError, "length: expected"),
    ("segment-steps-resolution", lambda c: simpnet.segment_steps(1.0, 0.0), ValueError, "resolution: expected a finite value >= 0.0001 rad"),
    ("contract-resolution", lambda c: _core.contract_path(c.checker, np.stack([Q0, Q1]), 0.0), ValueError, "resolution"),
    ("contract-shape", lambda c: _core.contract_path(c.checker, np.zeros((2, 3))), ValueError, "path: expected shape"),
    ("cut-corners-halvings", lambda c: _core.cut_corners(c.checker, np.stack([Q0, Q1, Q0]), 0.05, 0), ValueError,
     r"halvings: expected an integer in \[1, 16\]"),
    ("cut-corners-shape", lambda c: _core.cut_corners(c.checker, np.zeros((3, 3))), ValueError, "path: expected shape"),
    ("cut-corners-verify", lambda c: _core.cut_corners(c.checker, np.stack([Q0, Q1, Q0]), 0.05, 3, -1.0), ValueError,
     "verify_resolution: expected"),
    ("shortcut-rounds", lambda c: _core.shortcut_path(c.checker, np.stack([Q0, Q1, Q0]), 0.05, 0), ValueError,
     r"rounds: expected an integer in \[1, 64\]"),
    ("shortcut-shape", lambda c: _core.shortcut_path(c.checker, np.zeros((3, 3))), ValueError, "path: expected shape"),
    ("shortcut-one-row", lambda c: _core.shortcut_path(c.checker, np.stack([Q0])), ValueError, "path: expected shape"),
    ("shortcut-nan", lambda c: _core.shortcut_path(c.checker, np.stack([Q0, np.full(6, NAN), Q1])), ValueError,
     "path: expected finite"),
    ("shortcut-verify", lambda c: _core.shortcut_path(c.checker, np.stack([Q0, Q1, Q0]), 0.05, 1, -1.0), ValueError,
     "verify_resolution: expected"),
    ("shortcut-seed", lambda c: _core.shortcut_path(c.checker, np.stack([Q0, Q1, Q0]), 0.05, 1, 0.0, -3), ValueError,
     "seed"),
    ("drop-invalid-shape", lambda c: _core.drop_invalid_states(c.checker, np.zeros((0, 6))), ValueError, "path: expected shape"),
    ("features-kind", lambda c: _core.node_features(c.robot, Q0, Q1, "fancy"), ValueError, "kind"),
    ("features-q-short", lambda c: _core.node_features(c.robot, Q0[:5], Q1), ValueError, "q: expected shape"),
    ("features-batch-goal", lambda c: _core.node_features_batch(c.robot, np.zeros((3, 6)), np.zeros((2, 6))), ValueError,
     "q_goal: expected shape"),
    # ---- simpnet.plan: planners, scenes, joint counts, bounds, time limits, options
    ("plan-unknown-planner", lambda c: plan(c, planner="prm"), ValueError, "planner: expected one of"),
    ("plan-planner-not-str", lambda c: plan(c, planner=3), ValueError, "planner: expected one of"),
    ("plan-scene-type", lambda c: simpnet.plan(Q0, Q1, "scene", "rrt-connect"), ValueError, "scene: expected a simpnet.Scene"),
    ("plan-robot-type", lambda c: simpnet.plan(Q0, Q1, simpnet.Scene(), "rrt-connect", robot="ur5e"), ValueError,
     "robot: expected a simpnet.Robot"),
    ("plan-robot-with-checker", lambda c: plan(c, robot=c.robot), ValueError, "robot: pass robot=None"),
    ("plan-model-classical", lambda c: plan(c, model="x.pt"), ValueError, "model: the classical planner"),
    ("plan-unknown-option", lambda c: plan(c, resolutoin=0.1), ValueError, "resolutoin: not an option"),
    ("plan-start-short", lambda c: plan(c, start=Q0[:5]), ValueError, r"start: expected shape \(6,\)"),
    ("plan-goal-long", lambda c: plan(c, goal=np.zeros(7)), ValueError, r"goal: expected shape \(6,\)"),
    ("plan-start-nan", lambda c: plan(c, start=np.full(6, NAN)), ValueError, "start: expected finite"),
    ("plan-goal-inf", lambda c: plan(c, goal=np.full(6, INF)), ValueError, "goal: expected finite"),
    ("plan-goal-out-of-bounds", lambda c: plan(c, goal=Q1 + [10, 0, 0, 0, 0, 0]), ValueError, "goal: expected a configuration inside"),
    ("plan-start-str", lambda c: plan(c, start="home"), ValueError, "start: expected an array of numbers"),
    ("plan-time-limit-zero", lambda c: plan(c, time_limit=0), ValueError, "time_limit: expected a finite value > 0"),
    ("plan-time-limit-negative", lambda c: plan(c, time_limit=-1.0), ValueError, "time_limit: expected a finite value > 0"),
    ("plan-time-limit-nan", lambda c: plan(c, time_limit=NAN), ValueError, "time_limit"),
    ("plan-time-limit-inf", lambda c: plan(c, time_limit=INF), ValueError, "time_limit"),
    ("plan-time-limit-str", lambda c: plan(c, time_limit="5"), ValueError, "time_limit"),
    ("plan-time-limit-bool", lambda c: plan(c, time_limit=True), ValueError, "time_limit"),
    ("plan-seed-negative", lambda c: plan(c, seed=-1), ValueError, r"seed: expected an integer in \[0, 4294967295\]"),
    ("plan-seed-huge", lambda c: plan(c, seed=2**32), ValueError, "seed: expected"),
    ("plan-seed-float", lambda c: plan(c, seed=1.5), ValueError, "seed: expected"),
    ("plan-resolution-zero", lambda c: plan(c, resolution=0.0), ValueError, "resolution: expected a finite value >= 0.0001 rad"),
    ("plan-resolution-negative", lambda c: plan(c, resolution=-0.05), ValueError, "resolution: expected a finite value >= 0.0001 rad"),
    ("plan-resolution-nan", lambda c: plan(c, resolution=NAN), ValueError, "resolution"),
    ("plan-range-negative", lambda c: plan(c, range=-1.0), ValueError, "range: expected a finite value >= 0"),
    ("plan-range-bitstar", lambda c: plan(c, planner="bit-star", range=0.5), ValueError, "range: bit-star has no range"),
    ("plan-max-iterations-negative", lambda c: plan(c, max_iterations=-1), ValueError, "max_iterations: expected an integer"),
    ("plan-min-iterations-float", lambda c: plan(c, min_iterations=2.5), ValueError, "min_iterations: expected an integer"),
    ("plan-simplify-str", lambda c: plan(c, simplify="yes"), ValueError, "simplify: expected True or False"),
    ("plan-log-level", lambda c: plan(c, log_level="loud"), ValueError, "log_level: expected one of"),
    ("plan-log-level-type", lambda c: plan(c, log_level=3), ValueError, "log_level: expected a string"),
    ("core-plan-classical-planner", lambda c: _core.plan_classical(c.checker, Q0, Q1, planner="rrt"), ValueError,
     "planner: expected one of"),
    ("core-plan-classical-time", lambda c: _core.plan_classical(c.checker, Q0, Q1, time_limit=-2), ValueError,
     "time_limit: expected a finite value > 0"),
    # ---- neural planner (callable sampler through the core, and simpnet.neural)
    ("neural-sampler-not-callable", lambda c: _core.plan_neural(c.checker, Q0, Q1, 3), ValueError, "sampler: expected a callable"),
    ("neural-max-obstacles", lambda c: _core.plan_neural(c.checker, Q0, Q1, lambda *a: a[1], max_obstacles=-1), ValueError,
     "max_obstacles"),
    ("neural-time-limit", lambda c: _core.plan_neural(c.checker, Q0, Q1, lambda *a: a[1], time_limit=0), ValueError,
     "time_limit"),
    ("neural-max-steps", lambda c: _core.plan_neural(c.checker, Q0, Q1, lambda *a: a[1], max_steps=0), ValueError, "max_steps"),
    ("neural-resolution", lambda c: _core.plan_neural(c.checker, Q0, Q1, lambda *a: a[1], resolution=-1), ValueError,
     "resolution"),
    ("neural-replan-empty", lambda c: _core.plan_neural(c.checker, Q0, Q1, lambda *a: a[1], replan_resolutions=[]),
     ValueError, "replan_resolutions"),
    ("neural-replan-zero", lambda c: _core.plan_neural(c.checker, Q0, Q1, lambda *a: a[1], replan_resolutions=[0.0]),
     ValueError, "replan_resolutions"),
    ("neural-replan-attempts", lambda c: _core.plan_neural(c.checker, Q0, Q1, lambda *a: a[1], replan_attempts=-1),
     ValueError, "replan_attempts"),
    ("neural-fallback-after-negative", lambda c: _core.plan_neural(c.checker, Q0, Q1, lambda *a: a[1], anytime=True,
                                                                   fallback_after=-1), ValueError,
     "fallback_after: expected a finite value >= 0"),
    ("neural-fallback-after-paper-mode", lambda c: _core.plan_neural(c.checker, Q0, Q1, lambda *a: a[1], fallback_after=0.05),
     ValueError, "fallback_after: expected 0 without anytime"),
    ("neural-fallback-after-pure-anytime", lambda c: _core.plan_neural(c.checker, Q0, Q1, lambda *a: a[1], anytime=True,
                                                                        fallback_after=0.05),
     ValueError, "fallback_after: expected 0 without anytime and fallback"),
    ("neural-simplify-fallback-str", lambda c: _core.NeuralPlannerOptions(simplify_fallback="no"), ValueError,
     "simplify_fallback"),
    ("neural-corner-cuts", lambda c: _core.plan_neural(c.checker, Q0, Q1, lambda *a: a[1], corner_cuts=17), ValueError,
     r"corner_cuts: expected an integer in \[0, 16\]"),
    ("neural-shortcut-rounds", lambda c: _core.plan_neural(c.checker, Q0, Q1, lambda *a: a[1], shortcut_rounds=65),
     ValueError, r"shortcut_rounds: expected an integer in \[0, 64\]"),
    ("neural-fallback-time", lambda c: _core.plan_neural(c.checker, Q0, Q1, lambda *a: a[1], fallback_time=0), ValueError,
     "fallback_time"),
    ("neural-verify-resolution", lambda c: _core.plan_neural(c.checker, Q0, Q1, lambda *a: a[1], verify_resolution=-0.01),
     ValueError, r"verify_resolution: expected 0 \(off\) or a finite value >= 0.0001"),
    ("neural-proposals", lambda c: _core.plan_neural(c.checker, Q0, Q1, lambda *a: a[1], proposals=0), ValueError, "proposals"),
    ("neural-obstacles-shape", lambda c: _core.plan_neural(c.checker, Q0, Q1, lambda *a: a[1], obstacles=np.zeros((2, 5))),
     ValueError, r"obstacles: expected shape \(N, 6\)"),
    ("neural-obstacles-nan", lambda c: _core.plan_neural(c.checker, Q0, Q1, lambda *a: a[1], obstacles=np.full((1, 6), NAN)),
     ValueError, "obstacles: expected finite"),
    ("neural-too-many-boxes", lambda c: _core.plan_neural(c.checker, Q0, Q1, lambda *a: a[1], max_obstacles=1,
                                                          obstacles=np.ones((2, 6)), try_direct=False),
     ValueError, "obstacles: the sampler takes at most 1"),
    ("neural-feature-kind", lambda c: _core.plan_neural(c.checker, Q0, Q1, lambda *a: a[1], feature_kind="all"), ValueError,
     "kind"),
    ("neural-start-short", lambda c: _core.plan_neural(c.checker, Q0[:4], Q1, lambda *a: a[1]), ValueError, "start: expected shape"),
    ("neural-unknown-planner", lambda c: neural.plan_neural(c.checker, Q0, Q1, planner="rrt-connect"), ValueError,
     "planner: expected one of"),
    ("neural-unknown-option", lambda c: neural.plan_neural(c.checker, Q0, Q1, model=c.tmp / "m.pt", steps=3),
     ValueError, "steps: not an option of NeuralPlannerOptions"),
    ("neural-missing-model", lambda c: neural.plan_neural(c.checker, Q0, Q1, model=c.tmp / "none.pt"),
     FileNotFoundError, "model: no sampler file"),
    ("neural-seed", lambda c: neural.plan_neural(c.checker, Q0, Q1, model=c.tmp / "m.pt", seed=-3), ValueError, "seed"),
    ("neural-checker-type", lambda c: neural.plan_neural("checker", Q0, Q1, model=c.tmp / "m.pt"), ValueError,
     "checker: expected a CollisionChecker"),
    # ---- workspaces
    ("generate-family", lambda c: workspaces.generate("messy", 0), ValueError, "family: expected one of"),
    ("generate-seed", lambda c: workspaces.generate("simple", -1), ValueError, "seed: expected a non-negative int"),
    ("generate-n-objects", lambda c: workspaces.generate("simple", 0, n_objects=99), ValueError, "n_objects: expected an int"),
    ("sample-queries-n", lambda c: workspaces.sample_queries(c.robot, simpnet.Scene(), -1, 0), ValueError, "n"),
    ("network-boxes-type", lambda c: workspaces.network_boxes("scene"), ValueError, "scene: expected a simpnet.Scene"),
    # ---- scene JSON
    ("scene-missing-file", lambda c: simpnet.Scene.load(c.tmp / "none.json"), FileNotFoundError, "path: no scene file"),
    ("scene-truncated", lambda c: simpnet.Scene.load(c.file("s1.json", json.dumps(scene_dict(type="sphere", center=[0, 0, 0], radius=1))[:30])),
     ValueError, "path: .* is not valid scene JSON"),
    ("scene-binary", lambda c: simpnet.Scene.load(c.file("s2.json", b"\xff\xfe\x00garbage")), ValueError, "not valid scene JSON"),
    ("scene-deep-nesting", lambda c: simpnet.Scene.load(c.file("s3.json", "[" * 100000)), ValueError, "not valid scene JSON"),
    ("scene-huge-int", lambda c: simpnet.Scene.load(c.file("s4.json", "1" * 5000)), ValueError, "not valid scene JSON"),
    ("scene-not-dict", lambda c: simpnet.Scene.from_dict([1, 2]), ValueError, "data: expected a dict"),
    ("scene-wrong-format", lambda c: simpnet.Scene.from_dict({"format": "other", "obstacles": []}), ValueError, "data: expected format"),
    ("scene-wrong-version", lambda c: simpnet.Scene.from_dict({"version": 99, "obstacles": []}), ValueError,
     "unsupported scene version 99"),
    ("scene-obstacles-type", lambda c: simpnet.Scene.from_dict({"obstacles": {}}), ValueError, r"data\['obstacles'\]: expected a list"),
    ("scene-hostile-count", lambda c: simpnet.Scene.from_dict({"obstacles": [None] * 100_001}), ValueError, "at most 100000"),
    ("scene-obstacle-type", lambda c: simpnet.Scene.from_dict(scene_dict(type="cone", center=[0, 0, 0])), ValueError,
     r"\['type'\]: expected 'box', 'cylinder', 'sphere' or 'mesh'"),
    ("scene-missing-key", lambda c: simpnet.Scene.from_dict(scene_dict(type="box", center=[0, 0, 0])), ValueError, "missing key 'size'"),
    ("scene-negative-box", lambda c: simpnet.Scene.from_dict(scene_dict(type="box", center=[0, 0, 0], size=[1, -1, 1])), ValueError,
     r"obstacles'\]\[0\]: size: expected"),
    ("scene-radius-str", lambda c: simpnet.Scene.from_dict(scene_dict(type="sphere", center=[0, 0, 0], radius="1")), ValueError,
     r"\['radius'\]: expected a finite number"),
    ("scene-radius-huge-int", lambda c: simpnet.Scene.from_dict(scene_dict(type="sphere", center=[0, 0, 0], radius=10**400)),
     ValueError, r"\['radius'\]: expected a finite number"),
    ("scene-center-dict", lambda c: simpnet.Scene.from_dict(scene_dict(type="sphere", center={"x": 0}, radius=1)), ValueError,
     "center: expected"),
    ("scene-center-nested", lambda c: simpnet.Scene.from_dict(scene_dict(type="sphere", center=[[[0]]], radius=1)), ValueError,
     "center: expected"),
    ("scene-name-int", lambda c: simpnet.Scene.from_dict(scene_dict(type="sphere", center=[0, 0, 0], radius=1, name=3)), ValueError,
     r"\['name'\]: expected a string"),
    # ---- query sets and suites
    ("queryset-missing", lambda c: workspaces.QuerySet.load(c.tmp / "none.json"), FileNotFoundError, "no query set file"),
    ("queryset-truncated", lambda c: workspaces.QuerySet.load(c.file("q1.json", json.dumps(query_set_dict(c))[:-40])), ValueError,
     "not valid query set JSON"),
    ("queryset-deep", lambda c: workspaces.QuerySet.load(c.file("q2.json", '{"a":' * 50000)), ValueError, "not valid query set JSON"),
    ("queryset-version", lambda c: workspaces.QuerySet.from_dict(with_(query_set_dict(c), version=2)), ValueError, "unsupported version"),
    ("queryset-format", lambda c: workspaces.QuerySet.from_dict(with_(query_set_dict(c), format="x")), ValueError, r"data\['format'\]"),
    ("queryset-dof", lambda c: workspaces.QuerySet.from_dict(with_(query_set_dict(c), dof=7)), ValueError,
     r"data\['queries'\]: expected shape"),
    ("queryset-nan", lambda c: workspaces.QuerySet.from_dict(with_(query_set_dict(c), queries=[[[NAN] * 6, [0] * 6]])), ValueError,
     r"data\['queries'\]: expected finite"),
    ("queryset-hard-count", lambda c: workspaces.QuerySet.from_dict(with_(query_set_dict(c), hard=[])), ValueError, r"data\['hard'\]"),
    ("queryset-resolution", lambda c: workspaces.QuerySet.from_dict(with_(query_set_dict(c), resolution=0)), ValueError,
     r"data\['resolution'\]: expected > 0"),
    ("queryset-resolution-huge", lambda c: workspaces.QuerySet.from_dict(with_(query_set_dict(c), resolution=10**400)), ValueError,
     r"data\['resolution'\]: expected a finite number"),
    ("queryset-family", lambda c: workspaces.QuerySet.from_dict(with_(query_set_dict(c), family="x")), ValueError, r"data\['family'\]"),
    ("suite-missing", lambda c: __import__("simpnet.eval.suites", fromlist=["Suite"]).Suite.load(c.tmp / "none.json"),
     FileNotFoundError, "no suite file"),
    ("suite-garbage", lambda c: __import__("simpnet.eval.suites", fromlist=["Suite"]).Suite.load(c.file("u.json", "[" * 99999)),
     ValueError, "not valid suite JSON"),
    ("suite-version", lambda c: __import__("simpnet.eval.suites", fromlist=["Suite"]).Suite.from_dict(
        {"format": "simpnet.suite", "version": 99}), ValueError, r"data\['(format|version)'\]"),
    # ---- data shards and manifests
    ("shard-missing", lambda c: read_shard(c.tmp / "none.npz"), FileNotFoundError, "shard: no such file"),
    ("shard-text", lambda c: read_shard(c.file("a.npz", "not a zip")), ValueError, "not a readable simpnet shard"),
    ("shard-truncated", lambda c: read_shard(c.file("b.npz", npz(**good_shard())[:150])), ValueError, "not a readable simpnet shard"),
    ("shard-corrupt-deflate", lambda c: read_shard(c.file("c.npz", corrupt_deflate())), ValueError, "not a readable simpnet shard"),
    ("shard-missing-array", lambda c: read_shard(c.file("d.npz", npz(waypoints=np.zeros((2, 6))))), ValueError,
     "not a readable simpnet shard"),
    ("shard-version", lambda c: read_shard(c.file("e.npz", npz(**good_shard(meta=np.array('{"version": 7}'))))), ValueError,
     "unsupported version 7"),
    ("shard-meta-not-json", lambda c: read_shard(c.file("f.npz", npz(**good_shard(meta=np.array("{{{"))))), ValueError,
     "not a readable"),
    ("shard-attempted-array", lambda c: read_shard(c.file("g.npz", npz(**good_shard(attempted=np.arange(3))))), ValueError,
     "not a readable"),
    ("shard-string-waypoints", lambda c: read_shard(c.file("h.npz", npz(**good_shard(waypoints=np.array([["a"] * 6] * 4))))),
     ValueError, "expected numeric arrays"),
    ("shard-float-offsets", lambda c: read_shard(c.file("i.npz", npz(**good_shard(offsets=np.array([0.0, 2.0, 4.0]))))),
     ValueError, "expected numeric arrays"),
    ("shard-scalar-queries", lambda c: read_shard(c.file("j.npz", npz(**good_shard(queries=np.float64(1))))), ValueError,
     "inconsistent arrays"),
    ("shard-offsets", lambda c: read_shard(c.file("k.npz", npz(**good_shard(offsets=np.array([0, 3, 4]))))), ValueError,
     "inconsistent arrays"),
    ("shard-nan", lambda c: read_shard(c.file("l.npz", npz(**good_shard(waypoints=np.full((4, 6), NAN))))), ValueError,
     "non-finite values"),
    ("shard-member-not-npy", lambda c: read_shard(c.file("n.npz", raw_member_npz())), ValueError,
     "expected .npy arrays in the archive"),
    ("shard-hostile-size", lambda c: read_shard(c.file("m.npz", hostile_npz())), ValueError, "not a readable simpnet shard"),
    ("manifest-missing", lambda c: load_manifest(c.tmp / "nowhere"), FileNotFoundError, "root: no data set"),
    ("manifest-garbage", lambda c: load_manifest(manifest_dir(c, "{{")), ValueError, "root: .* is not valid JSON"),
    ("manifest-deep", lambda c: load_manifest(manifest_dir(c, "[" * 100000)), ValueError, "is not valid JSON"),
    ("manifest-wrong-type", lambda c: load_manifest(manifest_dir(c, "[]")), ValueError, "not a simpnet data set manifest"),
    # ---- sampler (model) files
    ("model-garbage", lambda c: neural.TorchSampler(c.file("g.pt", b"\x00garbage" * 100)), ValueError,
     "model: .* is not a TorchScript file"),
    ("model-empty", lambda c: neural.TorchSampler(c.file("e.pt", b"")), ValueError, "not a TorchScript file"),
    ("model-zip-not-torch", lambda c: neural.TorchSampler(c.file("z.pt", npz(a=np.zeros(3)))), ValueError,
     "not a TorchScript file"),
    ("model-hostile-size", lambda c: neural.TorchSampler(c.file("h.pt", hostile_model(c))), ValueError,
     r"member .* declares 2147483648 bytes"),
    ("model-crc", lambda c: neural.TorchSampler(c.file("crc.pt", flipped_model(c))), ValueError, "fails its CRC check"),
    ("model-missing", lambda c: neural.TorchSampler(c.tmp / "absent.pt"), FileNotFoundError, "model: no sampler file"),
    ("model-type", lambda c: neural.TorchSampler(42), ValueError, "model: expected a sampler file path or a torch module"),
    ("metadata-planner-list", lambda c: neural.SamplerMetadata.from_dict({"planner": [1], "feature_kind": "full", "dof": 6}),
     ValueError, r"metadata\['planner'\]"),
    ("metadata-dof", lambda c: neural.SamplerMetadata.from_dict({"planner": "simpnet", "feature_kind": "full", "dof": 0}),
     ValueError, r"metadata\['dof'\]"),
    ("metadata-version", lambda c: neural.SamplerMetadata.from_dict(
        {"planner": "simpnet", "feature_kind": "full", "dof": 6, "version": 9}), ValueError, "unsupported sampler version"),
    ("metadata-unknown-key", lambda c: neural.SamplerMetadata.from_dict(
        {"planner": "simpnet", "feature_kind": "full", "dof": 6, "colour": 1}), ValueError, "unknown keys"),
]


def corrupt_deflate() -> bytes:
    """A shard whose compressed `waypoints` stream is damaged (the zip directory is intact)."""
    from simpnet.data.shards import _npz_bytes  # noqa: PLC0415
    data = bytearray(_npz_bytes(good_shard(waypoints=np.random.default_rng(0).normal(size=(4, 6)))))
    start = data.index(b"waypoints.npy") + len("waypoints.npy")
    for i in range(start + 8, start + 40):
        data[i] ^= 0x5A
    return bytes(data)


def raw_member_npz() -> bytes:
    """A shard whose `waypoints.npy` member is raw bytes, not .npy (np.load returns bytes)."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as z:
        for name, array in good_shard().items():
            item = io.BytesIO()
            np.lib.format.write_array(item, np.asanyarray(array))
            z.writestr(f"{name}.npy", b"\x00" * 16 if name == "waypoints" else item.getvalue())
    return buffer.getvalue()


def _model_bytes(c: Ctx) -> bytes:
    import torch  # noqa: PLC0415

    class Step(torch.nn.Module):
        def forward(self, node_features, q, q_target, obstacles, obstacle_mask):
            return q + 0.5 * (q_target - q)

    path = c.tmp / "valid-model.pt"
    if not path.is_file():
        neural.save_sampler(Step(), path, neural.SamplerMetadata("simpnet", "full", 6, "ur5e"))
    return path.read_bytes()


def hostile_model(c: Ctx) -> bytes:
    """A valid sampler file whose zip directory claims a 2 GiB member (torch.jit.load believed
    such sizes and allocated gigabytes before failing)."""
    data = bytearray(_model_bytes(c))
    at = data.index(b"PK\x01\x02")  # the first central directory entry
    data[at + 24:at + 28] = (2**31).to_bytes(4, "little")  # its uncompressed size
    return bytes(data)


def flipped_model(c: Ctx) -> bytes:
    data = bytearray(_model_bytes(c))
    at = data.index(b'"feature_kind"') + 2  # inside the stored metadata member's bytes
    data[at] ^= 0x01
    return bytes(data)


def manifest_dir(c: Ctx, text: str) -> Path:
    folder = c.tmp / f"ds{abs(hash(text)) % 10**8}"
    folder.mkdir(exist_ok=True)
    (folder / shard_io.MANIFEST).write_text(text)
    return folder


def test_the_table_has_no_duplicate_ids():
    ids = [case[0] for case in CASES]
    assert len(ids) == len(set(ids))


@pytest.mark.parametrize("name, call, error, message", CASES, ids=[case[0] for case in CASES])
def test_bad_input_raises_a_clear_error(ctx, name, call, error, message):
    if name.startswith(("model-", "neural-unknown-option", "neural-seed", "neural-checker")):
        pytest.importorskip("torch")
    with pytest.raises(error, match=message) as info:
        call(ctx)
    # Exactly the documented type (not a subclass surfacing from deep inside, e.g. a
    # UnicodeDecodeError or a JSONDecodeError), and no C++ file/line in the message.
    assert type(info.value) is error, f"{name}: {type(info.value).__name__}: {info.value}"
    assert ".cpp" not in str(info.value)


# Outcomes, not errors: the call must succeed and say what happened.
def test_an_end_in_collision_or_out_of_bounds_is_a_status(ctx):
    inside_floor = np.array([0.0, 0.8, 0.0, 0.0, 0.0, 0.0])  # the forearm dips into the floor slab
    assert not ctx.checker.is_valid(inside_floor)
    assert plan(ctx, start=inside_floor).status == "invalid_start"
    assert plan(ctx, goal=inside_floor).status == "invalid_goal"
    out = Q0 + [0, 0, 0, 0, 0, 10.0]  # start outside the bounds: a status, not an error
    assert plan(ctx, start=out).status == "invalid_start"
    assert not ctx.checker.is_valid(out) and not ctx.checker.check_motion(out, Q1, 1e-4)


def test_empty_scenes_work(ctx):
    empty = simpnet.Scene()
    assert len(empty) == 0 and empty.boxes.shape == (0, 6)
    assert simpnet.Scene.from_dict(empty.to_dict()) == empty
    assert workspaces.network_boxes(empty).shape == (0, 6)
    r = simpnet.plan(Q0, Q1, empty, "rrt-connect", time_limit=2.0, seed=1)
    assert r.success and ctx.empty.check_path(r.path)
    r = _core.plan_neural(ctx.empty, Q0, Q1, lambda f, q, t, o, m, s: t, feature_kind="none",
                                   try_direct=False, seed=1)
    assert r.success and r.message == ""


def test_huge_but_finite_time_limit_is_not_an_instant_timeout(ctx):
    # 1e300 s used to overflow the steady clock's nanosecond ticks and expire at once.
    r = plan(ctx, time_limit=1e300, seed=3)
    assert r.status == "solved"


def test_count_of_bad_inputs():
    """The closing note of issue 8 counts the rows of this table (plus the fuzzers' inputs)."""
    assert len(CASES) >= 200


def test_the_checker_cannot_be_changed_through_its_properties(ctx):
    # checker.robot / checker.scene used to be references into the checker: set_bounds() or
    # add_box() on them changed a checker other threads may be using without the GIL.
    checker = simpnet.CollisionChecker(ctx.robot, simpnet.Scene())
    checker.scene.add_box([0, 0, 0], [5, 5, 5])
    checker.robot.set_bounds(np.full(6, -0.1), np.full(6, 0.1))
    assert len(checker.scene) == 0
    np.testing.assert_array_equal(checker.robot.upper, ctx.robot.upper)
    assert checker.is_valid(Q0)
