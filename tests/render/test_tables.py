import numpy as np
import pytest

from durer.kernels import layout as L
from durer.render.tables import light_table, material_table
from durer.scene.light import AmbientLight, DirectionalLight, PointLight, SpotLight
from durer.scene.material import Material


def test_material_rows_follow_the_layout():
    tex = np.zeros((4, 4, 3), np.uint8)
    m = Material(
        color=(0.1, 0.2, 0.3),
        ka=0.4,
        kd=0.5,
        ks=0.6,
        shininess=7,
        emissive=(1, 0, 0),
        opacity=0.25,
        shading="gouraud",
        specular="blinn",
        texture=tex,
        filter="nearest",
        wrap="clamp",
        kr=0.3,
        kt=0.2,
        ior=1.5,
        double_sided=True,
    )
    table, images, srgb = material_table([Material(), m, m.replace(color=(1, 1, 1))])
    row = table[1]
    np.testing.assert_allclose(row[L.M_COLOR : L.M_COLOR + 3], [0.1, 0.2, 0.3])
    assert (row[L.M_KA], row[L.M_KD], row[L.M_KS], row[L.M_SHININESS]) == (0.4, 0.5, 0.6, 7)
    assert row[L.M_OPACITY] == 0.25 and row[L.M_SHADING] == L.SHADE_GOURAUD
    assert row[L.M_SPECULAR_MODEL] == L.SPEC_BLINN and row[L.M_FILTER] == L.FILTER_NEAREST
    assert row[L.M_WRAP] == L.WRAP_CLAMP and row[L.M_DOUBLE_SIDED] == 1.0
    assert (row[L.M_KR], row[L.M_KT], row[L.M_IOR]) == (0.3, 0.2, 1.5)
    # one texture shared by two materials is packed once; untextured materials say -1
    assert table[0, L.M_DIFFUSE_TEX] == -1 and table[1, L.M_DIFFUSE_TEX] == table[2, L.M_DIFFUSE_TEX] == 0
    assert len(images) == 1 and srgb == [True]
    over, _, _ = material_table([m], shading_override="flat")
    assert over[0, L.M_SHADING] == L.SHADE_FLAT


def test_light_rows_follow_the_layout():
    lights = [
        AmbientLight(intensity=0.5),
        DirectionalLight(direction=(0, 0, -2)),
        PointLight(position=(1, 2, 3), attenuation=(1, 0.5, 0.25), intensity=2),
        SpotLight(position=(0, 5, 0), direction=(0, -1, 0), cutoff_deg=60, exponent=4),
    ]
    t = light_table(lights)
    assert t[:, L.L_TYPE].tolist() == [L.LIGHT_AMBIENT, L.LIGHT_DIRECTIONAL, L.LIGHT_POINT, L.LIGHT_SPOT]
    np.testing.assert_allclose(t[0, L.L_COLOR : L.L_COLOR + 3], 0.5)
    np.testing.assert_allclose(t[1, L.L_DIRECTION : L.L_DIRECTION + 3], [0, 0, -1])
    np.testing.assert_allclose(t[2, L.L_POSITION : L.L_POSITION + 3], [1, 2, 3])
    np.testing.assert_allclose(t[2, L.L_KC : L.L_KQ + 1], [1, 0.5, 0.25])
    np.testing.assert_allclose(t[2, L.L_COLOR : L.L_COLOR + 3], 2.0)
    assert t[3, L.L_COS_CUTOFF] == pytest.approx(0.5)
    assert t[3, L.L_SPOT_EXPONENT] == 4
