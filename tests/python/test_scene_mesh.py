"""Mesh obstacles: Scene.add_mesh / add_mesh_file, both backends on the triangles (not the
bounding box), JSON round trip, MoveIt meshes, drawing, and the planners that refuse them."""

import json

import numpy as np
import pytest
import yaml

import simpnet
from simpnet import viz
from simpnet.io import load_moveit_request, load_moveit_scene

BACKENDS = ("fcl", "spheres")


def box_arrays(lo, hi, first=0):
    """The 8 corners and 12 triangles of the box [lo, hi] (indices offset by ``first``)."""
    corners = np.array([[hi[0] if i & 1 else lo[0], hi[1] if i & 2 else lo[1], hi[2] if i & 4 else lo[2]]
                        for i in range(8)])
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    tris = [(a, b, c) for a, b, c, d in quads] + [(a, c, d) for a, b, c, d in quads]
    return corners, np.array(tris) + first


def l_arrays():
    """An L of two 4 cm bars along x and y, 0.4 m long: its bounding box is mostly empty."""
    v1, t1 = box_arrays([0, 0, 0], [0.4, 0.04, 0.04])
    v2, t2 = box_arrays([0, 0.04, 0], [0.04, 0.4, 0.04], first=8)
    return np.vstack([v1, v2]), np.vstack([t1, t2])


YAW = 0.5
CENTER = np.array([0.1, -0.2, 0.3])
QUAT = [0.0, 0.0, float(np.sin(YAW / 2)), float(np.cos(YAW / 2))]


def to_world(p):
    c, s = np.cos(YAW), np.sin(YAW)
    return CENTER + np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ np.asarray(p, dtype=float)


def l_scene():
    scene = simpnet.Scene()
    v, t = l_arrays()
    scene.add_mesh(v, t, CENTER, QUAT, name="ell")
    return scene


@pytest.fixture(scope="module")
def probe():
    """Three prismatic joints (x, y, z) carrying a 2 cm sphere: q is where the sphere is."""
    xml = '<?xml version="1.0"?>\n<robot name="probe"><link name="base"/>'
    parent = "base"
    for i, axis in enumerate(("1 0 0", "0 1 0", "0 0 1")):
        link = "tool" if i == 2 else f"slide{i}"
        xml += (f'<joint name="j{i}" type="prismatic"><parent link="{parent}"/><child link="{link}"/>'
                f'<axis xyz="{axis}"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')
        geometry = '<collision><geometry><sphere radius="0.02"/></geometry></collision>' if i == 2 else ""
        xml += f'<link name="{link}">{geometry}</link>'
        parent = link
    return simpnet.Robot.from_urdf_string(xml + "</robot>")


def verdicts(robot, scene, p_mesh):
    q = to_world(p_mesh)
    out = {b: simpnet.CollisionChecker(robot, scene, backend=b).is_valid(q) for b in BACKENDS}
    assert out["fcl"] == out["spheres"], (p_mesh, out)
    return out["fcl"]


def test_mesh_collides_where_its_triangles_are(probe):
    scene = l_scene()
    ob = scene.obstacles[0]
    assert ob["type"] == "mesh" and ob["name"] == "ell" and len(ob["triangles"]) == 24
    assert scene.boxes.shape == (0, 6) and "1 mesh" in repr(scene)
    assert verdicts(probe, scene, [0.3, 0.3, 0.02])        # inside the bounding box, off the L
    assert not verdicts(probe, scene, [0.3, 0.02, 0.02])   # inside a bar
    assert not verdicts(probe, scene, [0.3, 0.055, 0.02])  # 1.5 cm from a face, radius 2 cm
    assert verdicts(probe, scene, [0.3, 0.065, 0.02])      # 2.5 cm from it


def test_spheres_backend_agrees_with_fcl_among_meshes(robot):
    scene = simpnet.Scene()
    v, t = l_arrays()
    scene.add_mesh(v * 1.5, t, [0.2, 0.1, 0.2], [0.0, float(np.sin(0.2)), 0.0, float(np.cos(0.2))])
    plate = np.array([[-0.3, -0.3, 0], [0.3, -0.3, 0], [0.3, 0.3, 0], [-0.3, 0.3, 0]])
    scene.add_mesh(plate, [[0, 1, 2], [0, 2, 3]], [-0.3, 0.3, 0.5], [0.3, 0.3, 0.0, 0.9])
    rng = np.random.default_rng(4)
    qs = rng.uniform(robot.lower, robot.upper, size=(2000, robot.dof))
    fast = simpnet.CollisionChecker(robot, scene, backend="spheres").is_valid_batch(qs)
    exact = simpnet.CollisionChecker(robot, scene, backend="fcl").is_valid_batch(qs)
    assert np.array_equal(fast, exact)
    assert 200 < exact.sum() < 1800  # both verdicts occur


def test_json_round_trip_keeps_the_triangles(tmp_path, probe):
    scene = l_scene()
    scene.add_box([0.5, 0.5, 0.1], [0.1, 0.1, 0.1], name="crate")
    scene.save(tmp_path / "scene.json")
    data = json.loads((tmp_path / "scene.json").read_text())
    mesh = data["obstacles"][0]
    assert mesh["type"] == "mesh" and np.array_equal(mesh["triangles"], l_arrays()[1])
    assert np.allclose(mesh["vertices"], l_arrays()[0]) and np.allclose(mesh["quat_xyzw"], QUAT)
    loaded = simpnet.Scene.load(tmp_path / "scene.json")
    assert loaded == scene and loaded.copy() == scene
    assert verdicts(probe, loaded, [0.3, 0.3, 0.02]) and not verdicts(probe, loaded, [0.3, 0.02, 0.02])
    # A file written before meshes existed (no mesh keys anywhere) loads as before.
    old = {"format": "simpnet.scene", "version": 1,
           "obstacles": [{"type": "box", "name": "b", "center": [0, 0, 0], "size": [1, 1, 1]}]}
    assert len(simpnet.Scene.from_dict(old)) == 1


@pytest.mark.parametrize("edit, message", [
    (lambda m: m.update(triangles=[[0, 1, 99]]), r"obstacles'\]\[0\]: triangles: row 0 indexes vertex 99"),
    (lambda m: m.update(triangles=[[0.0, 1.0, 2.0]]), "triangles: expected integers"),
    (lambda m: m.update(vertices=[[0, 0, True]] * 16), r"\['vertices'\]: expected numbers"),
    (lambda m: m.update(vertices=[[0, 0]] * 16), r"vertices: expected an \(n, 3\) array"),
    (lambda m: m.pop("triangles"), "missing key 'triangles'"),
    (lambda m: m.update(scale=2), "unknown keys"),
])
def test_bad_mesh_dicts(edit, message):
    data = l_scene().to_dict()
    edit(data["obstacles"][0])
    with pytest.raises(ValueError, match=message):
        simpnet.Scene.from_dict(data)


@pytest.mark.parametrize("call, message", [
    (lambda s, v, t: s.add_mesh(v[:, :2], t), r"vertices: expected an \(n, 3\) array"),
    (lambda s, v, t: s.add_mesh(np.where(v == 0.4, np.nan, v), t), "vertices: expected finite"),
    (lambda s, v, t: s.add_mesh(v * 1e7, t), "within 1e6 m"),
    (lambda s, v, t: s.add_mesh(v, t[:, :2]), r"triangles: expected shape \(M, 3\)"),
    (lambda s, v, t: s.add_mesh(v, np.zeros((0, 3), dtype=int)), r"triangles: expected an \(m, 3\) array"),
    (lambda s, v, t: s.add_mesh(v, t - 1), "triangles: row 0 indexes vertex -1"),
    (lambda s, v, t: s.add_mesh(v, t * 1.0), "triangles: expected integers"),
    (lambda s, v, t: s.add_mesh(v, [[0, 0, 1], [2, 2, 2]]), "every triangle has zero area"),
    (lambda s, v, t: s.add_mesh(v, t, center=[0, 0, np.inf]), "center: expected finite"),
    (lambda s, v, t: s.add_mesh(v, t, quat_xyzw=[0, 0, 0, 0]), "quat_xyzw: expected a finite, non-zero"),
    (lambda s, v, t: s.add_mesh_file("no/such/mesh.stl"), "filename: mesh file '.*no/such/mesh.stl' cannot be opened"),
    (lambda s, v, t: s.add_mesh_file("package://props/x.stl"), "package 'props' is not in package_dirs"),
    (lambda s, v, t: s.add_mesh_file(3), "filename: expected a path"),
])
def test_bad_meshes_name_the_argument(call, message):
    v, t = l_arrays()
    with pytest.raises(ValueError, match=message):
        call(simpnet.Scene(), v, t)


def test_mesh_file_obstacle(tmp_path, probe):
    v, t = l_arrays()
    lines = [f"v {x} {y} {z}" for x, y, z in v] + [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in t]
    (tmp_path / "ell.obj").write_text("\n".join(lines) + "\n")
    scene = simpnet.Scene()
    scene.add_mesh_file(tmp_path / "ell.obj", CENTER, QUAT, name="ell")
    scene.add_mesh_file("package://props/ell.obj", scale=[2, 2, 2], package_dirs={"props": tmp_path})
    assert np.allclose(np.max(scene.obstacles[1]["vertices"], axis=0), [0.8, 0.8, 0.08])
    assert len(scene.obstacles[0]["triangles"]) == 24
    assert verdicts(probe, scene, [0.3, 0.3, 0.02]) and not verdicts(probe, scene, [0.3, 0.02, 0.02])


def _mesh_msg(vertices, triangles):
    """A shape_msgs/Mesh: geometry_msgs/Point vertices, MeshTriangle vertex_indices."""
    return {"vertices": [{"x": float(x), "y": float(y), "z": float(z)} for x, y, z in vertices],
            "triangles": [{"vertex_indices": [int(i) for i in tri]} for tri in triangles]}


def _scene_msg():
    """A PlanningScene with one CollisionObject holding a box primitive and the L as a mesh, the
    object yawed by YAW at CENTER, the mesh offset 0.1 m along the object's x."""
    v, t = l_arrays()
    pose = {"position": dict(zip("xyz", map(float, CENTER))),
            "orientation": dict(zip("xyzw", QUAT))}
    return {"name": "mesh_scene", "world": {"collision_objects": [{
        "header": {"frame_id": "world"}, "id": "thing", "pose": pose, "operation": 0,
        "primitives": [{"type": 1, "dimensions": [0.1, 0.1, 0.1]}],
        "primitive_poses": [{"position": {"x": 0.0, "y": 0.0, "z": 1.0}}],
        "meshes": [_mesh_msg(v, t)],
        "mesh_poses": [{"position": {"x": 0.1, "y": 0.0, "z": 0.0},
                        "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}]}]}}


def test_moveit_mesh_loads_to_its_triangles_and_pose(tmp_path):
    (tmp_path / "scene.yaml").write_text(yaml.safe_dump(_scene_msg()))
    scene = load_moveit_scene(tmp_path / "scene.yaml")
    box, mesh = scene.obstacles
    assert box["name"] == "thing/0" and mesh["name"] == "thing/1" and mesh["type"] == "mesh"
    v, t = l_arrays()
    assert np.allclose(mesh["vertices"], v) and np.array_equal(mesh["triangles"], t)
    assert np.allclose(mesh["center"], to_world([0.1, 0.0, 0.0]))
    assert np.allclose(np.abs(mesh["quat_xyzw"]), np.abs(QUAT))
    assert np.allclose(box["center"], CENTER + [0, 0, 1.0])


@pytest.mark.parametrize("edit, match", [
    (lambda o: o["meshes"][0]["triangles"][3]["vertex_indices"].__setitem__(1, 16),
     r"'thing'\)\.meshes\[0\]\.triangles\[3\]\.vertex_indices: expected indices in \[0, 16\)"),
    (lambda o: o["meshes"][0]["triangles"][0]["vertex_indices"].append(3), r"triangles\[0\].*expected 3 vertex indices"),
    (lambda o: o["meshes"][0]["vertices"].__setitem__(2, [0.1, 0.2]), r"'thing'\)\.meshes\[0\]\.vertices\[2\]: .*2 values"),
    (lambda o: o["meshes"][0]["vertices"][2].update(w=1.0), r"vertices\[2\]: Point has no field 'w'"),
    (lambda o: o["meshes"][0]["vertices"][2].update(x="near"), r"vertices\[2\]\.x: expected a finite number"),
    (lambda o: o.update(mesh_poses=[]), r"'thing'\): 1 meshes but 0 mesh_poses"),
    (lambda o: o["meshes"][0].update(triangles=[]), r"meshes\[0\]\.triangles: expected at least one triangle"),
    (lambda o: o["meshes"][0].update(faces=[]), r"meshes\[0\]: Mesh has no field 'faces'"),
    (lambda o: o["meshes"][0]["triangles"][0].update(vertex_indices=[0, 0, 0]) or
     o["meshes"][0].update(triangles=o["meshes"][0]["triangles"][:1]), r"'thing'\)\.meshes\[0\]: .*zero area"),
])
def test_malformed_moveit_meshes_name_the_object_and_field(tmp_path, edit, match):
    msg = _scene_msg()
    edit(msg["world"]["collision_objects"][0])
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(msg))
    with pytest.raises(ValueError, match=match):
        load_moveit_scene(tmp_path / "bad.yaml")


def test_rrt_connect_solves_around_a_moveit_mesh_wall(tmp_path, robot, data_dir):
    # The fixture's problem with its wall box replaced by the same wall as 12 triangles.
    msg = yaml.safe_load((data_dir / "moveit" / "scene0001.yaml").read_text())
    wall = msg["world"]["collision_objects"][0]
    assert wall["id"] == "wall"
    v, t = box_arrays([-0.1, -0.05, -0.2], [0.1, 0.05, 0.2])
    wall.update(primitives=[], primitive_poses=[], meshes=[_mesh_msg(v, t)],
                mesh_poses=[{"position": {"x": -0.6, "y": 0.0, "z": 0.45}}])
    (tmp_path / "scene.yaml").write_text(yaml.safe_dump(msg))
    scene = load_moveit_scene(tmp_path / "scene.yaml")
    assert scene.obstacles[0]["type"] == "mesh"
    start, goal = load_moveit_request(data_dir / "moveit" / "request0001.yaml", robot)
    for backend in BACKENDS:
        checker = simpnet.CollisionChecker(robot, scene, backend=backend)
        assert not checker.check_motion(start, goal, 0.05)  # the mesh wall is in the way
        result = simpnet.plan(start, goal, checker, "rrt-connect", seed=0)
        assert result.success and checker.check_path(result.path, 0.01)


def test_drawings_show_the_triangles(tmp_path, robot):
    scene = l_scene()
    data = viz.scene_data(scene, np.zeros(robot.dof), robot=robot)
    (ob,) = data["mesh"]["obstacles"]
    assert len(ob["faces"]) == 24  # the L's triangles, not a bounding box's 6 faces
    assert np.allclose(ob["vertices"], [to_world(p) for p in l_arrays()[0]], atol=1e-4)
    out = viz.plot_plan(scene, np.zeros(robot.dof), tmp_path / "mesh.png", robot=robot)
    assert out.is_file()


def test_faces_of_different_sizes_are_drawn_padded_with_their_own_vertices():
    """matplotlib pads a ragged face list with uninitialised memory (CI once failed on the
    overflow warning its garbage raised); the drawing passes it padded and masked instead."""
    from simpnet.viz.static import uniform_faces

    tri = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    quad = np.arange(12.0).reshape(4, 3)
    faces = uniform_faces([tri, quad])
    assert faces.shape == (2, 4, 3) and np.isfinite(faces.data).all()
    assert faces.mask[0, 3].all() and not faces.mask[0, :3].any() and not faces.mask[1].any()
    assert np.array_equal(faces.data[0], [*tri, tri[-1]]) and np.array_equal(faces.data[1], quad)


def test_neural_planning_refuses_meshes_unless_told_what_the_network_sees(robot):
    scene = l_scene()
    q = np.zeros(robot.dof)
    with pytest.raises(ValueError, match=r"obstacle 0 \('ell'\) is a mesh.*pass obstacles="):
        simpnet.plan(q, q, scene, "simpnet", robot=robot)
