import json
import shutil
import subprocess

import numpy as np
import pytest

import simpnet
from simpnet import viz, workspaces

matplotlib_image = pytest.importorskip("matplotlib.image")

# The arm's orange in the pictures, shaded: red high, green about half of it, hardly any blue.
def orange_pixels(rgb):
    rgb = np.asarray(rgb, dtype=float)
    if rgb.max() <= 1.0:
        rgb = rgb * 255.0
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return int(np.count_nonzero((r > 100) & (g > 0.35 * r) & (g < 0.75 * r) & (b < 0.25 * r)))


@pytest.fixture(scope="module")
def scene():
    return workspaces.generate("complex", 3)


@pytest.fixture(scope="module")
def paths(robot, scene):
    queries = workspaces.sample_queries(robot, scene, 2, seed=1)
    return [np.linspace(start, goal, 12) for start, goal in queries]


def read_png(path):
    image = matplotlib_image.imread(str(path))
    assert image.ndim == 3 and image.shape[0] > 100 and image.shape[1] > 100
    return image[..., :3]


def test_plot_plan_pictures_differ_between_paths(tmp_path, robot, scene, paths):
    first = viz.plot_plan(scene, paths[0], tmp_path / "a.png", robot=robot, title="first")
    second = viz.plot_plan(scene, paths[1], tmp_path / "sub" / "b.png", robot=robot)
    assert first == tmp_path / "a.png" and second.is_file()
    a, b = read_png(first), read_png(second)
    assert a.std() > 0.05  # not a blank picture
    assert a.shape == b.shape and np.abs(a - b).sum() > 100.0
    # The in-between poses are orange, the start green, the goal red.
    assert orange_pixels(a) > 200


def test_plot_plan_waypoint_choices_and_single_pose(tmp_path, robot, scene, paths):
    q = paths[0]
    viz.plot_plan(scene, q, tmp_path / "rows.png", robot=robot, waypoints=[0, 5, -1])
    viz.plot_plan(scene, q, tmp_path / "three.png", robot=robot, waypoints=3)
    single = read_png(viz.plot_plan(scene, q[0], tmp_path / "one.png", robot=robot))
    assert orange_pixels(single) > 200  # a lone pose is drawn in the arm colour
    with pytest.raises(ValueError, match="waypoints"):
        viz.plot_plan(scene, q, tmp_path / "bad.png", robot=robot, waypoints=[0, 99])
    with pytest.raises(ValueError, match="waypoints"):
        viz.plot_plan(scene, q, tmp_path / "bad.png", robot=robot, waypoints=1)


def test_bad_inputs_name_the_argument(tmp_path, robot, scene, paths):
    with pytest.raises(ValueError, match=r"path: expected shape \(N, 6\)"):
        viz.plot_plan(scene, np.zeros((3, 5)), tmp_path / "x.png", robot=robot)
    with pytest.raises(ValueError, match="path: contains NaN"):
        viz.export_html(scene, np.full((2, 6), np.nan), tmp_path / "x.html", robot=robot)
    with pytest.raises(ValueError, match="out_png"):
        viz.plot_plan(scene, paths[0], tmp_path / "x.jpg", robot=robot)
    with pytest.raises(ValueError, match="out_gif_or_mp4"):
        viz.animate_plan(scene, paths[0], tmp_path / "x.png", robot=robot)
    with pytest.raises(ValueError, match="fps"):
        viz.animate_plan(scene, paths[0], tmp_path / "x.gif", robot=robot, fps=0)
    with pytest.raises(ValueError, match="scene"):
        viz.plot_plan("not a scene", paths[0], tmp_path / "x.png", robot=robot)
    with pytest.raises(ValueError, match="robot"):
        viz.plot_plan(scene, paths[0], tmp_path / "x.png", robot="ur5e")
    with pytest.raises(ValueError, match="output"):
        viz.show(scene, paths[0], tmp_path / "x.txt", robot=robot)


def test_plot_joints(tmp_path, robot, paths):
    out = viz.plot_joints(paths[0], tmp_path / "joints.png", robot=robot, title="joints")
    a = read_png(out)
    b = read_png(viz.plot_joints(paths[1], tmp_path / "joints2.png", robot=robot))
    assert a.std() > 0.01 and np.abs(a - b).sum() > 100.0


def test_animate_gif(tmp_path, robot, scene, paths):
    from PIL import Image

    out = viz.animate_plan(scene, paths[0], tmp_path / "motion.gif", robot=robot, fps=10, frames=6)
    with Image.open(out) as gif:
        assert gif.n_frames == 6
        first = np.asarray(gif.convert("RGB"), dtype=float)
        gif.seek(gif.n_frames - 1)
        last = np.asarray(gif.convert("RGB"), dtype=float)
    assert orange_pixels(first) > 200
    assert np.abs(first - last).sum() > 1000.0  # the arm moved


def test_animate_mp4_needs_ffmpeg(tmp_path, robot, scene, paths):
    if shutil.which("ffmpeg") is None:
        with pytest.raises(RuntimeError, match="ffmpeg"):
            viz.animate_plan(scene, paths[0], tmp_path / "motion.mp4", robot=robot)
    else:
        out = viz.animate_plan(scene, paths[0], tmp_path / "motion.mp4", robot=robot, frames=4)
        assert out.stat().st_size > 0


def test_export_html_is_standalone_and_holds_the_scene(tmp_path, robot, scene, paths):
    out = viz.export_html(scene, paths[0], tmp_path / "plan.html", robot=robot, title="a <plan>")
    text = out.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    assert "<script src" not in text and "http://" not in text and "https://" not in text
    assert "a &lt;plan&gt;" in text
    for ob in scene.obstacles:
        assert ob["name"] in text
    data = viz.read_html_data(out)
    assert data["scene"] == json.loads(json.dumps(scene.to_dict()))
    np.testing.assert_allclose(data["path"], paths[0], atol=1e-7)
    assert data["robot"]["link_names"] == robot.link_names
    assert len(data["frames"]) >= len(paths[0]) and len(data["frames"][0]) == len(robot.link_names)
    # The first frame's link poses are the robot's own forward kinematics.
    frames = robot.link_frames(paths[0][0])
    np.testing.assert_allclose(np.array(data["frames"][0]).reshape(-1, 3, 4), frames[:, :3, :], atol=1e-4)
    # Scene data that would close the script block is escaped.
    odd = simpnet.Scene()
    odd.add_box([0.5, 0, 0.2], [0.1, 0.1, 0.1], name="</script><b>")
    odd_out = viz.export_html(odd, paths[0], tmp_path / "odd.html", robot=robot)
    assert viz.read_html_data(odd_out)["scene"]["obstacles"][0]["name"] == "</script><b>"


def _chromium():
    return shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.skipif(_chromium() is None, reason="chromium is not installed")
def test_html_screenshot_shows_the_arm(tmp_path, robot, scene, paths):
    page = viz.export_html(scene, paths[0], tmp_path / "plan.html", robot=robot)
    shot = tmp_path / "shot.png"
    cmd = [_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
           f"--user-data-dir={tmp_path / 'profile'}", "--window-size=800,600",
           f"--screenshot={shot}", page.resolve().as_uri()]
    subprocess.run(cmd, check=True, timeout=120, capture_output=True)
    image = read_png(shot)
    count = orange_pixels(image)
    assert 500 < count < 0.25 * image.shape[0] * image.shape[1], count


def test_any_urdf_robot(tmp_path, scene, seven_urdf):
    seven = simpnet.Robot.from_urdf(seven_urdf)
    q = np.linspace(np.zeros(7), np.full(7, 0.8), 5)
    image = read_png(viz.plot_plan(scene, q, tmp_path / "seven.png", robot=seven))
    assert orange_pixels(image) > 50
    viz.plot_joints(q, tmp_path / "seven_joints.png", robot=seven)
    data = viz.read_html_data(viz.export_html(scene, q, tmp_path / "seven.html", robot=seven))
    assert data["robot"]["dof"] == 7
    assert {part["link"] for part in data["mesh"]["links"]} == set(range(len(seven.link_names)))


def test_show_dispatches_by_suffix(tmp_path, robot, scene, paths):
    assert viz.show(scene, paths[0], tmp_path / "s.png", robot=robot).suffix == ".png"
    assert viz.show(scene, None, tmp_path / "s.html", robot=robot).is_file()
    assert viz.read_html_data(tmp_path / "s.html")["path"] == [[0.0] * 6]


def test_load_path(tmp_path, paths):
    csv = tmp_path / "p.csv"
    np.savetxt(csv, paths[0], delimiter=",", header="a,b,c,d,e,f")
    np.testing.assert_allclose(viz.load_path(csv), paths[0])
    plan = tmp_path / "p.json"
    plan.write_text(json.dumps({"status": "solved", "path": paths[1].tolist()}))
    np.testing.assert_allclose(viz.load_path(plan), paths[1])
    demo = tmp_path / "demo.json"
    demo.write_text(json.dumps({"plans": {"simpnet": {"status": "failed", "path": []},
                                          "rrt-connect": {"status": "solved", "path": paths[0].tolist()}}}))
    np.testing.assert_allclose(viz.load_path(demo), paths[0])
    np.testing.assert_allclose(viz.load_path(demo, planner="rrt-connect"), paths[0])
    with pytest.raises(ValueError, match="planner"):
        viz.load_path(demo, planner="nope")
    with pytest.raises(FileNotFoundError, match="file"):
        viz.load_path(tmp_path / "missing.csv")


def test_viewer_builds_scene_and_plays_back(robot, scene, paths):
    pytest.importorskip("viser")
    viewer = viz.serve(scene, paths[0], robot=robot, port=0, block=False)
    try:
        assert viewer.server.get_host() == "127.0.0.1"
        assert viewer.server.get_port() > 0
        assert viewer.n_frames >= len(paths[0])
        last = viewer.n_frames - 1
        viewer.set_frame(last)
        assert viewer.current == last and int(viewer.slider.value) == last
        frames = robot.link_frames(viewer.frames[last])
        for node, pose in zip(viewer._link_nodes, frames):
            np.testing.assert_allclose(node.position, pose[:3, 3], atol=1e-6)
        viewer.set_frame(10**6)
        assert viewer.current == last
        viewer.set_playing(True)  # from the end, playing starts over
        assert viewer.playing and viewer.current == 0
        viewer.set_playing(False)
        assert viewer.play_button.label == "Play"
    finally:
        viewer.close()
        viewer.server.stop()


def test_show_draws_the_collision_spheres(tmp_path, robot, scene):
    # One mesh part per collision sphere, on its link, centred where the sphere model says.
    data = viz.read_html_data(viz.show(scene, None, tmp_path / "spheres.html", robot=robot,
                                       geometry="spheres"))
    model = robot.collision_spheres
    parts = data["mesh"]["links"]
    assert len(parts) == sum(len(link["radii"]) for link in model)
    expected = [(li, c) for li, link in enumerate(model) for c in np.asarray(link["centers"]).reshape(-1, 3)]
    for part, (li, centre) in zip(parts, expected):
        assert part["link"] == li
        np.testing.assert_allclose(np.asarray(part["vertices"]).mean(axis=0), centre, atol=1e-3)
    primitives = viz.read_html_data(viz.show(scene, None, tmp_path / "prims.html", robot=robot))
    assert len(primitives["mesh"]["links"]) != len(parts)
    with pytest.raises(ValueError, match="geometry"):
        viz.show(scene, None, tmp_path / "bad.html", robot=robot, geometry="voxels")
    assert not (tmp_path / "bad.html").exists()
    from typer.testing import CliRunner
    from simpnet.cli import app
    res = CliRunner().invoke(app, ["show", "--spheres", "--output", str(tmp_path / "cli.html")])
    assert res.exit_code == 0, res.output
    assert len(viz.read_html_data(tmp_path / "cli.html")["mesh"]["links"]) == len(parts)
