import numpy as np
import pytest

from durer.errors import SceneError
from durer.geometry.mesh import MeshMaterial, TriangleMesh
from durer.geometry.primitives import icosphere
from durer.math.transform import scale, translate
from durer.scene.light import DirectionalLight
from durer.scene.material import Material
from durer.scene.render_scene import Instance, RenderScene


def _signed_volume(p, f):
    a, b, c = p[f[:, 0]], p[f[:, 1]], p[f[:, 2]]
    return np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0


def test_normals_follow_the_inverse_transpose():
    sphere = icosphere(1.0, 3)
    axes = np.array([2.0, 0.5, 1.0])
    rs = RenderScene.from_instances([Instance(sphere, world_from_object=scale(axes))])
    p = rs.positions
    expected = p / axes**2  # gradient of the ellipsoid's implicit function
    expected /= np.linalg.norm(expected, axis=1, keepdims=True)
    # vertex normals of a tessellated sphere are only close to the analytic ones: compare the
    # transform of the mesh's own normals instead, which must be exact
    n_obj = sphere.vertex_normals / axes
    n_obj /= np.linalg.norm(n_obj, axis=1, keepdims=True)
    np.testing.assert_allclose(rs.normals, n_obj, atol=1e-12)
    assert np.mean(np.einsum("ij,ij->i", rs.normals, expected)) > 0.99


def test_a_mirror_keeps_the_front_faces_counter_clockwise():
    sphere = icosphere(1.0, 1)
    rs = RenderScene.from_instances([Instance(sphere, world_from_object=scale((-1.0, 1.0, 1.0)))])
    assert _signed_volume(rs.positions, rs.faces) > 0  # still outward-facing


def test_instances_share_materials_and_concatenate():
    tri = TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    red = Material(color=(1, 0, 0))
    rs = RenderScene.from_instances(
        [Instance(tri, red), Instance(tri, red, translate((0, 0, -1))), Instance(tri)], lights=[DirectionalLight()]
    )
    assert rs.faces.tolist() == [[0, 1, 2], [3, 4, 5], [6, 7, 8]]
    assert rs.face_material.tolist() == [0, 0, 1]
    assert rs.face_object.tolist() == [0, 1, 2]
    np.testing.assert_allclose(rs.positions[3], [0, 0, -1])
    assert len(rs.materials) == 2 and rs.materials[0] is red
    np.testing.assert_allclose(rs.bounds, [[0, 0, -1], [1, 1, 0]])
    assert not rs.positions.flags.writeable


def test_file_materials_follow_face_groups():
    tri2 = TriangleMesh(
        [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]],
        [[0, 1, 2], [1, 3, 2]],
        face_groups=[1, 0],
        materials=[MeshMaterial(name="a", kd=(1, 0, 0)), MeshMaterial(name="b", kd=(0, 1, 0))],
    )
    rs = RenderScene.from_instances([tri2])
    colors = [rs.materials[i].color for i in rs.face_material]
    assert colors == [(0.0, 1.0, 0.0), (1.0, 0.0, 0.0)]


def test_bad_instances_are_refused():
    tri = TriangleMesh([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0]], [[0, 1, 2]])
    with pytest.raises(SceneError, match=r"vertex 2 \[nan, 1.0, 0.0\] is not finite"):
        RenderScene.from_instances([tri])
    ok = TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    with pytest.raises(SceneError, match="singular"):
        RenderScene.from_instances([Instance(ok, world_from_object=np.zeros((4, 4)))])
    with pytest.raises(SceneError):
        RenderScene.from_instances(["not a mesh"])
    with pytest.raises(SceneError, match="no geometry"):
        _ = RenderScene.from_instances([]).bounds


def test_coordinates_too_large_to_render_are_one_clear_error():
    import warnings

    import durer
    from durer.geometry.mesh import TriangleMesh

    huge = TriangleMesh(np.array([[0, 0, 0], [1e300, 0, 0], [0, 1e300, 0]], float), [[0, 1, 2]], name="big")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy overflow warning first
        with pytest.raises(SceneError, match=r"mesh big: vertex 1 \[1e\+300, 0.0, 0.0\] is not finite or beyond"):
            durer.render(huge, width=8, height=8)
