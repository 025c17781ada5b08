"""VRML97 PROTO and EXTERNPROTO (ISO/IEC 14772-1, 4.8, 4.9): defaults and overrides by type,
nesting, DEF scopes per instance, ROUTEs in bodies, IS on events, EXTERNPROTO files."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from durer.errors import DurerWarning, MeshFormatError
from durer.io.vrml.parse import VrmlNode, load_vrml, parse_vrml
from durer.io.vrml.proto import Is

HEADER = "#VRML V2.0 utf8\n"

THING = (
    HEADER
    + """
PROTO Thing [
  field SFVec3f size 1 2 3
  field SFBool solid TRUE
  field SFString title "default"
  field MFString names [ "a" "b" ]
  field SFNode look Appearance { material Material { diffuseColor 1 0 0 } }
  field MFNode extra [ ]
  field MFInt32 index [ ]
] {
  Transform {
    children [
      Shape { appearance IS look geometry IndexedFaceSet { solid IS solid coordIndex IS index } }
      Group { children IS extra }
      WorldInfo { title IS title info IS names }
      Shape { geometry Box { size IS size } }
    ]
  }
}
DEF A Thing { }
DEF B Thing { size 4 5 6 solid FALSE title "b" names "only" look Appearance { }
              extra [ Group { } Shape { } ] index [ 0 1 2 -1 ] }
DEF C Thing { extra Group { } }
"""
)


def _expanded(doc) -> int:
    """How many nodes a walk of ``doc`` reaches, asserting that each is of a built-in type
    and holds no IS left unbound."""
    seen, todo = set(), list(doc.nodes)
    while todo:
        n = todo.pop()
        if id(n) in seen:
            continue
        seen.add(id(n))
        assert n.type not in doc.protos and not any(isinstance(v, Is) for v in n.fields.values())
        for v in n.fields.values():
            todo += [x for x in (v if isinstance(v, list) else [v]) if isinstance(x, VrmlNode)]
        todo += n.hidden
    return len(seen)


def _parts(node):
    shape, group, info, box = node.nodes("children")
    return shape, group, info, box.node("geometry")


def test_defaults_and_overrides_of_every_type():
    doc = parse_vrml(THING)
    a, b, c = doc.nodes
    assert _expanded(doc) == 9 + 10 + 10  # a body is 7; look 2 (B's 1); extra 0, 2, 1
    assert [n.type for n in doc.nodes] == ["Transform"] * 3  # the body's first node
    assert a.proto == "Thing" and doc.defs["A"] is a and a.name == "A"
    shape, group, info, box = _parts(a)
    np.testing.assert_array_equal(box.floats("size"), [1, 2, 3])
    assert shape.node("geometry").flag("solid", False) is True
    assert shape.node("geometry").floats("coordIndex").size == 0
    assert info.get("title") == "default" and info.strings("info") == ["a", "b"]
    np.testing.assert_array_equal(shape.node("appearance").node("material").floats("diffuseColor"), [1, 0, 0])
    assert group.nodes("children") == []
    shape, group, info, box = _parts(b)
    np.testing.assert_array_equal(box.floats("size"), [4, 5, 6])
    assert shape.node("geometry").flag("solid", True) is False
    np.testing.assert_array_equal(shape.node("geometry").floats("coordIndex"), [0, 1, 2, -1])
    assert info.get("title") == "b" and info.strings("info") == ["only"]
    assert shape.node("appearance").node("material") is None
    assert [n.type for n in group.nodes("children")] == ["Group", "Shape"]
    assert [n.type for n in _parts(c)[1].nodes("children")] == ["Group"]  # one node for MFNode


def test_instances_are_distinct_nodes_defaults_included():
    doc = parse_vrml(THING)
    a, b, c = doc.nodes
    assert len({id(x) for x in (a, b, c)}) == 3
    look_a, look_c = _parts(a)[0].node("appearance"), _parts(c)[0].node("appearance")
    assert look_a is not look_c  # an SFNode default is copied per instance
    np.testing.assert_array_equal(look_c.node("material").floats("diffuseColor"), [1, 0, 0])


def test_nested_protos_pass_values_through():
    doc = parse_vrml(
        HEADER
        + """
    PROTO Paint [ field SFColor c 0 0 1 ] { Material { diffuseColor IS c } }
    PROTO Ball [ field SFColor colour 0 1 0 field SFFloat r 1 ] {
      Shape { appearance Appearance { material Paint { c IS colour } }
              geometry Sphere { radius IS r } }
      Shape { appearance Appearance { material Paint { } } }
    }
    Ball { }
    Ball { colour 1 0 0 r 2.5 }
    """
    )
    first, second = doc.nodes
    assert _expanded(doc) == 2 * 7  # 2 Shapes, 2 Appearances, 2 Materials, a Sphere
    for node, colour, r in ((first, [0, 1, 0], 1), (second, [1, 0, 0], 2.5)):
        mat = node.node("appearance").node("material")
        assert mat.type == "Material" and mat.proto == "Paint"
        np.testing.assert_array_equal(mat.floats("diffuseColor"), colour)
        np.testing.assert_array_equal(node.node("geometry").floats("radius"), [r])
        (rest,) = node.hidden  # the body's second Shape: there, not rendered
        np.testing.assert_array_equal(rest.node("appearance").node("material").floats("diffuseColor"), [0, 0, 1])


def test_proto_declared_in_a_body_is_local_to_it():
    doc = parse_vrml(
        HEADER
        + """
    PROTO Outer [ field SFFloat r 2 ] {
      PROTO Ball [ field SFFloat radius 1 ] { Shape { geometry Sphere { radius IS radius } } }
      Group { children [ Ball { radius IS r } Ball { } ] }
    }
    Outer { r 3 }
    Ball { radius 7 }
    """
    )
    outer, ball = doc.nodes
    radii = [s.node("geometry").floats("radius")[0] for s in outer.nodes("children")]
    assert radii == [3.0, 1.0]
    assert ball.type == "Ball" and ball.proto is None  # not declared here: an unknown node


def test_def_names_and_routes_are_per_instance():
    doc = parse_vrml(
        HEADER
        + """
    PROTO Spin [ ] {
      DEF T Transform { children DEF S Shape { } }
      DEF TS TimeSensor { loop TRUE }
      ROUTE TS.fraction_changed TO T.set_rotation
    }
    DEF T Group { }
    DEF A Spin { }
    DEF B Spin { }
    """
    )
    top, a, b = doc.nodes
    assert doc.defs["T"] is top and "TS" not in doc.defs and "S" not in doc.defs
    assert a is not b and a.name == "A" and b.name == "B"
    (ts_a,), (ts_b,) = a.hidden, b.hidden
    assert ts_a is not ts_b and ts_a.type == "TimeSensor" and ts_a.flag("loop", False)
    assert a.nodes("children")[0] is not b.nodes("children")[0]
    assert doc.routes == [(ts_a, "fraction_changed", a, "set_rotation"), (ts_b, "fraction_changed", b, "set_rotation")]


def test_a_body_does_not_see_the_files_def_names():
    with pytest.raises(MeshFormatError, match="USE of 'M'") as e:
        parse_vrml(
            HEADER + "DEF M Material { }\nPROTO P [ ] {\n Shape { appearance Appearance { material USE M } } }\n",
            "x.wrl",
        )
    assert e.value.line == 4


def test_is_on_events_connects_routes_to_the_inner_nodes():
    doc = parse_vrml(
        HEADER
        + """
    PROTO Door [ eventIn SFTime open exposedField SFVec3f where 0 0 0 eventOut SFBool isOpen ] {
      Transform { translation IS where children DEF TS TimeSensor { startTime IS open
                                                                    isActive IS isOpen } }
      Script { eventIn SFTime go IS open }
    }
    DEF D Door { where 1 2 3 }
    DEF Clock TimeSensor { }
    DEF Sink Script { eventIn SFBool got }
    ROUTE Clock.touchTime TO D.open
    ROUTE D.isOpen TO Sink.got
    DEF Mover PositionInterpolator { }
    ROUTE Mover.value_changed TO D.set_where
    """
    )
    door, clock, sink, mover = doc.nodes
    assert _expanded(doc) == 3 + 3  # the body's 3 and the file's 3
    ts, (script,) = door.node("children"), door.hidden
    np.testing.assert_array_equal(door.floats("translation"), [1, 2, 3])
    assert "startTime" not in ts.fields  # an eventIn holds no value: the field's default stays
    assert doc.routes == [
        (clock, "touchTime", ts, "startTime"),
        (clock, "touchTime", script, "go"),
        (ts, "isActive", sink, "got"),
        (mover, "value_changed", door, "translation"),
    ]


def test_a_route_before_its_def_and_to_an_unknown_interface_field():
    doc = parse_vrml(HEADER + "ROUTE A.x TO B.y\nDEF A Group { }\nDEF B Group { }\n")
    assert doc.routes == [(doc.nodes[0], "x", doc.nodes[1], "y")]
    with pytest.raises(MeshFormatError, match="an instance of P, has no field 'shut'") as e:
        parse_vrml(
            HEADER + "PROTO P [ eventIn SFBool open ] { Group { } }\nDEF D P { }\n"
            "DEF G Group { }\nROUTE G.x TO D.shut\n",
            "x.wrl",
        )
    assert e.value.line == 5


@pytest.mark.parametrize(
    "text, line, words",
    [
        (
            "PROTO P [ field SFVec3f s 1 1 1 ] { Group { } }\nP {\n s 1 2 }\n",
            4,
            r"P.s \(SFVec3f\) needs 3 numbers, got 2",
        ),
        ("PROTO P [ field SFBool b TRUE ] { Group { } }\nP { b 1 }\n", 3, "needs TRUE or FALSE"),
        ("PROTO P [ field MFInt32 i [] ] { Group { } }\nP { i [ 1.5 ] }\n", 3, "needs integers"),
        ('PROTO P [ field SFNode n NULL ] { Group { } }\nP { n "x" }\n', 3, "needs a node"),
        ("PROTO P [ eventIn SFBool go ] { Group { } }\nP {\n go TRUE }\n", 4, "it takes no value"),
        (
            ("PROTO P [ field SFFloat f 1 ] {\n Group { } }\nPROTO Q [ field SFColor c 1 1 1 ] {\n P { f IS c } }\n"),
            5,
            "a SFFloat cannot stand for the SFColor c",
        ),
        ("PROTO P [ field SFThing f 1 ] { Group { } }\n", 2, "unknown field type 'SFThing'"),
        ("PROTO P [ field SFFloat f 1\n field SFFloat f 2 ] { Group { } }\n", 3, "declares 'f' twice"),
        ("PROTO P [ ] { }\n", 2, "empty body"),
        ("Group { children IS kids }\n", 2, "only valid inside a PROTO body"),
    ],
)
def test_errors_name_the_line(text, line, words):
    with pytest.raises(MeshFormatError, match=words) as e:
        parse_vrml(HEADER + text, "x.wrl")
    assert e.value.line == line and e.value.path == "x.wrl"


LIB = (
    HEADER
    + """PROTO First [ field SFFloat r 1 ] { Shape { geometry Sphere { radius IS r } } }
PROTO Second [ field SFVec3f s 1 1 1 field SFFloat unused 0 ] {
  Shape { geometry Box { size IS s } }
}
"""
)


@pytest.fixture
def lib(tmp_path):
    (tmp_path / "protos").mkdir()
    (tmp_path / "scenes").mkdir()
    (tmp_path / "protos" / "lib.wrl").write_text(LIB)
    return tmp_path


def test_externproto_with_and_without_a_name(lib):
    main = lib / "scenes" / "main.wrl"
    main.write_text(
        HEADER
        + """
    EXTERNPROTO Cube [ field SFVec3f s ] [ "missing.wrl#Second" "../protos/lib.wrl#Second" ]
    EXTERNPROTO Ball [ field SFFloat r ] "../protos/lib.wrl"
    Cube { }
    Cube { s 2 3 4 }
    Ball { }
    """
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # one url of a list missing is no cause to warn
        doc = load_vrml(main)
    c1, c2, ball = doc.nodes
    np.testing.assert_array_equal(c1.node("geometry").floats("size"), [1, 1, 1])  # lib's default
    np.testing.assert_array_equal(c2.node("geometry").floats("size"), [2, 3, 4])
    assert c1.proto == "Second" and ball.node("geometry").floats("radius")[0] == 1.0
    assert ball.source == str(lib / "protos" / "lib.wrl") and ball.line == 2
    assert c1.node("geometry") is not c2.node("geometry") and doc.dropped == {}


def test_externproto_types_must_match(lib):
    main = lib / "scenes" / "main.wrl"
    main.write_text(HEADER + 'EXTERNPROTO Cube [ field SFColor s ] "../protos/lib.wrl#Second"\nCube { }\n')
    with pytest.raises(MeshFormatError, match="declares SFColor s, the PROTO SFVec3f s") as e:
        load_vrml(main)
    assert e.value.path == str(main) and e.value.line == 2


@pytest.mark.parametrize(
    "url, words",
    [
        ("nowhere.wrl#Gone", "'nowhere.wrl#Gone': no such file"),
        ("http://example.com/x.wrl#Gone", "is remote"),
        ("../protos/lib.wrl#Third", "declares no PROTO Third"),
    ],
)
def test_missing_or_remote_externproto_warns_once_and_drops_the_instances(lib, url, words):
    main = lib / "scenes" / "main.wrl"
    main.write_text(
        HEADER
        + f"""EXTERNPROTO Gone [ field SFFloat r ] "{url}"
    Group {{ children [ Gone {{ r 2 }} Gone {{ }} Shape {{ }} ] }}
    Shape {{ geometry Gone {{ }} }}
    DEF G Gone {{ }}
    DEF T TimeSensor {{ }}
    ROUTE T.fraction_changed TO G.r
    """
    )
    with pytest.warns(DurerWarning, match=words) as got:
        doc = load_vrml(main)
    assert len([w for w in got if issubclass(w.category, DurerWarning)]) == 1
    group, shape, ts = doc.nodes
    assert ts.type == "TimeSensor" and [n.type for n in group.nodes("children")] == ["Shape"]
    assert shape.get("geometry", "absent") is None and doc.defs["G"] is None
    assert doc.routes == [] and doc.dropped == {"EXTERNPROTO Gone": 4, "ROUTE": 1}


def test_externproto_without_a_path_is_unresolvable():
    with pytest.warns(DurerWarning, match="no path given"):
        doc = parse_vrml(HEADER + 'EXTERNPROTO X [ ] "x.wrl"\nGroup { children X { } }\n')
    assert doc.nodes[0].nodes("children") == [] and doc.dropped == {"EXTERNPROTO X": 1}
    assert isinstance(doc.nodes[0], VrmlNode)
