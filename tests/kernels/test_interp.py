"""Varying interpolation against numpy's einsum."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from durer.errors import RenderError
from durer.render.shading import interpolate


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 50), st.integers(1, 6), st.integers(0, 2**31 - 1), st.sampled_from([np.float32, np.float64]))
def test_interpolate_matches_einsum(n_frag, k, seed, dtype):
    rng = np.random.default_rng(seed)
    attribute = rng.normal(size=(20, k)).astype(dtype)
    faces = rng.integers(0, 20, (15, 3)).astype(np.int32)
    face = rng.integers(0, 15, n_frag).astype(np.int32)
    bary = rng.dirichlet([1, 1, 1], n_frag).astype(np.float32)
    got = interpolate(face, bary, faces, attribute)
    want = np.einsum("fc,fck->fk", bary.astype(np.float64), attribute[faces[face]].astype(float))
    assert got.shape == (n_frag, k) and got.dtype == dtype
    np.testing.assert_allclose(
        got, want, rtol=1e-5 if dtype == np.float32 else 1e-12, atol=1e-5 if dtype == np.float32 else 1e-12
    )


def test_interpolate_reproduces_corners_and_linear_functions():
    positions = np.array([[0, 0, 0], [2, 0, 0], [0, 3, 0]], float)
    bary = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [0.2, 0.3, 0.5]], np.float32)
    got = interpolate(np.zeros(4, np.int32), bary, [[0, 1, 2]], positions)
    np.testing.assert_allclose(got[:3], positions)
    np.testing.assert_allclose(got[3], [0.6, 1.5, 0.0], rtol=1e-6)
    flat = interpolate(np.zeros(4, np.int32), bary, [[0, 1, 2]], np.array([1.0, 2.0, 4.0]))
    assert flat.shape == (4,)
    np.testing.assert_allclose(flat, [1, 2, 4, 0.2 + 0.6 + 2.0], rtol=1e-6)


def test_interpolate_rejects_bad_input():
    attr = np.zeros((3, 2))
    ok = dict(face=np.zeros(1, np.int32), bary=np.full((1, 3), 1 / 3, np.float32), faces=[[0, 1, 2]], attribute=attr)
    for change, match in (
        (dict(face=np.array([1])), "face out of range"),
        (dict(faces=[[0, 1, 3]]), "faces out of range"),
        (dict(bary=np.zeros((2, 3))), "bary must have shape"),
        (dict(attribute=np.zeros((3, 2, 2))), "attribute must have shape"),
        (dict(face=np.array([0.5])), "integers"),
    ):
        with pytest.raises(RenderError, match=match):
            interpolate(**{**ok, **change})
