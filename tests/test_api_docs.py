"""The API reference builds from the docstrings (pdoc, see docs/api.md) without a warning, and
documents every public name of the package."""

import re
import warnings

import pytest

import durer

pdoc = pytest.importorskip("pdoc")


def test_the_reference_builds_cleanly_and_lists_every_public_name(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a docstring pdoc cannot read fails the build
        pdoc.pdoc("durer", output_directory=tmp_path)
    page = (tmp_path / "durer.html").read_text(encoding="utf-8")
    documented = set(re.findall(r'<section id="([A-Za-z_][A-Za-z0-9_]*)">', page))
    missing = [name for name in durer.__all__ if name not in documented]
    assert not missing, f"not in the reference: {missing}"
    assert len(durer.__all__) == len(set(durer.__all__))  # no name listed twice
