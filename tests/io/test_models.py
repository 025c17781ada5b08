"""Known facts of real models, and agreement with trimesh reading the same files."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import trimesh

from durer.io import load, read_obj, read_ply
from tests.io.conftest import DATA, area, obj_oracle, shared_model, soup, volume

TRIANGLE_MODELS = ["stanford-bunny.obj", "cow.obj", "teapot.obj", "fandisk.obj", "spot.obj"]
CLOSED = {"cow.obj", "fandisk.obj", "spot.obj"}  # the bunny, the teapot and suzanne have holes


def _trimesh(path):
    return trimesh.load(str(path), process=False, maintain_order=True, force="mesh")


def test_bunny_counts_and_framing():
    m = load(DATA / "stanford-bunny.obj")
    assert (m.n_vertices, m.n_faces) == (35947, 69451)
    lo, hi = m.vertices.min(axis=0), m.vertices.max(axis=0)
    # BUNNY framing of the benchmark scenes: centre and diagonal of the bounding box
    np.testing.assert_allclose((lo + hi) / 2, [-0.016841, 0.110154, -0.001537], atol=1e-6)
    assert np.linalg.norm(hi - lo) == pytest.approx(0.250247, abs=1e-6)


@pytest.mark.parametrize("name", TRIANGLE_MODELS)
def test_triangle_models_match_trimesh(name):
    path = DATA / name
    m, t = load(path), _trimesh(path)
    assert m.n_faces == len(t.faces)
    # same triangles in the same order, whatever the vertex numbering (trimesh drops unused
    # vertices and splits UV seams its own way)
    np.testing.assert_array_equal(soup(m), t.vertices[t.faces])
    assert area(m.vertices, m.faces) == pytest.approx(t.area, rel=1e-9)
    welded = trimesh.Trimesh(t.vertices, t.faces, process=True)
    if name in CLOSED:  # volume means something only for a closed surface
        assert welded.is_watertight
        assert volume(m.vertices, m.faces) == pytest.approx(t.volume, rel=1e-9)
    else:
        assert not welded.is_watertight


@pytest.mark.parametrize("name", TRIANGLE_MODELS + ["suzanne.obj"])
def test_vertex_counts_follow_the_corners(name):
    """Positions are kept (used or not); a position gets one vertex per distinct (v, vt)."""
    positions, polys = obj_oracle(DATA / name)
    corners = {c for p in polys for c in p}
    used = {v for v, _ in corners}
    expected = len(corners) + (len(positions) - len(used))
    m = read_obj(DATA / name)
    assert m.n_vertices == expected
    assert m.n_faces == sum(len(p) - 2 for p in polys)


def test_suzanne_quads_are_triangulated():
    _, polys = obj_oracle(DATA / "suzanne.obj")
    sizes = np.bincount([len(p) for p in polys])
    assert sizes[4] == 468 and sizes[3] == 32  # 500 faces, 468 quads
    m, t = read_obj(DATA / "suzanne.obj"), _trimesh(DATA / "suzanne.obj")
    assert m.n_faces == 468 * 2 + 32 == len(t.faces)
    assert m.normals is not None  # 'v//vn' corners
    assert area(m.vertices, m.faces) == pytest.approx(t.area, rel=1e-9)


def test_beast_polygons_are_triangulated():
    path = shared_model("beast.obj")
    pos, polys = obj_oracle(path)
    m, t = read_obj(path), _trimesh(path)
    sizes = np.array([len(p) for p in polys])
    assert m.n_faces == int(np.sum(sizes - 2)) == len(t.faces) == 64618
    assert m.uvs is not None
    corners = {c for p in polys for c in p}
    assert m.n_vertices == len(corners) + (32311 - len({v for v, _ in corners}))
    # every quad becomes two triangles over one of its diagonals, in the quad's winding
    first = np.concatenate(([0], np.cumsum(sizes - 2)[:-1]))[sizes == 4]
    q = pos[np.array([[v - 1 for v, _ in p] for p in polys if len(p) == 4])]
    ours = m.vertices[m.faces][first[:, None] + np.arange(2)]  # (k, 2, 3, 3)
    ac = q[:, [[0, 1, 2], [0, 2, 3]]]
    bd = q[:, [[0, 1, 3], [1, 2, 3]]]
    along_ac = np.all(ours == ac, axis=(1, 2, 3))
    along_bd = np.all(ours == bd, axis=(1, 2, 3))
    assert np.all(along_ac | along_bd)
    # ... the b-d one exactly where b or d turns backwards about the quad's Newell normal
    normal = np.cross(q, np.roll(q, -1, axis=1)).sum(axis=1)
    turn = np.einsum("kic,kc->ki", np.cross(q - np.roll(q, 1, axis=1), np.roll(q, -1, axis=1) - q), normal)
    np.testing.assert_array_equal(along_bd & ~along_ac, (turn[:, 1] < 0) | (turn[:, 3] < 0))
    assert 0 < np.count_nonzero(along_bd & ~along_ac) < 100
    # trimesh always fans; the few other splits of bent quads change the area a little
    assert area(m.vertices, m.faces) == pytest.approx(t.area, rel=1e-4)


def test_spot_texture_is_resolved_and_decoded(tmp_path):
    for f in ("spot.mtl", "spot_texture.png"):
        shutil.copy(DATA / f, tmp_path / f)
    (tmp_path / "spot.obj").write_bytes(b"mtllib spot.mtl\nusemtl spot\n" + (DATA / "spot.obj").read_bytes())
    m = read_obj(tmp_path / "spot.obj")
    from PIL import Image

    want = np.asarray(Image.open(DATA / "spot_texture.png").convert("RGB"))
    assert len(m.materials) == 1 and m.materials[0].name == "spot"
    mat = m.materials[0]
    assert mat.diffuse_map == str(tmp_path / "spot_texture.png")
    np.testing.assert_array_equal(mat.diffuse_image[..., :3], want)
    assert m.face_groups is not None and np.all(m.face_groups == 0)
    # the uv of every corner is the one the file gives that corner (trimesh keeps one uv per
    # position, so it cannot be the reference at spot's seams)
    _, polys, vt = obj_oracle(DATA / "spot.obj", with_uvs=True)
    want = vt[np.array([[t - 1 for _, t in p] for p in polys])]
    np.testing.assert_array_equal(m.uvs[m.faces], want)


def _strips_by_hand(path):
    """igea.ply decoded independently: header offsets by hand, strips walked in Python."""
    data = path.read_bytes()
    body = data.index(b"end_header\n") + len(b"end_header\n")
    nv = 134345
    at = body + nv * 12
    n = int(np.frombuffer(data, "<i4", 1, at)[0])
    idx = np.frombuffer(data, "<i4", n, at + 4).tolist()
    tris, strip = [], []
    for i in idx + [-1]:
        if i >= 0:
            strip.append(i)
            continue
        for j in range(len(strip) - 2):
            a, b, c = strip[j : j + 3]
            if len({a, b, c}) == 3:
                tris.append((a, b, c) if j % 2 == 0 else (b, a, c))
        strip = []
    return np.frombuffer(data, "<f4", nv * 3, body).reshape(-1, 3), np.array(tris)


def test_igea_tristrips_match_an_independent_decoding():
    path = shared_model("igea.ply")
    m = read_ply(path)
    positions, tris = _strips_by_hand(path)
    assert m.n_vertices == 134345 == len(_trimesh_points(path))
    np.testing.assert_array_equal(m.vertices, positions.astype(np.float64))
    assert m.n_faces == len(tris)
    np.testing.assert_array_equal(m.faces, tris)


def _trimesh_points(path):
    # trimesh reads igea's vertices but not its strips
    return trimesh.load(str(path), process=False).vertices
