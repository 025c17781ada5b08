"""The VRML97 parser: values by shape, DEF / USE, comments, ROUTEs, Scripts, errors.

PROTO and EXTERNPROTO: test_proto.py; Inline and gzip: test_inline.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from durer.errors import MeshFormatError
from durer.io import parse_vrml

HEADER = "#VRML V2.0 utf8\n"


def test_values_of_every_shape():
    doc = parse_vrml(
        HEADER
        + """
    # a comment
    DEF T Transform {
      translation 1 2 3   rotation 0 1 0 1.5708
      children [
        Shape { geometry Box { size 2, 2, 2 } }
        WorldInfo { title "a \\"quoted\\" title" info [ "one" "two" ] }
      ]
    }
    Switch { whichChoice -1 choice [] }
    Shape { geometry IndexedFaceSet { solid FALSE coordIndex [ 0 1 2 -1 ] color NULL
            texCoord TextureCoordinate { point [ 0x10 0.5, 1e-1 .5 ] } } }
    """
    )
    t, switch, shape = doc.nodes
    assert t.name == "T" and doc.defs["T"] is t
    np.testing.assert_array_equal(t.floats("translation"), [1, 2, 3])
    np.testing.assert_allclose(t.floats("rotation"), [0, 1, 0, 1.5708])
    box, info = t.nodes("children")
    np.testing.assert_array_equal(box.node("geometry").floats("size"), [2, 2, 2])
    assert info.get("title") == 'a "quoted" title' and info.strings("info") == ["one", "two"]
    assert switch.get("choice") == [] and switch.nodes("choice") == []
    ifs = shape.node("geometry")
    assert ifs.flag("solid", True) is False and ifs.get("color") is None
    np.testing.assert_array_equal(ifs.floats("coordIndex"), [0, 1, 2, -1])
    np.testing.assert_array_equal(ifs.node("texCoord").floats("point"), [16, 0.5, 0.1, 0.5])


def test_use_is_the_same_node_and_routes_are_kept():
    doc = parse_vrml(
        HEADER
        + """
    DEF M Material { diffuseColor 1 0 0 }
    Shape { appearance Appearance { material USE M } }
    DEF TS TimeSensor { loop TRUE }
    ROUTE TS.fraction_changed TO M.set_transparency
    """
    )
    assert doc.nodes[1].node("appearance").node("material") is doc.nodes[0]
    assert doc.routes == [(doc.defs["TS"], "fraction_changed", doc.nodes[0], "set_transparency")]
    assert doc.nodes[2].flag("loop", False) is True


def test_script_interface_declarations():
    doc = parse_vrml(
        HEADER
        + """
    Script { eventIn SFFloat set_x eventOut SFFloat x_changed field SFFloat x 0.5
             field MFString names [ "a" ] url "javascript: function set_x(v) {}" }
    """
    )
    s = doc.nodes[0]
    np.testing.assert_array_equal(s.floats("x"), [0.5])
    assert s.strings("names") == ["a"] and "set_x" not in s.fields


def test_big_numeric_lists_parse_in_bulk_and_count_lines():
    pts = ",\n".join(f"{i} {i + 0.5} {-i}" for i in range(2000))
    doc = parse_vrml(
        HEADER + f"Coordinate {{ point [\n{pts}\n] }}\nFoo {{ bar }}\n".replace("Foo { bar }", "Group { }")
    )
    p = doc.nodes[0].floats("point").reshape(-1, 3)
    np.testing.assert_array_equal(p[:, 0], np.arange(2000))
    assert doc.nodes[1].line == 2000 + 4  # line numbers kept through the bulk path


@pytest.mark.parametrize(
    "text, line, words",
    [
        ("Group {\n children [\n Shape { }\n", 5, "file ends"),
        ("Shape {\n geometry USE Nothing\n}\n", 3, "USE of 'Nothing'"),
        ("PROTO Thing [ field SFFloat a 1 ] { Group { } }\nThing {\n b 2 }\n", 4, "Thing has no field 'b'"),
        ("PROTO Thing [ field SFFloat a 1 ] {\n Material { diffuseColor IS c } }\n", 3, "PROTO Thing declares no 'c'"),
        ('PROTO Thing [ field SFFloat a 1 ] { Group { } }\nThing { a "x" }\n', 3, r"Thing.a \(SFFloat\) needs numbers"),
        ("PROTO Thing [ field SFFloat a 1 ] {\n Group { }\n", 4, "file ends inside the body"),
        ("Group {\n ROUTE A.x TO B.y\n}\n", 3, "no node is DEF 'A' in this file"),
        ("Coordinate {\n point [ 1 2 3,\n 4 x 6 ]\n}\n", 4, "unexpected 'x'"),
        ("Group }\n", 2, "expected '{'"),
        ('Script { url "javascript:\n function f() { }\n" }\nGroup }\n', 5, "expected '{'"),
        ("Transform { translation 1 2 3 ' }\n", 2, "unexpected character"),
        ('WorldInfo {\n title "never closed }\n', 3, "unexpected character"),
        ("Material { diffuseColor IS c }\n", 2, "IS"),
    ],
)
def test_errors_name_the_line(text, line, words):
    with pytest.raises(MeshFormatError, match=words) as e:
        parse_vrml(HEADER + text, "x.wrl")
    assert e.value.line == line


@pytest.mark.parametrize(
    "data, words",
    [
        ("", "empty"),
        ("#VRML V1.0 ascii\nSeparator { }\n", "VRML 1.0"),
        ("Group { }\n", "#VRML V2.0"),
        (b'#VRML V2.0 utf8\nWorldInfo { title "\xff" }', "UTF-8"),
    ],
)
def test_header_and_encoding(data, words):
    with pytest.raises(MeshFormatError, match=words):
        parse_vrml(data, "x.wrl")


def test_a_node_without_a_field_name_is_read_as_a_child_with_a_warning():
    import pytest as _pytest

    from durer.errors import DurerWarning

    text = "#VRML V2.0 utf8\nTransform { translation 1 0 0\n DEF A Shape { }\n Group { }\n children [ Shape { } ] }\n"
    with _pytest.warns(DurerWarning, match=r"x.wrl:3: Transform holds a node without a field name"):
        doc = parse_vrml(text, "x.wrl")
    kids = doc.nodes[0].nodes("children")
    assert [k.type for k in kids] == ["Shape", "Group", "Shape"] and kids[0] is doc.defs["A"]
