"""Shared pieces of the io tests: where the models are, small meshes, an independent OBJ
oracle."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from durer.geometry.mesh import MeshMaterial, TriangleMesh

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
SHARED = ROOT.parent / "shared" / "models"


def shared_model(name: str) -> Path:
    """A model of the shared collection beside the checkout; skip the test when absent."""
    p = SHARED / name
    if not p.is_file():
        pytest.skip(f"{p} is not available")
    return p


def area(vertices, faces) -> float:
    """Surface area: half the summed cross-product norms."""
    t = np.asarray(vertices, float)[np.asarray(faces)]
    return 0.5 * float(np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1).sum())


def volume(vertices, faces) -> float:
    """Signed volume by the divergence theorem: sum of det(a, b, c) / 6."""
    t = np.asarray(vertices, float)[np.asarray(faces)]
    return float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum() / 6.0)


def soup(mesh) -> np.ndarray:
    """(m, 3, 3) corner positions: what a file must reproduce whatever its vertex order."""
    return mesh.vertices[mesh.faces]


def cube(**kw) -> TriangleMesh:
    """The unit cube [0, 1]^3 as 12 outward triangles."""
    v = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    f = np.array(
        [
            [0, 1, 3],
            [0, 3, 2],
            [4, 6, 7],
            [4, 7, 5],
            [0, 4, 5],
            [0, 5, 1],
            [2, 3, 7],
            [2, 7, 6],
            [0, 2, 6],
            [0, 6, 4],
            [1, 5, 7],
            [1, 7, 3],
        ]
    )
    return TriangleMesh(v, f, **kw)


def grouped_cube() -> TriangleMesh:
    mats = [
        MeshMaterial(name="red", kd=(0.9, 0.1, 0.1), ks=(0.5, 0.5, 0.5), ns=32.0),
        MeshMaterial(name="blue", kd=(0.1, 0.1, 0.9), ke=(0.0, 0.0, 0.2), opacity=0.5),
    ]
    return cube(face_groups=[0] * 6 + [1] * 6, group_names=["front", "back"], materials=mats, name="cube")


def obj_oracle(path, with_uvs: bool = False):
    """A slow, plain reading of an OBJ's v / vt / f lines: positions (n, 3), the polygons as
    lists of (v, vt) corners (1-based, 0 for no vt), and with ``with_uvs`` the vt table."""
    v, vt, polys = [], [], []
    for line in Path(path).read_text().splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            v.append([float(x) for x in parts[1:4]])
        elif parts[0] == "vt":
            vt.append([float(x) for x in parts[1:3]])
        elif parts[0] == "f":
            corners = []
            for tok in parts[1:]:
                fields = (tok.split("/") + ["", ""])[:3]
                corners.append((int(fields[0]), int(fields[1]) if fields[1] else 0))
            polys.append(corners)
    return (np.array(v), polys, np.array(vt)) if with_uvs else (np.array(v), polys)
