"""Write then read, for every format, on random small meshes: geometry comes back exactly, or
rounded to float32 where the format stores float32 (binary STL and PLY)."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from durer.geometry.mesh import MeshMaterial, TriangleMesh
from durer.io import load, save

SETTINGS = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
COORD = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)
UNIT = st.floats(0.0, 1.0, allow_nan=False)
NAMES = st.text("abcdefghij_", min_size=1, max_size=6)


@st.composite
def meshes(draw, attributes=True, groups=False, alpha=True):
    n = draw(st.integers(1, 10))
    m = draw(st.integers(0, 14))
    kw = {}
    if attributes and draw(st.booleans()):
        kw["normals"] = draw(arrays(np.float64, (n, 3), elements=COORD))
    if attributes and draw(st.booleans()):
        kw["uvs"] = draw(arrays(np.float64, (n, 2), elements=COORD))
    if attributes and draw(st.booleans()):
        kw["colors"] = draw(arrays(np.float64, (n, draw(st.sampled_from([3, 4] if alpha else [3]))), elements=UNIT))
    if groups:
        k = draw(st.integers(1, 3))
        names = draw(st.lists(NAMES, min_size=k, max_size=k, unique=True))
        kw["face_groups"] = draw(arrays(np.int32, (m,), elements=st.integers(0, k - 1)))
        kw["group_names"] = names
        kw["materials"] = [
            MeshMaterial(
                name=f"m_{x}",
                kd=tuple(draw(arrays(np.float64, 3, elements=UNIT)).tolist()),
                ns=float(draw(st.integers(0, 128))),
            )
            for x in names
        ]
    return TriangleMesh(
        draw(arrays(np.float64, (n, 3), elements=COORD)),
        draw(arrays(np.int64, (m, 3), elements=st.integers(0, n - 1))),
        name=draw(NAMES),
        **kw,
    )


def _round_trip(mesh, name, **options):
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / name
        save(mesh, p, **options)
        return load(p)


def _f32(a):
    return np.asarray(a, np.float32).astype(np.float64)


def _per_face(mesh, values):
    return [values[g] for g in mesh.face_groups] if mesh.face_groups is not None else []


@SETTINGS
@given(meshes(groups=True))
def test_obj(mesh):
    back = _round_trip(mesh, "m.obj")
    np.testing.assert_array_equal(back.vertices, mesh.vertices)
    np.testing.assert_array_equal(back.faces, mesh.faces)
    used = np.unique(mesh.faces)  # OBJ ties uv and normal to a position only through faces
    for f in ("normals", "uvs"):
        a, b = getattr(mesh, f), getattr(back, f)
        assert (a is None) == (b is None) or len(used) == 0
        if a is not None and b is not None:
            np.testing.assert_array_equal(b[used], a[used])
    if mesh.colors is not None:
        np.testing.assert_array_equal(back.colors, mesh.colors)
    if len(mesh.faces):
        assert _per_face(back, back.group_names) == _per_face(mesh, mesh.group_names)
        mats = _per_face(back, back.materials)
        assert [(x.name, x.kd, x.ns) for x in mats] == [(x.name, x.kd, x.ns) for x in _per_face(mesh, mesh.materials)]


@SETTINGS
@given(meshes())
def test_off(mesh):
    back = _round_trip(mesh, "m.off")
    for f in ("vertices", "faces", "normals", "uvs", "colors"):
        a, b = getattr(mesh, f), getattr(back, f)
        assert (a is None) == (b is None)
        if a is not None:
            np.testing.assert_array_equal(b, a)


@SETTINGS
@given(meshes(attributes=False), st.booleans())
def test_stl(mesh, ascii):
    back = _round_trip(mesh, "m.stl", ascii=ascii)
    want = mesh.vertices[mesh.faces]
    np.testing.assert_array_equal(back.vertices[back.faces], want if ascii else _f32(want))
    # welded: no two vertices at the same place
    assert len(np.unique(back.vertices, axis=0)) == back.n_vertices


@SETTINGS
@given(meshes(), st.booleans())
def test_ply(mesh, ascii):
    back = _round_trip(mesh, "m.ply", ascii=ascii)
    exact = (lambda a: a) if ascii else _f32
    np.testing.assert_array_equal(back.vertices, exact(mesh.vertices))
    np.testing.assert_array_equal(back.faces, mesh.faces)
    for f in ("normals", "uvs"):
        a, b = getattr(mesh, f), getattr(back, f)
        assert (a is None) == (b is None)
        if a is not None:
            np.testing.assert_array_equal(b, exact(a))
    if mesh.colors is not None:
        np.testing.assert_allclose(back.colors, mesh.colors, atol=0.5 / 255 + 1e-12)


def _close(a, b):
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-15)


@SETTINGS
@given(meshes(groups=True, alpha=False))
def test_vrml(mesh):
    back = _round_trip(mesh, "m.wrl")
    assert back.n_faces == mesh.n_faces
    for g, name in enumerate(mesh.group_names):
        mine = mesh.face_groups == g
        if not mine.any():
            continue
        j = back.group_names.index(name)
        theirs = back.face_groups == j
        np.testing.assert_array_equal(back.vertices[back.faces[theirs]], mesh.vertices[mesh.faces[mine]])
        for f in ("normals", "uvs", "colors"):
            a, b = getattr(mesh, f), getattr(back, f)
            if a is not None:  # colours travel as sRGB display values: exact to rounding
                check = np.testing.assert_array_equal if f != "colors" else _close
                check(b[back.faces[theirs]], a[mesh.faces[mine]])
        _close(back.materials[j].kd, mesh.materials[g].kd)


@SETTINGS
@given(meshes(alpha=False))
def test_vrml_without_groups_keeps_every_vertex(mesh):
    back = _round_trip(mesh, "m.wrl")
    np.testing.assert_array_equal(back.vertices, mesh.vertices)
    np.testing.assert_array_equal(back.faces, mesh.faces)
    for f in ("normals", "uvs", "colors"):
        a, b = getattr(mesh, f), getattr(back, f)
        if a is not None:
            used = np.unique(mesh.faces)
            (np.testing.assert_array_equal if f != "colors" else _close)(b[used], a[used])


# --- whole scenes: durer's parameters through glTF and YAML -----------------------------------
@st.composite
def durer_materials(draw):
    from durer.scene.material import FILTERS, SHADINGS, SPECULARS, WRAPS, Material

    pos = st.floats(0.0, 4.0, allow_nan=False)
    rgb = st.tuples(UNIT, UNIT, UNIT)
    return Material(
        color=draw(rgb),
        ka=draw(pos),
        kd=draw(pos),
        ks=draw(pos),
        shininess=draw(st.floats(0.0, 2000.0)),
        emissive=draw(st.tuples(pos, pos, pos)),
        opacity=draw(UNIT),
        shading=draw(st.sampled_from(SHADINGS)),
        specular=draw(st.sampled_from(SPECULARS)),
        specular_color=draw(rgb),
        normal_map_kind=draw(st.sampled_from(["normal", "bump"])),
        bump_scale=draw(pos),
        filter=draw(st.sampled_from(FILTERS)),
        wrap=draw(st.sampled_from(WRAPS)),
        kr=draw(UNIT),
        kt=draw(UNIT),
        ior=draw(st.floats(0.5, 3.0)),
        checker_scale=draw(pos),
        checker_color=draw(rgb),
        double_sided=draw(st.booleans()),
        name=draw(NAMES),
    )


@st.composite
def durer_lights(draw):
    from durer.scene.light import DirectionalLight, PointLight, SpotLight

    common = {
        "color": draw(st.tuples(UNIT, UNIT, UNIT)),
        "intensity": draw(st.floats(0.0, 50.0)),
        "cast_shadows": draw(st.booleans()),
        "name": draw(NAMES),
    }
    away = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(0.1, 1))  # never zero
    where = st.tuples(COORD, COORD, COORD).map(lambda p: tuple(x * 1e-3 for x in p))
    att = st.tuples(st.floats(0.1, 2.0), UNIT, UNIT)
    kind = draw(st.sampled_from(["directional", "point", "spot"]))
    if kind == "directional":
        return DirectionalLight(direction=draw(away), **common)
    if kind == "point":
        return PointLight(position=draw(where), attenuation=draw(att), **common)
    return SpotLight(
        position=draw(where),
        direction=draw(away),
        attenuation=draw(att),
        cutoff_deg=draw(st.floats(1.0, 90.0)),
        exponent=draw(st.floats(0.0, 64.0)),
        **common,
    )


@SETTINGS
@given(durer_materials(), durer_lights())
def test_scene_files_keep_every_material_and_light_parameter(material, light):
    from dataclasses import fields

    from durer.scene.build import load_scene, save_scene
    from durer.scene.flatten import flatten
    from durer.scene.graph import Scene
    from durer.scene.node import CameraNode, Group, LightNode, Shape

    scene = Scene(Group([Shape("sphere", material), LightNode(light), CameraNode(name="eye", near=0.1, far=9.0)]))
    want_light = flatten(scene, scene.camera(), 8, 8).lights[0]
    for name in ("s.glb", "s.gltf", "s.yaml"):
        with tempfile.TemporaryDirectory() as d:
            save_scene(scene, Path(d) / name)
            back = load_scene(Path(d) / name)
        shape = next(n for n in back.root.traverse() if isinstance(n, Shape))
        for f in fields(material):
            assert getattr(shape.material, f.name) == getattr(material, f.name), (name, f.name)
        got = flatten(back, back.camera(), 8, 8).lights[0]
        for f in fields(light):
            a, b = getattr(got, f.name), getattr(want_light, f.name)
            if f.name in ("position", "direction"):  # glTF: placed and turned by its node
                assert np.allclose(a, b, rtol=0, atol=1e-9), (name, f.name)
            else:
                assert np.array_equal(a, b), (name, f.name)
