"""Column layout of the tables that carry materials, lights and textures into kernels.

A material is a row of ``materials : (K, MAT_FIELDS) float64``, a light a row of
``lights : (L, LIGHT_FIELDS) float64``. Integer-valued fields (ids, enums) are stored as floats
and read with ``int(row[FIELD])``. The packing lives in :mod:`durer.render.tables`.
"""

from __future__ import annotations

from durer.config import SHAPE_KINDS

# --- shading: how a surface is lit and interpolated -------------------------------------------
SHADE_FLAT = 0  # one face normal, lit once per face (at its centroid)
SHADE_GOURAUD = 1  # lit per vertex in vertex processing, colours interpolated
SHADE_PHONG = 2  # normals interpolated, lit per pixel
SHADE_UNLIT = 3  # base colour (times texture), no lighting
SHADE_NORMALS = 4  # world-space normal mapped to colour: 0.5 * (n + 1)
SHADE_DEPTH = 5  # view-space depth mapped to grey, near white, far black

# --- specular model ----------------------------------------------------------------------------
SPEC_PHONG = 0  # (R . V)^n, R = 2 (N . L) N - L
SPEC_BLINN = 1  # (N . H)^n, H = normalize(L + V)

# --- material table ------------------------------------------------------------------------------
M_COLOR = 0  # 0..2 diffuse / base colour, linear RGB
M_KA = 3  # ambient coefficient
M_KD = 4  # diffuse coefficient
M_KS = 5  # specular coefficient
M_SHININESS = 6  # Phong exponent n
M_EMISSIVE = 7  # 7..9 emitted radiance Ie, linear RGB
M_OPACITY = 10  # 1 opaque, 0 invisible; < 1 drawn in the blended pass
M_SHADING = 11  # SHADE_* id
M_SPECULAR_MODEL = 12  # SPEC_* id
M_DIFFUSE_TEX = 13  # texture id or -1
M_NORMAL_TEX = 14  # texture id or -1
M_NORMAL_KIND = 15  # 0: tangent-space normal map, 1: height (bump) map
M_BUMP_SCALE = 16  # strength of the bump / normal map
M_FILTER = 17  # FILTER_* id
M_WRAP = 18  # WRAP_* id
M_SPECULAR_COLOR = 19  # 19..21 specular colour (white by default: not multiplied by the base)
M_KR = 22  # mirror reflection coefficient (ray tracer)
M_KT = 23  # transmission coefficient (ray tracer)
M_IOR = 24  # index of refraction (ray tracer)
M_CHECKER_SCALE = 25  # procedural checkerboard: squares per unit of uv (or world units); 0 = off
M_CHECKER_COLOR = 26  # 26..28 second checker colour (the first is M_COLOR)
M_DOUBLE_SIDED = 29  # 1: back faces lit with the flipped normal
MAT_FIELDS = 30

# --- lights --------------------------------------------------------------------------------------
LIGHT_AMBIENT = 0
LIGHT_DIRECTIONAL = 1
LIGHT_POINT = 2
LIGHT_SPOT = 3

L_TYPE = 0
L_COLOR = 1  # 1..3 colour times intensity, linear RGB
L_POSITION = 4  # 4..6 world position (point, spot)
L_DIRECTION = 7  # 7..9 unit world direction the light travels (directional, spot)
L_KC = 10  # attenuation 1 / (kc + kl d + kq d^2)
L_KL = 11
L_KQ = 12
L_COS_CUTOFF = 13  # spot: cosine of the cone's half angle
L_SPOT_EXPONENT = 14  # spot: falloff (cos angle)^e inside the cone, brighter in the centre
L_SHADOWS = 15  # 1: casts shadows (renderers that support them)
LIGHT_FIELDS = 16

# --- textures ------------------------------------------------------------------------------------
FILTER_NEAREST = 0
FILTER_BILINEAR = 1
FILTER_TRILINEAR = 2  # bilinear in the two nearest mip levels, blended

WRAP_REPEAT = 0
WRAP_CLAMP = 1

# Texture pack: texels (T, 4) float32 linear RGBA, every level of every texture one after the
# other, each level row-major with row 0 the top of the image; levels (nlevels, 3) int64 rows of
# (offset into texels, width, height); textures (ntex, 2) int64 rows of (first level, n levels).
# Texture coordinates: u to the right, v up; (0, 0) is the bottom-left corner of the image.
TEX_OFFSET = 0
TEX_WIDTH = 1
TEX_HEIGHT = 2

# --- analytic shapes (ray tracer) ----------------------------------------------------------------
# In object space: a sphere of radius 1 at the origin; the plane y = 0 facing +Y (uv = (x, -z));
# the box [-1, 1]^3. Each is placed by a (4, 4) world_from_object matrix.
SHAPE_SPHERE = SHAPE_KINDS["sphere"]
SHAPE_PLANE = SHAPE_KINDS["plane"]
SHAPE_BOX = SHAPE_KINDS["box"]
