"""The cull mode names index the kernels' integer tags, in the rasterizer and the ray tracer."""

from durer.kernels import intersect as ki
from durer.kernels import raster_bin as kbin
from durer.render.pipeline import CULL_MODES as PIPELINE_CULL_MODES
from durer.render.settings import CULL_MODES


def test_cull_mode_names_index_the_kernel_ids():
    for kernel in (kbin, ki):
        ids = {"none": kernel.CULL_NONE, "back": kernel.CULL_BACK, "front": kernel.CULL_FRONT}
        assert {name: CULL_MODES.index(name) for name in CULL_MODES} == ids
    assert PIPELINE_CULL_MODES is CULL_MODES
