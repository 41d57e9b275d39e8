import json

import numpy as np
import pytest

import simpnet


def make_scene():
    scene = simpnet.Scene()
    scene.add_box([0.5, 0, 0.1], [0.2, 0.3, 0.2], name="crate")
    scene.add_box([0.5, 0.5, 0.1], [0.1, 0.1, 0.1], quat_xyzw=[0, 0, np.sin(0.3), np.cos(0.3)])
    scene.add_cylinder([0, 0.5, 0.3], 0.05, 0.4)
    scene.add_sphere([0.3, -0.4, 0.5], 0.1, name="ball")
    return scene


def test_add_and_read():
    scene = make_scene()
    assert len(scene) == 4
    assert scene.boxes.shape == (2, 6)
    np.testing.assert_allclose(scene.boxes[0], [0.5, 0, 0.1, 0.2, 0.3, 0.2])
    names = [ob["name"] for ob in scene.obstacles]
    assert names == ["crate", "box1", "cylinder2", "ball"]
    assert scene.obstacles[2]["length"] == pytest.approx(0.4)
    assert simpnet.Scene().boxes.shape == (0, 6)
    assert "2 boxes" in repr(scene)


def test_quaternion_is_normalised():
    scene = simpnet.Scene()
    scene.add_box([0, 0, 0], [1, 1, 1], quat_xyzw=[0, 0, 0, 2.0])
    np.testing.assert_allclose(scene.obstacles[0]["quat_xyzw"], [0, 0, 0, 1])


def test_json_round_trip(tmp_path):
    scene = make_scene()
    path = tmp_path / "scene.json"
    scene.save(path)
    loaded = simpnet.Scene.load(path)
    assert loaded == scene
    assert loaded.obstacles == scene.obstacles
    assert simpnet.Scene.from_dict(json.loads(path.read_text())) == scene
    assert scene.copy() == scene and scene.copy() is not scene
    assert not list(tmp_path.glob(".*tmp"))  # no temporary file left behind


@pytest.mark.parametrize("call, message", [
    (lambda s: s.add_box([0, 0, 0], [0, 1, 1]), "size: expected 3 finite full extents > 0"),
    (lambda s: s.add_box([0, 0, 0], [-1, 1, 1]), "size: expected"),
    (lambda s: s.add_box([0, 0, np.nan], [1, 1, 1]), "center: expected finite"),
    (lambda s: s.add_box([0, 0], [1, 1, 1]), r"center: expected shape \(3,\)"),
    (lambda s: s.add_box([0, 0, 0], [1, 1, 1], quat_xyzw=[0, 0, 0, 0]), "quat_xyzw: expected a finite, non-zero"),
    (lambda s: s.add_box([0, 0, 0], [1, 1, 1], quat_xyzw=[0, 0, 1]), r"quat_xyzw: expected shape \(4,\)"),
    (lambda s: s.add_cylinder([0, 0, 0], 0.0, 1.0), "radius: expected a finite value > 0"),
    (lambda s: s.add_cylinder([0, 0, 0], 0.1, -1.0), "length: expected a finite value > 0"),
    (lambda s: s.add_sphere([0, 0, 0], float("inf")), "radius: expected a finite value > 0"),
])
def test_bad_obstacles(call, message):
    scene = simpnet.Scene()
    with pytest.raises(ValueError, match=message):
        call(scene)
    assert len(scene) == 0


@pytest.mark.parametrize("data, message", [
    ([], "data: expected a dict"),
    ({"obstacles": 3}, r"data\['obstacles'\]: expected a list"),
    ({"format": "other", "obstacles": []}, "data: expected format"),
    ({"version": 99, "obstacles": []}, "unsupported scene version"),
    ({"obstacles": [{"type": "cone"}]}, r"\['type'\]: expected 'box'"),
    ({"obstacles": [{"type": "box", "center": [0, 0, 0]}]}, "missing key 'size'"),
    ({"obstacles": [{"type": "box", "center": [0, 0, 0], "size": [1, 1, -1]}]}, r"\[0\]: size: expected"),
    ({"obstacles": [{"type": "sphere", "center": [0, 0, 0], "radius": "big"}]}, r"\['radius'\]: expected a finite number"),
    ({"obstacles": [{"type": "box", "center": "abc", "size": [1, 1, 1]}]}, "center"),
    ({"obstacles": ["box"]}, r"\[0\]: expected a dict"),
])
def test_bad_dicts(data, message):
    with pytest.raises(ValueError, match=message):
        simpnet.Scene.from_dict(data)


def test_bad_files(tmp_path):
    with pytest.raises(FileNotFoundError):
        simpnet.Scene.load(tmp_path / "missing.json")
    truncated = tmp_path / "truncated.json"
    make_scene().save(truncated)
    truncated.write_text(truncated.read_text()[:40])
    with pytest.raises(ValueError, match="not valid scene JSON"):
        simpnet.Scene.load(truncated)
    binary = tmp_path / "binary.json"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(ValueError, match="not valid scene JSON"):
        simpnet.Scene.load(binary)


def test_failed_save_keeps_the_old_file(tmp_path, monkeypatch):
    path = tmp_path / "scene.json"
    make_scene().save(path)
    before = path.read_text()

    def boom(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(json, "dumps", boom)
    with pytest.raises(RuntimeError):
        simpnet.Scene().save(path)
    assert path.read_text() == before
