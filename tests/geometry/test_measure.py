import numpy as np
import pytest
import trimesh

from durer.errors import DurerError
from durer.geometry.measure import area_centroid, bounding_box, face_areas, signed_volume, surface_area
from durer.geometry.primitives import box, icosphere, uv_sphere
from tests.geometry.helpers import random_closed_mesh


def test_areas_and_volume_match_trimesh(rng):
    for _ in range(3):
        v, f = random_closed_mesh(rng, 2, jitter=0.4)
        ref = trimesh.Trimesh(v, f, process=False)
        np.testing.assert_allclose(face_areas(v, f), ref.area_faces, rtol=1e-12)
        assert surface_area(v, f) == pytest.approx(ref.area, rel=1e-12)
        assert signed_volume(v, f) == pytest.approx(ref.volume, rel=1e-10)
        np.testing.assert_allclose(area_centroid(v, f), ref.centroid, atol=1e-12)
        np.testing.assert_array_equal(bounding_box(v), ref.bounds)


def test_volume_of_a_box_is_exact_and_translation_invariant():
    b = box((2.0, 3.0, 5.0), center=(10.0, -4.0, 7.0))
    assert signed_volume(b.vertices, b.faces) == pytest.approx(30.0, rel=1e-13)
    assert surface_area(b.vertices, b.faces) == pytest.approx(2 * (6 + 10 + 15), rel=1e-13)


def test_inside_out_mesh_has_negative_volume(rng):
    v, f = random_closed_mesh(rng)
    assert signed_volume(v, f[:, ::-1]) == pytest.approx(-signed_volume(v, f), rel=1e-12)
    assert signed_volume(v, f) > 0


@pytest.mark.parametrize("r", [0.5, 2.0])
def test_sphere_area_and_volume_converge(r):
    # A UV sphere of 128 x 64 has errors under 0.1 %; the error shrinks as resolution grows.
    errors = []
    for seg, rings in ((16, 8), (64, 32), (128, 64)):
        s = uv_sphere(r, seg, rings)
        area_err = abs(surface_area(s.vertices, s.faces) / (4 * np.pi * r**2) - 1)
        vol_err = abs(signed_volume(s.vertices, s.faces) / (4 / 3 * np.pi * r**3) - 1)
        errors.append((area_err, vol_err))
    assert errors[-1][0] < 1e-3 and errors[-1][1] < 2e-3
    assert errors[0][0] > errors[1][0] > errors[2][0]
    assert errors[0][1] > errors[1][1] > errors[2][1]
    ico = icosphere(r, 5)
    assert surface_area(ico.vertices, ico.faces) == pytest.approx(4 * np.pi * r**2, rel=1e-3)


def test_centroid_of_a_unit_square_shell_and_zero_area():
    b = box(2.0, center=(1.0, 2.0, 3.0))
    np.testing.assert_allclose(area_centroid(b.vertices, b.faces), [1, 2, 3], atol=1e-14)
    v = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0]], float)
    np.testing.assert_allclose(area_centroid(v, [[0, 1, 2]]), [1, 0, 0])


def test_bad_input_raises_durer_errors():
    with pytest.raises(DurerError):
        bounding_box(np.zeros((0, 3)))
    with pytest.raises(DurerError):
        bounding_box(np.zeros((4, 2)))
    with pytest.raises(DurerError):
        area_centroid(np.zeros((3, 3)), np.zeros((0, 3), int))
    assert surface_area(np.zeros((3, 3)), np.zeros((0, 3), int)) == 0.0
    assert signed_volume(np.zeros((3, 3)), np.zeros((0, 3), int)) == 0.0
