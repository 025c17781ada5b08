import numpy as np
import pytest

from durer.errors import SceneError
from durer.geometry.mesh import MeshMaterial
from durer.math.transform import rotate_z, translate
from durer.scene.light import AmbientLight, DirectionalLight, PointLight, SpotLight
from durer.scene.material import Material


def test_light_radiance_and_normalised_direction():
    d = DirectionalLight(direction=(0, -2, 0), color=(1, 0.5, 0.25), intensity=2)
    np.testing.assert_allclose(d.direction, [0, -1, 0])
    np.testing.assert_allclose(d.radiance, [2, 1, 0.5])


def test_lights_move_with_a_matrix():
    m = translate((1, 2, 3)) @ rotate_z(np.pi / 2)
    p = PointLight(position=(1, 0, 0)).transformed(m)
    np.testing.assert_allclose(p.position, [1, 3, 3], atol=1e-12)
    s = SpotLight(position=(0, 0, 0), direction=(1, 0, 0)).transformed(m)
    np.testing.assert_allclose(s.direction, [0, 1, 0], atol=1e-12)  # directions ignore translation
    np.testing.assert_allclose(s.position, [1, 2, 3], atol=1e-12)


@pytest.mark.parametrize(
    "make",
    [
        lambda: SpotLight(cutoff_deg=120, name="key"),
        lambda: SpotLight(cutoff_deg=0),
        lambda: PointLight(attenuation=(0, 0, 0)),
        lambda: PointLight(attenuation=(1, -1, 0)),
        lambda: DirectionalLight(direction=(0, 0, 0)),
        lambda: AmbientLight(intensity=-1),
        lambda: AmbientLight(color=(1, 1)),
    ],
)
def test_bad_lights_are_refused(make):
    with pytest.raises(SceneError):
        make()


def test_spot_error_names_the_light_and_the_range():
    with pytest.raises(SceneError, match=r"spot light 'key': cutoff must be between 0 and 90 degrees, got 120"):
        SpotLight(cutoff_deg=120, name="key")


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(opacity=1.5),
        dict(ka=-0.1),
        dict(shading="toon"),
        dict(ior=0),
        dict(color=(1, 2)),
        dict(filter="cubic"),
        dict(texture=np.zeros((4, 4, 7))),
        dict(shininess=float("nan")),
    ],
)
def test_bad_materials_are_refused(kwargs):
    with pytest.raises(SceneError):
        Material(**kwargs)


def test_material_from_mtl_keeps_the_ambient_term():
    mm = MeshMaterial(name="m", ka=(0.1, 0.1, 0.1), kd=(0.5, 0.25, 0.25), ks=(0.3, 0.3, 0.3), ns=50, opacity=0.5)
    m = Material.from_mesh_material(mm)
    # ka C reproduces the file's Ka on average; kd C reproduces Kd exactly
    np.testing.assert_allclose(m.kd * np.array(m.color), mm.kd)
    assert m.ka * np.mean(m.color) == pytest.approx(np.mean(mm.ka))
    np.testing.assert_allclose(m.ks * np.array(m.specular_color), mm.ks)
    assert m.shininess == 50 and m.opacity == 0.5 and m.transparent
