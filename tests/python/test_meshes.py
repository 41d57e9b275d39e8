"""Mesh collision geometry from Python: STL/OBJ/DAE links load (package_dirs, base_dir), are
listed in collision_shapes/link_shapes, collide where the triangles are under both backends, and
every bad mesh is a ValueError naming the link and the file."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

import simpnet


def box_triangles(lo, hi) -> np.ndarray:
    """(12, 3, 3): the triangles of the box [lo, hi]."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    corner = [np.where([(i >> k) & 1 for k in range(3)], hi, lo) for i in range(8)]
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    return np.array([[corner[a], corner[b], corner[c]] for a, b, c, d in quads
                     for a, b, c in ((a, b, c), (a, c, d))])


# An L of two 4 cm bars, 0.4 m along x and y: its bounding box is mostly empty.
L_SHAPE = np.concatenate([box_triangles([0, 0, 0], [0.4, 0.04, 0.04]),
                          box_triangles([0, 0.04, 0], [0.04, 0.4, 0.04])])


def write_stl(path: Path, tris: np.ndarray) -> Path:
    with open(path, "wb") as f:
        f.write(b"binary stl from test_meshes".ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for t in tris:
            f.write(struct.pack("<12fH", 0, 0, 0, *np.asarray(t, float).ravel(), 0))
    return path


def write_ascii_stl(path: Path, tris: np.ndarray) -> Path:
    lines = ["solid l"]
    for t in tris:
        lines += [" facet normal 0 0 0", "  outer loop"]
        lines += [f"   vertex {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in t]
        lines += ["  endloop", " endfacet"]
    path.write_text("\n".join(lines + ["endsolid l", ""]))
    return path


def write_obj(path: Path, tris: np.ndarray) -> Path:
    v = [f"v {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in tris.reshape(-1, 3)]
    f = [f"f {3 * i + 1} {3 * i + 2} {3 * i + 3}" for i in range(len(tris))]
    path.write_text("\n".join(v + f) + "\n")
    return path


def write_dae(path: Path, tris: np.ndarray, unit: float = 1.0) -> Path:
    pts = " ".join(repr(float(c) / unit) for c in tris.ravel())
    n = len(tris)
    path.write_text(f"""<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<asset><unit name="u" meter="{unit}"/><up_axis>Z_UP</up_axis></asset>
<library_geometries><geometry id="g"><mesh>
<source id="p"><float_array id="pa" count="{9 * n}">{pts}</float_array>
<technique_common><accessor source="#pa" count="{3 * n}" stride="3"><param name="X" type="float"/>
<param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
<triangles count="{n}"><input semantic="VERTEX" source="#v" offset="0"/>
<p>{" ".join(str(i) for i in range(3 * n))}</p></triangles>
</mesh></geometry></library_geometries>
<library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node>
</visual_scene></library_visual_scenes><scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
""")
    return path


def mesh_urdf(mesh: str) -> str:
    """One yaw joint at the origin; link 'arm' carries `mesh` (a <mesh .../> element)."""
    return ('<robot name="meshbot"><link name="base"/>'
            '<joint name="yaw" type="revolute"><parent link="base"/><child link="arm"/>'
            '<axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>'
            f'<link name="arm"><collision><geometry>{mesh}</geometry></collision></link></robot>')


def load(tmp_path: Path, mesh: str, **kw) -> simpnet.Robot:
    urdf = tmp_path / "robot.urdf"
    urdf.write_text(mesh_urdf(mesh))
    return simpnet.Robot.from_urdf(urdf, self_collision_samples=0, **kw)


def box_free(robot, center, side, yaw=0.0, backend="fcl") -> bool:
    scene = simpnet.Scene()
    scene.add_box(center, [side] * 3)
    return simpnet.CollisionChecker(robot, scene, backend=backend).is_valid([yaw])


@pytest.mark.parametrize("backend", ["fcl", "spheres"])
def test_stl_link_collides_where_the_mesh_is(tmp_path, backend):
    write_stl(tmp_path / "l.stl", L_SHAPE)
    robot = load(tmp_path, '<mesh filename="l.stl"/>')
    assert box_free(robot, [0.3, 0.3, 0.02], 0.05, backend=backend)        # in the bounding box
    assert not box_free(robot, [0.3, 0.05, 0.02], 0.03, backend=backend)   # on the x bar
    assert not box_free(robot, [0.02, 0.3, 0.05], 0.03, backend=backend)   # on the y bar
    assert not box_free(robot, [-0.02, 0.3, 0.02], 0.06, yaw=np.pi / 2, backend=backend)
    assert box_free(robot, [0.3, 0.05, 0.02], 0.03, yaw=np.pi / 2, backend=backend)


def test_collision_shapes_list_the_mesh(tmp_path):
    path = write_stl(tmp_path / "l.stl", L_SHAPE)
    robot = load(tmp_path, '<mesh filename="l.stl" scale="2 1 0.5"/>')
    (shape,) = robot.collision_shapes
    assert shape["type"] == "mesh" and shape["link"] == "arm" and shape["frame"] == "arm"
    assert Path(shape["file"]) == path
    assert shape["scale"] == [2.0, 1.0, 0.5]
    assert shape["n_triangles"] == len(L_SHAPE) == shape["triangles"].shape[0]
    assert shape["n_vertices"] == shape["vertices"].shape[0] < 3 * len(L_SHAPE)  # shared vertices
    np.testing.assert_allclose(shape["vertices"].max(axis=0), [0.8, 0.4, 0.02], atol=1e-6)
    np.testing.assert_allclose(shape["pose"], np.eye(4))
    (link_shape,) = robot.link_shapes[1]
    assert link_shape["type"] == "mesh" and link_shape["n_triangles"] == len(L_SHAPE)
    assert robot.link_shapes[0] == []
    spheres = robot.collision_spheres
    assert spheres[1]["mesh_overshoot"] > 0 and spheres[0]["mesh_overshoot"] == 0
    assert len(spheres[1]["radii"]) > 0


@pytest.mark.parametrize("writer,name", [(write_ascii_stl, "l.stl"), (write_obj, "l.obj"),
                                         (write_dae, "l.dae")])
def test_other_formats_load_the_same_triangles(tmp_path, writer, name):
    writer(tmp_path / name, L_SHAPE)
    robot = load(tmp_path, f'<mesh filename="{name}"/>')
    (shape,) = robot.collision_shapes
    assert shape["n_triangles"] == len(L_SHAPE)
    np.testing.assert_allclose(shape["vertices"].min(axis=0), [0, 0, 0], atol=1e-6)
    np.testing.assert_allclose(shape["vertices"].max(axis=0), [0.4, 0.4, 0.04], atol=1e-6)
    assert not box_free(robot, [0.3, 0.05, 0.02], 0.03)


def test_dae_unit_is_applied(tmp_path):
    write_dae(tmp_path / "mm.dae", L_SHAPE, unit=0.001)
    (shape,) = load(tmp_path, '<mesh filename="mm.dae"/>').collision_shapes
    np.testing.assert_allclose(shape["vertices"].max(axis=0), [0.4, 0.4, 0.04], atol=1e-6)


def test_package_dirs_and_base_dir(tmp_path):
    pkg = tmp_path / "share" / "arm_description"
    (pkg / "meshes").mkdir(parents=True)
    write_obj(pkg / "meshes" / "l.obj", L_SHAPE)
    mesh = '<mesh filename="package://arm_description/meshes/l.obj"/>'
    robot = load(tmp_path, mesh, package_dirs={"arm_description": pkg})  # a Path value
    assert Path(robot.collision_shapes[0]["file"]) == pkg / "meshes" / "l.obj"
    assert not box_free(robot, [0.3, 0.05, 0.02], 0.03)
    text = simpnet.Robot.from_urdf_string(mesh_urdf(mesh), package_dirs={"arm_description": str(pkg)},
                                          self_collision_samples=0)
    assert text.collision_shapes[0]["n_triangles"] == len(L_SHAPE)
    rel = '<mesh filename="meshes/l.obj"/>'
    text = simpnet.Robot.from_urdf_string(mesh_urdf(rel), base_dir=pkg, self_collision_samples=0)
    assert Path(text.collision_shapes[0]["file"]) == pkg / "meshes" / "l.obj"
    with pytest.raises(ValueError, match="link 'arm'.*'meshes/l.obj'.*base_dir"):
        simpnet.Robot.from_urdf_string(mesh_urdf(rel))


@pytest.mark.parametrize("case,mesh,match", [
    ("missing", '<mesh filename="nope.stl"/>', r"link 'arm'.*nope\.stl' cannot be opened"),
    ("malformed", '<mesh filename="garbage.stl"/>', r"link 'arm'.*garbage\.stl' could not be read"),
    ("no-triangles", '<mesh filename="points.obj"/>', r"link 'arm'.*points\.obj'"),
    ("nan", '<mesh filename="nan.stl"/>', r"link 'arm'.*nan\.stl' has a vertex that is not finite"),
    ("zero-scale", '<mesh filename="ok.stl" scale="1 0 1"/>', r"link 'arm'.*ok\.stl' has a scale"),
    ("unknown-package", '<mesh filename="package://other/ok.stl"/>',
     r"link 'arm'.*package://other/ok\.stl'.*package 'other' is not in package_dirs \(given: 'pkg'\)"),
    ("outside-package", '<mesh filename="package://pkg/../ok.stl"/>',
     r"link 'arm'.*package://pkg/\.\./ok\.stl'.*leads outside"),
    ("scheme", '<mesh filename="https://example.org/ok.stl"/>', r"link 'arm'.*expected package://"),
])
def test_bad_meshes_are_value_errors_naming_link_and_file(tmp_path, case, mesh, match):
    (tmp_path / "garbage.stl").write_bytes(b"not a mesh\x00\x01\x02 at all")
    (tmp_path / "points.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    tris = box_triangles([0, 0, 0], [1, 1, 1])
    tris[2, 1, 0] = np.nan
    write_stl(tmp_path / "nan.stl", tris)
    write_stl(tmp_path / "ok.stl", L_SHAPE)
    (tmp_path / "pkg").mkdir()
    with pytest.raises(ValueError, match=match):
        load(tmp_path, mesh, package_dirs={"pkg": tmp_path / "pkg"})


def test_bad_package_dirs_name_the_argument(tmp_path):
    write_stl(tmp_path / "ok.stl", L_SHAPE)
    for bad, match in [(["a"], "package_dirs: expected a mapping"),
                       ({"a": 3}, "package_dirs: package 'a': expected a folder path"),
                       ({1: "x"}, "package_dirs: expected str package names"),
                       ({"a": tmp_path / "missing"}, "package_dirs: package 'a' maps to .* not a folder"),
                       ({"a/b": tmp_path}, "package_dirs: expected package names without '/'")]:
        with pytest.raises(ValueError, match=match):
            load(tmp_path, '<mesh filename="ok.stl"/>', package_dirs=bad)
    with pytest.raises(ValueError, match="base_dir: expected None or a folder path"):
        simpnet.Robot.from_urdf_string(mesh_urdf('<mesh filename="ok.stl"/>'), base_dir=3)


def test_mesh_robot_draws(tmp_path):
    """The pictures draw a mesh link from its triangles."""
    from simpnet.viz import _geometry as geo

    write_stl(tmp_path / "l.stl", L_SHAPE)
    arm = geo.ArmGeometry(load(tmp_path, '<mesh filename="l.stl"/>'))
    (mesh,) = arm.meshes(np.array([np.pi / 2]))
    vertices, faces = mesh
    assert len(faces) == len(L_SHAPE)
    np.testing.assert_allclose(vertices.min(axis=0), [-0.4, 0, 0], atol=1e-6)  # turned by the yaw
