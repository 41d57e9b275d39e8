"""simpnet.workspaces: the paper's seeded layouts, query sampling and query sets on disk."""

import json
import math

import numpy as np
import pytest

import simpnet
from simpnet import workspaces as ws

TABLE_NAMES = [name for name, _ in ws.TABLE_OBJECTS]
SIZES = dict(ws.TABLE_OBJECTS)


@pytest.fixture(scope="module")
def robot():
    return simpnet.Robot.ur5e()


@pytest.fixture(scope="module")
def complex_scene():
    return ws.generate("complex", 3)


@pytest.fixture(scope="module")
def complex_queries(robot, complex_scene):
    return ws.sample_queries(robot, complex_scene, 40, seed=7)


def by_name(scene):
    return {ob["name"]: ob for ob in scene.obstacles}


def gap(a, b):
    """Euclidean distance between the footprints of two axis-aligned boxes (<= 0: overlap)."""
    gx = abs(a["center"][0] - b["center"][0]) - (a["size"][0] + b["size"][0]) / 2
    gy = abs(a["center"][1] - b["center"][1]) - (a["size"][1] + b["size"][1]) / 2
    if gx <= 0 and gy <= 0:
        return max(gx, gy)
    return math.hypot(max(gx, 0), max(gy, 0))


# -- layouts ------------------------------------------------------------------------------------

def test_package_exposes_module():
    assert simpnet.workspaces is ws


@pytest.mark.parametrize("family", ws.FAMILIES)
def test_same_seed_same_scene_and_different_seeds_differ(family):
    assert ws.generate(family, 5).to_dict() == ws.generate(family, 5).to_dict()
    layouts = {json.dumps(ws.generate(family, s).to_dict()) for s in range(20)}
    assert len(layouts) == 20


def test_seed_stream_is_pinned():
    # numpy keeps Generator streams stable; this guards against accidental changes of the recipe.
    first = ws.table_positions(ws.generate("simple", 0))
    assert first["monitor"] == pytest.approx((0.7657625317297276, -0.29386055618320306), abs=1e-12)


def test_families_share_table_layout_per_seed():
    assert ws.table_positions(ws.generate("simple", 4)) == ws.table_positions(ws.generate("complex", 4))


def test_seen_seeds():
    assert ws.SEEN_SEEDS == tuple(range(10))
    # Seeds below UNSEEN_START are training workspaces (a wider data set trains on 10..999 too).
    assert ws.UNSEEN_START == 1000
    assert all(ws.is_seen(s) for s in (0, 9, 10, 99, 999))
    assert not ws.is_seen(1000)
    assert ws.unseen_seeds(3) == (1000, 1001, 1002)
    assert not any(ws.is_seen(s) for s in ws.unseen_seeds(5, start=2000))
    for start in (5, 10, 999):  # a training workspace is never handed out as unseen
        with pytest.raises(ValueError, match="start: expected a seed >= 1000"):
            ws.unseen_seeds(2, start=start)
    with pytest.raises(ValueError, match="seed"):
        ws.is_seen(-1)


@pytest.mark.parametrize("family, count, names", [
    ("simple", 6, ["table_left", "table_right"] + TABLE_NAMES),
    ("complex", 10, ["table_left", "table_right"] + TABLE_NAMES
     + ["desktop_1", "desktop_2", "container_2", "wall"]),
])
def test_obstacle_counts_and_names_seen_and_unseen(family, count, names):
    for seed in list(ws.SEEN_SEEDS) + list(ws.unseen_seeds(5)):
        scene = ws.generate(family, seed)
        assert len(scene) == count
        assert [ob["name"] for ob in scene.obstacles] == names


@pytest.mark.parametrize("family", ws.FAMILIES)
def test_layout_rules_hold(family):
    rules = ws.LayoutRules()
    for seed in range(60):
        obs = by_name(ws.generate(family, seed))
        objects = [obs[name] for name in TABLE_NAMES]
        for ob in objects:
            x, y, z = ob["center"]
            assert list(ob["size"]) == pytest.approx(SIZES[ob["name"]])
            assert z == pytest.approx(ob["size"][2] / 2)
            assert rules.x_range[0] <= x <= rules.x_range[1]
            assert rules.y_range[0] <= y <= rules.y_range[1]
            assert math.hypot(x, y) >= 0.3
            assert ob["quat_xyzw"] == [0.0, 0.0, 0.0, 1.0]
        for i in range(4):
            for j in range(i):
                assert gap(objects[i], objects[j]) >= 0.02 - 1e-12


def test_fixed_furniture_and_raised_boxes():
    obs = by_name(ws.generate("complex", 0))
    assert obs["table_left"]["center"] == [0.0, 0.6, -0.075]
    assert obs["table_right"]["center"] == [0.0, -0.6, -0.075]
    assert obs["table_left"]["size"] == [2.0, 1.2, 0.1]
    assert obs["desktop_1"]["center"] == [0.15, -0.45, 0.55]
    assert obs["desktop_2"]["center"] == [0.15, 0.55, 0.55]
    assert obs["desktop_2"]["size"] == pytest.approx([0.28, 0.28, 0.18])
    assert obs["container_2"]["center"] == [0.0, 0.0, 0.8]
    assert obs["container_2"]["size"] == pytest.approx([0.30, 0.17, 0.10])
    assert obs["wall"]["center"] == [-0.8, 0.0, 0.4]
    assert obs["wall"]["size"] == [0.5, 2.4, 1.0]


def test_custom_rules():
    rules = ws.LayoutRules(x_range=(0.5, 0.9), clearance=0.05)
    for seed in range(10):
        obs = by_name(ws.generate("simple", seed, rules=rules))
        assert all(0.5 <= obs[n]["center"][0] <= 0.9 for n in TABLE_NAMES)
    with pytest.raises(ValueError, match="x_range"):
        ws.LayoutRules(x_range=(1.0, 0.0))
    with pytest.raises(ValueError, match="clearance"):
        ws.LayoutRules(clearance=-1)
    with pytest.raises(RuntimeError, match="layout"):
        ws.generate("simple", 0, rules=ws.LayoutRules(x_range=(0.2, 0.21), y_range=(0.5, 0.51)))


@pytest.mark.parametrize("n_objects", [4, 5, 6, 7])
def test_n_objects_complex(n_objects):
    scene = ws.generate("complex", 2, n_objects)
    boxes = ws.network_boxes(scene)
    assert boxes.shape == (n_objects, 6)
    names = {ob["name"] for ob in scene.obstacles}
    assert {"table_left", "table_right", "wall"} <= names
    assert len(scene) == n_objects + 3
    assert ws.table_positions(scene) == ws.table_positions(ws.generate("complex", 2))


@pytest.mark.parametrize("family, bad", [("complex", 3), ("complex", 8), ("simple", 5),
                                         ("simple", 3), ("complex", 4.0), ("complex", True)])
def test_bad_n_objects(family, bad):
    with pytest.raises(ValueError, match="n_objects"):
        ws.generate(family, 0, bad)


@pytest.mark.parametrize("kwargs, word", [
    (dict(family="medium", seed=0), "family"),
    (dict(family=None, seed=0), "family"),
    (dict(family="simple", seed=-1), "seed"),
    (dict(family="simple", seed=1.5), "seed"),
    (dict(family="simple", seed=True), "seed"),
])
def test_bad_family_or_seed(kwargs, word):
    with pytest.raises(ValueError, match=word):
        ws.generate(**kwargs)


def test_network_boxes():
    simple = ws.generate("simple", 1)
    boxes = ws.network_boxes(simple)
    assert boxes.shape == (4, 6) and boxes.dtype == np.float64
    np.testing.assert_array_equal(boxes, simple.boxes[2:6])
    complex_boxes = ws.network_boxes(ws.generate("complex", 1))
    assert complex_boxes.shape == (7, 6)
    np.testing.assert_array_equal(complex_boxes[:4], boxes)
    assert ws.network_boxes(simpnet.Scene()).shape == (0, 6)
    odd = simpnet.Scene()
    odd.add_sphere([0.5, 0, 0.2], 0.1, "ball")
    with pytest.raises(ValueError, match="scene"):
        ws.network_boxes(odd)
    with pytest.raises(ValueError, match="scene"):
        ws.network_boxes("not a scene")


def test_paper_unseen_layout():
    for family in ws.FAMILIES:
        scene = ws.generate_layout(family, ws.PAPER_UNSEEN_LAYOUT)
        assert ws.table_positions(scene) == dict(ws.PAPER_UNSEEN_LAYOUT)
        obs = by_name(scene)
        assert obs["screwdriver_box"]["center"] == pytest.approx([0.25, 0.6, 0.12])
        assert len(scene) == (6 if family == "simple" else 10)
    as_rows = ws.generate_layout("simple", [ws.PAPER_UNSEEN_LAYOUT[n] for n in TABLE_NAMES])
    assert as_rows == ws.generate_layout("simple", ws.PAPER_UNSEEN_LAYOUT)
    assert ws.network_boxes(ws.generate_layout("complex", ws.PAPER_UNSEEN_LAYOUT, 5)).shape == (5, 6)


@pytest.mark.parametrize("positions", [
    {"monitor": (0.6, 0.6)},
    [(0.5, 0.5)] * 3,
    [(0.5, 0.0), (0.5, 0.0), (0.3, 0.6), (0.7, 0.6)],  # overlapping footprints
    [(float("nan"), 0.0), (0.5, -0.5), (0.3, 0.6), (0.7, 0.6)],
])
def test_generate_layout_rejects_bad_positions(positions):
    with pytest.raises(ValueError, match="positions"):
        ws.generate_layout("simple", positions)


# -- queries ------------------------------------------------------------------------------------

def test_sample_queries_valid_and_in_region(robot, complex_scene, complex_queries):
    q = complex_queries
    assert q.shape == (40, 2, robot.dof) and q.dtype == np.float64
    checker = simpnet.CollisionChecker(robot, complex_scene)
    flat = q.reshape(-1, robot.dof)
    assert checker.is_valid_batch(flat).all()
    assert np.all(flat >= robot.lower) and np.all(flat <= robot.upper)
    for (lo, hi), axis in zip(ws.QUERY_REGION, np.array([robot.ee_position(c) for c in flat]).T):
        assert np.all(axis >= lo) and np.all(axis <= hi)
    wrapped = (q[:, 1] - q[:, 0] + np.pi) % (2 * np.pi) - np.pi
    assert np.all(np.linalg.norm(wrapped, axis=1) >= 0.5)


def test_sample_queries_reproducible(robot, complex_scene, complex_queries):
    again = ws.sample_queries(robot, complex_scene, 40, seed=7)
    np.testing.assert_array_equal(again, complex_queries)
    np.testing.assert_array_equal(ws.sample_queries(robot, complex_scene, 10, seed=7), complex_queries[:10])
    other = ws.sample_queries(robot, complex_scene, 40, seed=8)
    assert not np.array_equal(other, complex_queries)
    checker = simpnet.CollisionChecker(robot, complex_scene)
    np.testing.assert_array_equal(
        ws.sample_queries(robot, complex_scene, 40, seed=7, checker=checker), complex_queries)


def test_sample_queries_custom_region_and_zero(robot):
    scene = ws.generate("simple", 0)
    region = ((0.3, 0.6), (-0.3, 0.3), (0.3, 0.6))
    q = ws.sample_queries(robot, scene, 5, seed=1, region=region)
    for c in q.reshape(-1, robot.dof):
        p = robot.ee_position(c)
        assert all(lo <= v <= hi for v, (lo, hi) in zip(p, region))
    assert ws.sample_queries(robot, scene, 0, seed=1).shape == (0, 2, robot.dof)


def test_sample_queries_errors(robot):
    scene = ws.generate("simple", 0)
    with pytest.raises(RuntimeError, match="max_tries"):
        ws.sample_queries(robot, scene, 5, seed=0, region=((5, 6), (5, 6), (5, 6)), max_tries=3000)
    for kwargs, word in [(dict(n=-1), "n"), (dict(seed=-2), "seed"),
                         (dict(region=((0, 1), (0, 1))), "region"),
                         (dict(region=((1, 0), (0, 1), (0, 1))), "region"),
                         (dict(min_separation=float("nan")), "min_separation"),
                         (dict(max_tries=-5), "max_tries")]:
        args = dict(n=2, seed=0) | kwargs
        with pytest.raises(ValueError, match=word):
            ws.sample_queries(robot, scene, **args)


def test_hard_mask_agrees_with_check_motion(robot, complex_scene, complex_queries):
    checker = simpnet.CollisionChecker(robot, complex_scene)
    mask = ws.hard_mask(checker, complex_queries, 0.05)
    assert mask.shape == (40,) and mask.dtype == bool
    expected = [not checker.check_motion(s, g, 0.05) for s, g in complex_queries]
    assert mask.tolist() == expected
    assert 0 < mask.sum() < 40  # the complex family has both easy and hard queries
    s, g = complex_queries[0]
    assert ws.is_hard(checker, s, g) == expected[0]
    with pytest.raises(ValueError, match="queries"):
        ws.hard_mask(checker, complex_queries[:, 0])


# -- query sets -----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def query_set(robot):
    return ws.make_query_set(robot, "complex", 1001, 12, n_objects=6)


def test_make_query_set(robot, query_set):
    assert query_set.family == "complex" and query_set.seed == 1001 and not query_set.seen
    assert query_set.robot == robot.name and query_set.dof == robot.dof and len(query_set) == 12
    assert query_set.scene == ws.generate("complex", 1001, 6)
    np.testing.assert_array_equal(
        query_set.queries, ws.sample_queries(robot, query_set.scene, 12, seed=1001))
    checker = simpnet.CollisionChecker(robot, query_set.scene)
    np.testing.assert_array_equal(query_set.hard, ws.hard_mask(checker, query_set.queries))


def test_query_set_round_trip(tmp_path, query_set):
    path = tmp_path / "sets" / "complex-1001.json"
    query_set.meta["note"] = "test"
    query_set.save(path)
    back = ws.QuerySet.load(path)
    assert np.array_equal(back.queries, query_set.queries)
    assert np.array_equal(back.hard, query_set.hard) and back.hard.dtype == bool
    assert back.scene == query_set.scene
    for attr in ("family", "seed", "robot", "query_seed", "resolution", "n_objects", "meta"):
        assert getattr(back, attr) == getattr(query_set, attr)
    assert [p.name for p in path.parent.iterdir()] == [path.name]  # no temporary files left


def test_query_set_empty_round_trip(tmp_path, robot):
    qs = ws.make_query_set(robot, "simple", 0, 0)
    qs.save(tmp_path / "empty.json")
    back = ws.QuerySet.load(tmp_path / "empty.json")
    assert back.queries.shape == (0, 2, robot.dof) and back.hard.shape == (0,) and back.seen


@pytest.mark.parametrize("edit, word", [
    (lambda d: d.update(format="other"), "format"),
    (lambda d: d.update(version=99), "version"),
    (lambda d: d.pop("queries"), "queries"),
    (lambda d: d.update(family="medium"), "family"),
    (lambda d: d.update(seed=-3), "seed"),
    (lambda d: d.update(n_objects=9), "n_objects"),
    (lambda d: d.update(robot=3), "robot"),
    (lambda d: d.update(dof=0), "dof"),
    (lambda d: d.update(resolution=0), "resolution"),
    (lambda d: d.update(queries=[[[0.0] * 6, [0.0] * 6]] * 2), "hard"),
    (lambda d: d.update(queries=[[[0.0] * 5, [0.0] * 5]] * 12), "queries"),
    (lambda d: d.update(queries=[[["a"] * 6, [0.0] * 6]] * 12), "queries"),
    (lambda d: d.update(queries=[[[True] * 6, [0.0] * 6]] * 12), "queries"),
    (lambda d: d.update(queries="none"), "queries"),
    (lambda d: d.update(hard=[1] * 12), "hard"),
    (lambda d: d.update(scene={"obstacles": 5}), "obstacles"),
    (lambda d: d.update(meta=[]), "meta"),
])
def test_query_set_bad_files(tmp_path, query_set, edit, word):
    data = query_set.to_dict()
    edit(data)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=word):
        ws.QuerySet.load(path)


def test_query_set_missing_and_malformed(tmp_path):
    with pytest.raises(FileNotFoundError, match="path"):
        ws.QuerySet.load(tmp_path / "nope.json")
    (tmp_path / "junk.json").write_text("{not json")
    with pytest.raises(ValueError, match="path"):
        ws.QuerySet.load(tmp_path / "junk.json")
    (tmp_path / "list.json").write_text("[]")
    with pytest.raises(ValueError, match="data"):
        ws.QuerySet.load(tmp_path / "list.json")
