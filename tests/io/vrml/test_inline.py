"""VRML97 Inline (ISO/IEC 14772-1, 6.25): a Group of the inlined file's nodes, names kept
apart, URLs relative to the file they stand in, cycles and missing files; gzip files."""

from __future__ import annotations

import gzip

import numpy as np
import pytest

from durer.errors import DurerWarning, MeshFormatError
from durer.io.vrml.parse import load_vrml, parse_vrml

HEADER = "#VRML V2.0 utf8\n"


def write(path, body: str, zipped: bool = False):
    path.parent.mkdir(parents=True, exist_ok=True)
    data = (HEADER + body).encode()
    path.write_bytes(gzip.compress(data) if zipped else data)
    return path


@pytest.fixture
def nested(tmp_path):
    """main.wrl -> sub/a.wrl -> sub/deeper/b.wrl, each with a PROTO P and DEF S of its own."""
    write(
        tmp_path / "sub" / "deeper" / "b.wrl",
        """
    PROTO P [ exposedField SFFloat r 3 ] { Shape { geometry Sphere { radius IS r } } }
    DEF S P { }
    DEF T TimeSensor { }
    ROUTE T.fraction_changed TO S.set_r
    """,
    )
    write(
        tmp_path / "sub" / "a.wrl",
        """
    DEF S Transform { translation 0 1 0 children Inline { url "deeper/b.wrl" } }
    """,
    )
    return write(
        tmp_path / "main.wrl",
        """
    PROTO P [ ] { Shape { geometry Box { } } }
    DEF S P { }
    DEF I Inline { url [ "sub/a.wrl" ] bboxSize 1 1 1 }
    """,
    )


def test_inline_nested_two_deep(nested, tmp_path):
    doc = load_vrml(nested)
    box, inline = doc.nodes
    assert box.node("geometry").type == "Box"  # main's own P
    assert inline.type == "Group" and doc.defs["I"] is inline and inline.name == "I"
    np.testing.assert_array_equal(inline.floats("bboxSize"), [1, 1, 1])
    (a_s,) = inline.nodes("children")
    assert a_s.type == "Transform" and a_s.source == str(tmp_path / "sub" / "a.wrl")
    (b_group,) = a_s.nodes("children")
    sphere, ts = b_group.nodes("children")
    assert sphere.node("geometry").type == "Sphere"  # b's own P, not main's
    assert sphere.source == str(tmp_path / "sub" / "deeper" / "b.wrl") and sphere.line == 3
    assert doc.defs["S"] is box and set(doc.defs) == {"S", "I"}
    assert doc.routes == [(ts, "fraction_changed", sphere.node("geometry"), "radius")]
    assert doc.dropped == {}


def test_parse_vrml_resolves_inlines_against_the_path(nested):
    doc = parse_vrml(nested.read_bytes(), nested)
    assert doc.nodes[1].nodes("children")[0].type == "Transform"


def test_inline_url_given_by_is(tmp_path):
    write(tmp_path / "b.wrl", "Shape { geometry Cone { } }\n")
    main = write(
        tmp_path / "main.wrl",
        """
    PROTO Holder [ field MFString u [ ] ] { Group { children Inline { url IS u } } }
    Holder { u "b.wrl" }
    Holder { u "b.wrl" }
    """,
    )
    one, two = load_vrml(main).nodes
    (g1,), (g2,) = one.nodes("children"), two.nodes("children")
    assert g1.type == "Group" and g1.nodes("children")[0].node("geometry").type == "Cone"
    assert g1.nodes("children")[0] is not g2.nodes("children")[0]


@pytest.mark.parametrize(
    "files, words",
    [
        ({"a.wrl": 'Inline { url "a.wrl" }'}, "a.wrl -> a.wrl"),
        (
            {
                "a.wrl": 'Group { }\nInline { url "b.wrl" }',
                "b.wrl": 'Inline { url "c.wrl" }',
                "c.wrl": 'Inline { url "a.wrl" }',
            },
            "a.wrl -> b.wrl -> c.wrl -> a.wrl",
        ),
    ],
)
def test_inline_cycle_is_an_error_naming_the_chain(tmp_path, files, words):
    for name, body in files.items():
        write(tmp_path / name, body + "\n")
    with pytest.raises(MeshFormatError, match=words) as e:
        load_vrml(tmp_path / "a.wrl")
    last = list(files)[-1]
    assert e.value.path == str(tmp_path / last) and e.value.line == 2


@pytest.mark.parametrize(
    "url, words",
    [
        ("missing.wrl", "'missing.wrl': no such file"),
        ("https://example.com/x.wrl", "is remote"),
    ],
)
def test_missing_or_remote_inline_warns_once(tmp_path, url, words):
    main = write(tmp_path / "main.wrl", f'Inline {{ url "{url}" }}\nInline {{ url "{url}" }}\nShape {{ }}\n')
    with pytest.warns(DurerWarning, match=words) as got:
        doc = load_vrml(main)
    assert len([w for w in got if issubclass(w.category, DurerWarning)]) == 1
    assert [n.type for n in doc.nodes] == ["Group", "Group", "Shape"]
    assert doc.nodes[0].nodes("children") == [] and doc.dropped == {"Inline": 2}


def test_inline_without_a_path_warns():
    with pytest.warns(DurerWarning, match="no path given"):
        doc = parse_vrml(HEADER + 'Inline { url "x.wrl" }\n')
    assert doc.nodes[0].type == "Group" and doc.dropped == {"Inline": 1}


def test_an_error_in_an_inlined_file_names_that_file(tmp_path):
    write(tmp_path / "bad.wrl", "Group {\n children [\n Shape { geometry Box { size 1 2 ] } }\n")
    main = write(tmp_path / "main.wrl", 'Inline { url "bad.wrl" }\n')
    with pytest.raises(MeshFormatError) as e:
        load_vrml(main)
    assert e.value.path == str(tmp_path / "bad.wrl") and e.value.line == 4


def test_gzip_files_and_inlines(tmp_path):
    write(tmp_path / "part.wrl", "DEF P Shape { geometry Box { size 1 2 3 } }\n", zipped=True)
    main = write(tmp_path / "main.wrl.gz", 'Transform { children Inline { url "part.wrl" } }\n', zipped=True)
    assert main.read_bytes()[:2] == b"\x1f\x8b"
    for doc in (load_vrml(main), parse_vrml(main.read_bytes(), main)):
        (group,) = doc.nodes[0].nodes("children")
        (shape,) = group.nodes("children")
        assert shape.name == "P"
        np.testing.assert_array_equal(shape.node("geometry").floats("size"), [1, 2, 3])


def test_broken_gzip_is_an_error(tmp_path):
    path = tmp_path / "x.wrl"
    path.write_bytes(gzip.compress((HEADER + "Group { }\n").encode())[:-6])
    with pytest.raises(MeshFormatError, match="gzip"):
        load_vrml(path)
