"""glTF 2.0 materials <-> durer's Phong materials, and the images of their textures.

glTF describes surfaces physically (base colour, metallic m, roughness r); durer shades with
Phong's model. Reading maps one onto the other (also in docs/scene-format.md):

| durer | from glTF |
|---|---|
| color | baseColorFactor (rgb) |
| texture | baseColorTexture (sRGB), its sampler's filter and wrap |
| kd | 1 - 0.5 m (1 - r) (a smooth metal keeps half its light diffuse, as Phong has no environment to reflect; a rough one, whose lobe is as wide as a diffuse one, all of it) |
| ks | 0.5 (1 + m) (1 - r) |
| shininess | 2 / r^4 - 2 (Blinn-Phong's exponent for a GGX lobe of width r^2), clamped to [1, 1024] |
| specular | "blinn" |
| specular_color | white blended towards the base colour by m (metals tint their highlights) |
| ka | 0.2 |
| emissive | emissiveFactor (x KHR_materials_emissive_strength) |
| opacity | baseColorFactor alpha for alphaMode BLEND, else 1 (MASK is drawn opaque) |
| normal_map, bump_scale | normalTexture and its scale |
| double_sided | doubleSided |
| shading | "unlit" with KHR_materials_unlit |

A primitive without a material gets glTF's default material (baseColorFactor 1 1 1 1, metallic
1, roughness 1), mapped like any other: white, kd 1, ks 0, a white Lambertian surface.
durer's wrap is one mode for both axes: clamp when either of wrapS, wrapT clamps, else repeat;
MIRRORED_REPEAT is drawn as REPEAT, with a warning.

Writing goes the other way: roughness = (2 / (shininess + 2))^(1/4), metallic 1 when the
specular colour is tinted (not white) else 0. Every Phong parameter is also stored in the
material's ``extras.durer`` (a bump map, which glTF has not, as ``bump_texture``, a texture); when a material has one, durer reads its Phong fields from there
alone (fields it leaves out take durer's defaults), so durer's own round trips keep materials
exactly. A shape drawn with durer's default material (none of its own, none inherited) is
written with ``extras.durer = {"default": true}`` and read back without a material.
"""

from __future__ import annotations

import io
import math
import warnings

import numpy as np

from durer.errors import DurerWarning
from durer.io.gltf.data import BufferBuilder, GltfFile

__all__ = [
    "PHONG_KEYS",
    "decode_image",
    "pbr_from_phong",
    "phong_from_pbr",
    "read_material",
    "write_default_material",
    "write_material",
]

#: Material fields stored in extras.durer (all but images and the name).
PHONG_KEYS = (
    "color",
    "ka",
    "kd",
    "ks",
    "shininess",
    "emissive",
    "opacity",
    "shading",
    "specular",
    "specular_color",
    "normal_map_kind",
    "bump_scale",
    "filter",
    "wrap",
    "kr",
    "kt",
    "ior",
    "checker_scale",
    "checker_color",
    "double_sided",
)
_NEAREST, _LINEAR, _CLAMP, _REPEAT, _MIRROR = 9728, 9729, 33071, 10497, 33648
_MIPMAPS = (9984, 9985, 9986, 9987)


def phong_from_pbr(base_rgb, metallic: float, roughness: float) -> dict:
    """Phong parameters for a metallic-roughness surface (see the table above)."""
    m = min(max(float(metallic), 0.0), 1.0)
    r = min(max(float(roughness), 0.0), 1.0)
    base = np.clip(np.asarray(base_rgb, dtype=np.float64)[:3], 0.0, None)
    shininess = 1024.0 if r < 1e-3 else min(max(2.0 / r**4 - 2.0, 1.0), 1024.0)
    return {
        "color": base.tolist(),
        "ka": 0.2,
        "kd": 1.0 - 0.5 * m * (1.0 - r),
        "ks": 0.5 * (1.0 + m) * (1.0 - r),
        "shininess": shininess,
        "specular": "blinn",
        "specular_color": ((1.0 - m) + m * base).tolist(),
    }


def pbr_from_phong(mat: dict) -> dict:
    """``pbrMetallicRoughness`` for a durer material's fields (defaults: durer's Material)."""
    color = list(mat.get("color", (0.8, 0.8, 0.8)))
    n = float(mat.get("shininess", 32.0))
    roughness = (2.0 / (n + 2.0)) ** 0.25
    tinted = any(c < 0.999 for c in mat.get("specular_color", (1.0, 1.0, 1.0)))
    return {
        "baseColorFactor": [float(c) for c in color] + [float(mat.get("opacity", 1.0))],
        "metallicFactor": 1.0 if tinted else 0.0,
        "roughnessFactor": min(roughness, 1.0),
    }


def decode_image(data: bytes, where: str, f: GltfFile) -> np.ndarray:
    """(h, w, c) uint8 image (row 0 the top) of PNG or JPEG bytes."""
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(io.BytesIO(data)) as img:
            img.load()
            if img.mode not in ("L", "LA", "RGB", "RGBA"):
                alpha = "A" in img.getbands() or "transparency" in img.info
                img = img.convert("RGBA" if alpha else "RGB")
            a = np.asarray(img, dtype=np.uint8)
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError) as e:
        raise f.data_error(where, f"not an image Pillow can read ({e})") from None
    return a.reshape(a.shape[0], a.shape[1], -1)


class ImageCache:
    """Decoded images of a file, each decoded once (materials sharing one share the array)."""

    def __init__(self, f: GltfFile):
        self.f, self.images, self.samplers_seen = f, {}, set()

    def texture(self, info, where):
        """(image, filter, wrap) of a textureInfo, or None."""
        f = self.f
        if not isinstance(info, dict):
            return None
        tex_index = f.required(info, "index", where)
        tex = f.item("textures", tex_index, where, "texture")
        if "source" in tex:
            f.item("images", tex["source"], f"textures[{tex_index}]", "image")
        if info.get("texCoord", 0) != 0:
            warnings.warn(f"{f.path}: {where}: only TEXCOORD_0 is supported; using it", DurerWarning, stacklevel=5)
        source = tex.get("source")
        if source is None:
            return None
        if source not in self.images:
            img = f.item("images", source, f"textures[{tex_index}]", "image")
            here = f"images[{source}]"
            if "uri" in img:
                data = f.uri_bytes(img["uri"], here)
            else:
                data, _ = f.view(f.required(img, "bufferView", here), here)
            self.images[source] = decode_image(data, here, f)
        sampler = f.item("samplers", tex["sampler"], f"textures[{tex_index}]", "sampler") if "sampler" in tex else {}
        return self.images[source], _filter(sampler), self.wrap(sampler, tex.get("sampler"))

    def wrap(self, s: dict, index) -> str:
        """durer's one wrap mode for a sampler's wrapS and wrapT (see the module notes)."""
        modes = (s.get("wrapS", _REPEAT), s.get("wrapT", _REPEAT))
        if index not in self.samplers_seen:  # a sampler used by several textures: noted once
            self.samplers_seen.add(index)
            if _MIRROR in modes:
                self.f.note(
                    "MIRRORED_REPEAT texture wrapping is drawn as REPEAT (durer's textures repeat or clamp)",
                    f"samplers[{index}]",
                )
            if modes[0] != modes[1] and _CLAMP in modes:
                self.f.note(
                    "samplers that clamp on one axis and repeat on the other are drawn "
                    "clamped on both (durer has one wrap mode per texture)",
                    f"samplers[{index}]",
                )
        return "clamp" if _CLAMP in modes else "repeat"


def _filter(s: dict) -> str:
    mag, minf = s.get("magFilter"), s.get("minFilter")
    if mag == _NEAREST and minf in (None, _NEAREST):
        return "nearest"
    return "trilinear" if minf is None or minf in _MIPMAPS else "bilinear"


def read_material(f: GltfFile, index, images: ImageCache, where: str) -> dict | None:
    """The fields of a durer Material for ``materials[index]``, or for glTF's default material
    when ``index`` is None; None for the one durer writes for its own default material."""
    m = {} if index is None else f.item("materials", index, where, "material")
    here = "the default material" if index is None else f"materials[{index}]"
    extras = f.dict_of(m, "extras", here)
    own = f.dict_of(extras, "durer", f"{here}.extras")
    if own.get("default") is True:
        return None
    out = _mapped(f, m, here, images)
    if "durer" in extras:  # written by durer: its Phong fields are all there (or durer's defaults)
        out = {k: v for k, v in out.items() if k in ("texture", "normal_map")}
        out.update({k: v for k, v in own.items() if k in PHONG_KEYS})
        bump = (
            images.texture({"index": own["bump_texture"]}, f"{here}.extras.durer.bump_texture")
            if "bump_texture" in own
            else None
        )
        if bump is not None:
            out["normal_map"] = bump[0]
    if m.get("name"):
        out["name"] = str(m["name"])
    return out


def _mapped(f: GltfFile, m: dict, here: str, images: ImageCache) -> dict:
    """Phong fields of a glTF material by the mapping of the module notes."""
    pbr, at = f.dict_of(m, "pbrMetallicRoughness", here), f"{here}.pbrMetallicRoughness"
    base = f.numbers(pbr, "baseColorFactor", 4, at, [1.0, 1.0, 1.0, 1.0])
    out = phong_from_pbr(base, f.number(pbr, "metallicFactor", at, 1.0), f.number(pbr, "roughnessFactor", at, 1.0))
    ext = f.dict_of(m, "extensions", here)
    strength = f.number(
        f.dict_of(ext, "KHR_materials_emissive_strength", f"{here}.extensions"),
        "emissiveStrength",
        f"{here}.extensions",
        1.0,
    )
    out["emissive"] = [max(x, 0.0) * strength for x in f.numbers(m, "emissiveFactor", 3, here, [0.0] * 3)]
    out["opacity"] = min(max(base[3], 0.0), 1.0) if m.get("alphaMode") == "BLEND" else 1.0
    out["double_sided"] = bool(m.get("doubleSided", False))
    if "KHR_materials_unlit" in ext:
        out["shading"] = "unlit"
    tex = images.texture(pbr.get("baseColorTexture"), f"{here}.pbrMetallicRoughness.baseColorTexture")
    if tex is not None:
        out["texture"], out["filter"], out["wrap"] = tex
    normal = images.texture(m.get("normalTexture"), f"{here}.normalTexture")
    if normal is not None:
        out["normal_map"], out["normal_map_kind"] = normal[0], "normal"
        out["bump_scale"] = abs(f.number(m["normalTexture"], "scale", f"{here}.normalTexture", 1.0))
    return out


def _texture_info(buf: BufferBuilder, images: dict, img, filt: str, wrap: str, png) -> int:
    """Index of a texture for ``img`` (one image and sampler per distinct use)."""
    doc = buf.json
    key = (id(img), filt, wrap)
    if key not in images:
        if id(img) not in images:
            view = buf.view(png(img))
            doc.setdefault("images", []).append({"bufferView": view, "mimeType": "image/png"})
            images[id(img)] = len(doc["images"]) - 1
        mag = _NEAREST if filt == "nearest" else _LINEAR
        minf = {"nearest": _NEAREST, "bilinear": _LINEAR}.get(filt, 9987)
        w = _CLAMP if wrap == "clamp" else _REPEAT
        doc.setdefault("samplers", []).append({"magFilter": mag, "minFilter": minf, "wrapS": w, "wrapT": w})
        doc.setdefault("textures", []).append({"source": images[id(img)], "sampler": len(doc["samplers"]) - 1})
        images[key] = len(doc["textures"]) - 1
    return images[key]


def write_material(buf: BufferBuilder, mat: dict, images: dict, png) -> dict:
    """The JSON of a material from a durer Material's fields; ``png(image) -> bytes``."""
    out = {"pbrMetallicRoughness": pbr_from_phong(mat)}
    if mat.get("name"):
        out["name"] = str(mat["name"])
    emissive = [min(max(float(x), 0.0), 1.0) for x in mat.get("emissive", (0.0, 0.0, 0.0))]
    if any(emissive):
        out["emissiveFactor"] = emissive
    if float(mat.get("opacity", 1.0)) < 1.0:
        out["alphaMode"] = "BLEND"
    if mat.get("double_sided"):
        out["doubleSided"] = True
    if mat.get("shading") == "unlit":
        out["extensions"] = {"KHR_materials_unlit": {}}
    filt, wrap = mat.get("filter", "trilinear"), mat.get("wrap", "repeat")
    if mat.get("texture") is not None:
        out["pbrMetallicRoughness"]["baseColorTexture"] = {
            "index": _texture_info(buf, images, mat["texture"], filt, wrap, png)
        }
    own = {k: _plain(mat[k]) for k in PHONG_KEYS if mat.get(k) is not None}
    if mat.get("normal_map") is not None:
        index = _texture_info(buf, images, mat["normal_map"], filt, wrap, png)
        if mat.get("normal_map_kind", "normal") == "normal":
            out["normalTexture"] = {"index": index, "scale": float(mat.get("bump_scale", 1.0))}
        else:  # glTF has no height maps: the texture is durer's alone
            own["bump_texture"] = index
    out["extras"] = {"durer": own}
    return out


def write_default_material() -> dict:
    """The JSON of durer's default material (what a shape with no material is drawn with):
    its look for other readers, and a mark that durer reads back as "no material"."""
    return {"pbrMetallicRoughness": pbr_from_phong({}), "extras": {"durer": {"default": True}}}


def _plain(v):
    if isinstance(v, (tuple, list, np.ndarray)):
        return [float(x) for x in v]
    if isinstance(v, (bool, str)):
        return v
    return float(v) if not math.isnan(float(v)) else 0.0
