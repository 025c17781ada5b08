"""Turning inside-out closed meshes the right way out, and leaving every other mesh alone."""

import numpy as np
import pytest

from durer.geometry.mesh import TriangleMesh, concatenate
from durer.geometry.orient import is_inside_out, orient_outward
from durer.geometry.primitives import box, icosphere, torus


def reversed_winding(mesh: TriangleMesh, **kw) -> TriangleMesh:
    return TriangleMesh(mesh.vertices, mesh.faces[:, ::-1], **kw)


def triangles(mesh):
    """Each face as its set of corner positions, for comparing meshes whatever the winding."""
    return sorted(tuple(sorted(map(tuple, t))) for t in mesh.vertices[mesh.faces].round(12).tolist())


@pytest.mark.parametrize(
    "shape, volume",
    [
        (box(2.0), 8.0),  # 24 vertices, split per side: closed only once welded
        (icosphere(1.0, 2), None),
        (torus(1.0, 0.25), 2 * np.pi**2 * 1.0 * 0.25**2),  # Pappus: 2 pi R * pi r^2
    ],
)
def test_inside_out_closed_meshes_are_turned(shape, volume):
    inward = reversed_winding(shape)
    assert inward.volume < 0 and is_inside_out(inward)
    fixed = orient_outward(inward)
    assert fixed.volume == pytest.approx(shape.volume) and fixed.volume > 0
    if volume is not None:
        assert fixed.volume == pytest.approx(volume, rel=0.05)  # the tessellated solid's
    assert fixed.is_manifold and triangles(fixed) == triangles(shape)
    # each face now has the outward normal of the original's face at the same place
    np.testing.assert_allclose(fixed.face_normals, shape.face_normals, atol=1e-12)


def test_outward_open_and_inconsistent_meshes_are_the_same_object():
    sphere = icosphere(1.0, 1)
    assert orient_outward(sphere) is sphere
    inward = reversed_winding(sphere)
    cap = TriangleMesh(inward.vertices, inward.faces[sphere.face_normals[:, 1] < 0.5])  # open
    assert cap.volume < 0 and not cap.is_closed
    assert orient_outward(cap) is cap
    mixed = TriangleMesh(sphere.vertices, np.vstack([inward.faces[:-1], sphere.faces[-1:]]))
    assert mixed.is_closed and not mixed.topology.is_consistently_oriented
    assert orient_outward(mixed) is mixed
    assert orient_outward(TriangleMesh(np.zeros((0, 3)), np.zeros((0, 3), int))).n_faces == 0


def test_a_hollow_shell_keeps_its_inward_facing_inner_surface():
    outer, inner = icosphere(2.0, 1), reversed_winding(icosphere(1.0, 1))
    shell = concatenate([outer, inner])
    assert shell.is_closed and shell.volume > 0  # the whole decides, not each piece
    assert orient_outward(shell) is shell
    inside_out = reversed_winding(shell)
    np.testing.assert_allclose(orient_outward(inside_out).face_normals, shell.face_normals, atol=1e-12)


def test_stored_normals_follow_the_winding_they_agreed_with():
    sphere = icosphere(1.0, 1)
    out = sphere.vertex_normals  # outward unit normals
    agreeing = orient_outward(reversed_winding(sphere, normals=-out))  # normals as wound
    np.testing.assert_allclose(agreeing.normals, out)
    right = orient_outward(reversed_winding(sphere, normals=out))  # only the winding was wrong
    np.testing.assert_allclose(right.normals, out)


def test_attributes_survive_the_flip():
    b = box(1.0)
    inward = TriangleMesh(
        b.vertices,
        b.faces[:, ::-1],
        uvs=b.uvs,
        colors=np.ones((24, 3)),
        face_groups=np.arange(12) % 2,
        group_names=["a", "b"],
        name="b",
    )
    fixed = orient_outward(inward)
    assert fixed is not inward and fixed.name == "b" and fixed.group_names == ["a", "b"]
    np.testing.assert_array_equal(fixed.uvs, b.uvs)
    np.testing.assert_array_equal(fixed.face_groups, inward.face_groups)
    np.testing.assert_array_equal(fixed.colors, inward.colors)
