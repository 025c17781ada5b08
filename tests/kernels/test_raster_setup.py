"""The rasterizer's work buffers: reused between frames, never while something holds them."""

import weakref

import numpy as np

from durer.kernels.raster_setup import Scratch


def _address(a):
    return a.__array_interface__["data"][0]


def test_a_buffer_in_use_is_not_handed_out_and_a_free_one_is_reused():
    s = Scratch()
    first = s.take("depth", (4, 5), np.float32)
    second = s.take("depth", (4, 5), np.float32)
    assert _address(first) != _address(second)  # first is still held
    first[:] = 7.0
    second[:] = 1.0
    np.testing.assert_array_equal(first, 7.0)  # not overwritten through second
    kept = _address(first)
    del first
    assert _address(s.take("depth", (4, 5), np.float32)) == kept


def _root(a):
    while a.base is not None:
        a = a.base
    return a


def test_a_loop_keeping_the_last_frame_alternates_between_two_buffers():
    s = Scratch()
    roots = []
    frame = None
    for _ in range(6):
        frame = s.take("ids", (8, 8), np.int32)  # the previous frame is alive while this one is taken
        roots.append(weakref.ref(_root(frame)))
    alive = [r() for r in roots]
    assert all(a is not None for a in alive)  # none was dropped and freed
    assert alive[0::2] == [alive[0]] * 3 and alive[1::2] == [alive[1]] * 3 and alive[0] is not alive[1]


def test_a_larger_request_gets_a_large_enough_buffer_and_views_have_the_asked_shape():
    s = Scratch()
    small = s.take("win", (3, 4), np.float64)
    del small
    big = s.take("win", (100, 4), np.float64)
    assert big.shape == (100, 4) and big.dtype == np.float64
    big[:] = 1.0  # writable over its whole extent
    assert s.take("oc", 7, np.int8).shape == (7,)
