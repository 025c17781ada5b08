"""POV-Ray 3.7 as a peer for WHITTED (../shared/bench/SCENES.md): the scene as a .pov file,
rendered headless by the ``povray`` binary, which prints its own trace time.

POV-Ray is left-handed (x right, y up, z into the screen): every point has its z negated.
Also re-exported by ``bench.peers``; missing binary -> ``PeerUnavailable``.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from bench import scenes  # noqa: E402

__all__ = ["whitted_pov", "render_povray", "time_povray"]


def _pov_vec(p) -> str:
    """A durer point or direction in POV-Ray's left-handed frame: z negated (x right, y up)."""
    return f"<{p[0]:.9g}, {p[1]:.9g}, {0.0 - p[2]:.9g}>"


def _pov_finish(m: scenes.PhongMaterial) -> str:
    """POV-Ray scales ambient and diffuse (not phong) by 1 - transmit: undo that, so that the
    effective weights are ka and kd as in a Whitted shader; ``phong`` is ks max(R.V, 0)^n."""
    keep = 1.0 - m.kt
    parts = [f"ambient {m.ka / keep:.9g}", f"diffuse {m.kd / keep:.9g}", "specular 0"]
    parts.append(f"phong {m.ks:.9g} phong_size {m.shininess:.9g}" if m.ks > 0 else "phong 0")
    if m.kr > 0:
        parts.append(f"reflection {{ {m.kr:.9g} }}")
    return "finish { " + " ".join(parts) + " }"


def _pov_sphere(s: scenes.Sphere, opaque_shadows: bool) -> str:
    m = s.material
    rgb = ", ".join(f"{c:.9g}" for c in m.color)
    if m.kt == 0:
        return f"sphere {{ {_pov_vec(s.center)}, {s.radius:.9g} pigment {{ rgb <{rgb}> }} {_pov_finish(m)} }}\n"
    text = (
        f"sphere {{ {_pov_vec(s.center)}, {s.radius:.9g} pigment {{ rgbt <{rgb}, {m.kt:.9g}> }} "
        f"{_pov_finish(m)} interior {{ ior {m.ior:.9g} }}{' no_shadow' if opaque_shadows else ''} }}\n"
    )
    if opaque_shadows:
        # A Whitted shadow ray stops at any surface; POV-Ray would let light through the glass
        # (filtered). An invisible opaque twin, slightly smaller, casts the hard shadow instead.
        text += (
            f"sphere {{ {_pov_vec(s.center)}, {s.radius * 0.999:.9g} pigment {{ rgb 0 }} no_image no_reflection }}\n"
        )
    return text


def whitted_pov(scene: scenes.WhittedScene = scenes.WHITTED, opaque_shadows=True) -> str:
    """WHITTED as a POV-Ray 3.7 scene file (linear colour, no gamma; z negated)."""
    cam = scene.camera
    t = np.tan(np.radians(cam.fov_y_deg) / 2.0)
    angle = np.degrees(2.0 * np.arctan(t * cam.aspect))  # POV-Ray's angle is horizontal
    # POV-Ray's checker takes its first colour where floor(x) + floor(y) + floor(z) is even; with
    # z negated, floor(-z) = -floor(z) - 1 off the lines, so the parity swaps: odd colour first.
    odd, even = (", ".join(f"{c:.9g}" for c in col) for col in (scene.checker_odd, scene.checker_even))
    pm = scene.plane_material
    lines = [
        "#version 3.7;",
        f"global_settings {{ assumed_gamma 1.0 max_trace_level {scene.max_depth} "
        f"adc_bailout {scene.cutoff:.9g} ambient_light rgb {scene.ambient:.9g} }}",
        "background { rgb 0 }",
        f"camera {{ perspective location {_pov_vec(cam.eye)} right x*{cam.aspect:.9g} up y "
        f"angle {angle:.9g} look_at {_pov_vec(cam.target)} }}",
    ]
    lines += [f"light_source {{ {_pov_vec(li.position)} color rgb {li.intensity:.9g} }}" for li in scene.lights]
    lines.append(f"plane {{ y, 0 pigment {{ checker rgb <{odd}> rgb <{even}> }} {_pov_finish(pm)} }}")
    text = "\n".join(lines) + "\n"
    return text + "".join(_pov_sphere(s, opaque_shadows) for s in scene.spheres)


_TRACE_TIME = re.compile(r"Trace Time:.*\(([\d.]+) seconds\)")


def render_povray(
    out_png, *, aa=False, threads=2, opaque_shadows=True, scene: scenes.WhittedScene = scenes.WHITTED
) -> dict:
    """Render WHITTED with POV-Ray into ``out_png``; returns the trace and whole-process seconds.

    ``aa`` selects adaptive anti-aliasing (method 1, threshold and depth from the scene), else
    one sample per pixel. Raises PeerUnavailable when the ``povray`` binary is missing.
    """
    from bench.peers import PeerUnavailable

    binary = shutil.which("povray")
    if binary is None:
        raise PeerUnavailable("not installed: povray (Debian package povray)")
    cam = scene.camera
    with tempfile.TemporaryDirectory() as tmp:
        pov = Path(tmp) / "whitted.pov"
        pov.write_text(whitted_pov(scene, opaque_shadows))
        cmd = [
            binary,
            f"+I{pov}",
            f"+O{Path(out_png).resolve()}",
            "+FN",
            f"+W{cam.width}",
            f"+H{cam.height}",
            "-D",
            f"+WT{threads}",
            "File_Gamma=1.0",
        ]
        if aa:
            cmd += [f"+A{scene.aa_threshold:g}", "+AM1", f"+R{scene.aa_depth}"]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp)
        total = time.perf_counter() - t0
    match = _TRACE_TIME.search(proc.stderr + proc.stdout)
    if proc.returncode != 0 or match is None:
        raise RuntimeError(f"povray failed ({proc.returncode}): {proc.stderr[-2000:]}")
    return {"trace_s": float(match.group(1)), "total_s": total, "path": str(out_png), "threads": threads, "aa": aa}


def time_povray(threads=2, runs=5, out_dir=None) -> dict:
    """Medians over ``runs`` POV-Ray processes of WHITTED, 1 spp and adaptive AA; images kept."""
    from bench.peers import PeerUnavailable

    folder = Path(out_dir or tempfile.mkdtemp())
    out = {"peer": "povray", "threads": threads}
    try:
        for aa, key in ((False, "1spp"), (True, "aa")):
            path = folder / f"whitted_povray_{key}.png"
            rows = [render_povray(path, aa=aa, threads=threads) for _ in range(max(1, runs))]
            out[key] = {
                "trace_s": float(np.median([r["trace_s"] for r in rows])),
                "total_s": float(np.median([r["total_s"] for r in rows])),
                "runs": len(rows),
                "image": str(path),
            }
    except PeerUnavailable as err:
        out["error"] = str(err)
    return out
