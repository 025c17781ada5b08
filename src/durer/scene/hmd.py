"""The optics of a head-mounted display: a screen seen through two magnifier lenses.

Each eye looks through a thin lens of focal length f at its half of the screen, which lies
d' < f behind the lens, so the eye sees a magnified virtual image of the screen. Everything
here is pure geometry in millimetres (the physical parameters) and pixels (the screen), with
the conventions of the rest of durer: right-handed, +Y up, each eye looking down its -Z axis.

Screen coordinates: x to the right, y down, in millimetres from the screen's top-left corner or
in pixels (pixel (i, j) has its centre at (i + 0.5, j + 0.5)). The lenses' optical axes pass
through the screen's horizontal centre line, IPD / 2 either side of its vertical centre line,
and are parallel: the eyes look straight ahead.

Lens distortion (``k1``, ``k2``) is radial about each lens centre, in tan-angle units: a point
r millimetres from the lens centre on the screen has t = r / d'. The lens shows the point at
t (1 + k1 t^2 + k2 t^4) instead of t (a positive k1 is the pincushion of a magnifier); see
:mod:`durer.render.distortion` for the correction. ``chromatic`` scales that radius per colour
channel (red, green, blue): the lens bends blue more than red.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from durer.errors import SceneError
from durer.scene.camera import Camera

__all__ = ["HMD", "HMD_PRESETS", "EYES", "dispersion_scales", "check_radial_monotonic"]

EYES = ("left", "right")

#: Refractive indices of PMMA (acrylic, the usual plastic of magnifier headsets) at the
#: Fraunhofer C (656 nm), d (588 nm) and F (486 nm) lines: red, green and blue.
PMMA_INDICES = (1.4892, 1.4917, 1.4978)


def dispersion_scales(focal_length, lens_to_screen, eye_relief, indices=PMMA_INDICES):
    """Per-channel angular scale of the virtual image, (red, green, blue), green = 1.

    A thin lens's power is proportional to (n - 1), so channel c has focal length
    f_c = f (n_g - 1) / (n_c - 1). The eye sees a screen point h from the axis at the angle
    tan a = M_c h / D_c = h f_c / (f_c d' + d_eye (f_c - d')) (with M_c = f_c / (f_c - d'),
    D_c = f_c d' / (f_c - d') + d_eye); the scale is that angle over green's.
    """
    f, dp, de = float(focal_length), float(lens_to_screen), float(eye_relief)
    n = [float(v) for v in indices]

    def angle(fc):
        return fc / (fc * dp + de * (fc - dp))

    fs = [f * (n[1] - 1.0) / (nc - 1.0) for nc in n]
    g = angle(fs[1])
    return tuple(angle(fc) / g for fc in fs)


def check_radial_monotonic(k1, k2, r_max, who="hmd"):
    """Raise SceneError unless t (1 + k1 t^2 + k2 t^4) increases on [0, r_max] (tan units).

    Its derivative is 1 + 3 k1 u + 5 k2 u^2 with u = t^2, a quadratic in u: it must stay
    positive at u = 0, at u = r_max^2 and at its vertex when that lies between.
    """
    k1, k2, u_max = float(k1), float(k2), float(r_max) ** 2
    d = lambda u: 1.0 + 3.0 * k1 * u + 5.0 * k2 * u * u  # noqa: E731
    candidates = [u_max]
    if k2 != 0.0:
        v = -3.0 * k1 / (10.0 * k2)
        if 0.0 < v < u_max:
            candidates.append(v)
    bad = [u for u in candidates if not d(u) > 0.0]
    if bad:
        # where it first stops increasing: the smallest root of the derivative in (0, u_max]
        if k2 != 0.0:
            disc = 9.0 * k1 * k1 - 20.0 * k2
            roots = [(-3.0 * k1 + s * math.sqrt(max(disc, 0.0))) / (10.0 * k2) for s in (-1.0, 1.0)]
        else:
            roots = [-1.0 / (3.0 * k1)]
        roots = sorted(u for u in roots if u > 0.0)
        at = math.sqrt(roots[0]) if roots else math.sqrt(u_max)
        raise SceneError(
            f"{who}: k1 = {k1:g}, k2 = {k2:g} make the lens mapping t (1 + k1 t^2 + k2 t^4) "
            f"non-monotonic over the lens (it stops increasing at t = {at:.4g}, the lens reaches "
            f"t = {math.sqrt(u_max):.4g}): its inverse would not exist"
        )


def _positive(who, name, v):
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise SceneError(f"{who}: {name} must be a number, got {v!r}") from None
    if not (math.isfinite(x) and x > 0):
        raise SceneError(f"{who}: {name} must be a positive number, got {v!r}")
    return x


@dataclass(frozen=True)
class HMD:
    """A head-mounted display of two magnifier lenses over one screen (lengths in millimetres);
    the defaults are the View-Master VR / Cardboard v1 geometry (see HMD_PRESETS).

    | field | meaning |
    |---|---|
    | focal_length | f, of each lens |
    | lens_diameter | of each lens |
    | ipd | inter-pupillary distance, also the distance between the lens centres |
    | lens_to_screen | d', from the lens to the screen (less than f) |
    | eye_relief | d_eye, from the eye to the lens |
    | screen_width, screen_height | w', h' of the whole screen (both halves) |
    | resolution | (width, height) of the whole screen in pixels |
    | k1, k2 | radial distortion coefficients (tan-angle units, see the module docstring) |
    | chromatic | (red, green, blue) radial scale of the lens per channel; (1, 1, 1): none |
    | meters_per_unit | how many metres one scene unit is (1: the scene is in metres) |
    """

    focal_length: float = 45.0
    lens_diameter: float = 25.0
    ipd: float = 60.0
    lens_to_screen: float = 42.0
    eye_relief: float = 18.0
    screen_width: float = 132.5
    screen_height: float = 74.5
    resolution: tuple = (1920, 1080)
    k1: float = 0.441
    k2: float = 0.156
    chromatic: tuple = (1.0, 1.0, 1.0)
    meters_per_unit: float = 1.0
    name: str | None = None

    def __post_init__(self):
        who = f"hmd {self.name!r}" if self.name else "hmd"
        for f in (
            "focal_length",
            "lens_diameter",
            "ipd",
            "lens_to_screen",
            "eye_relief",
            "screen_width",
            "screen_height",
            "meters_per_unit",
        ):
            object.__setattr__(self, f, _positive(who, f, getattr(self, f)))
        res = self.resolution
        whole = lambda v: (
            not isinstance(v, bool)
            and isinstance(v, (int, float, np.integer, np.floating))  # noqa: E731
            and math.isfinite(v)
            and v == int(v)
            and v >= 2
        )  # 1280.0 from JSON is 1280
        if not isinstance(res, (tuple, list)) or len(res) != 2 or not all(whole(v) for v in res):
            raise SceneError(
                f"{who}: resolution must be two integers (width, height) of at least 2 pixels, got {res!r}"
            )
        if res[0] % 2:
            raise SceneError(f"{who}: resolution width must be even (two halves), got {res[0]}")
        object.__setattr__(self, "resolution", (int(res[0]), int(res[1])))
        for f in ("k1", "k2"):
            v = float(getattr(self, f))
            if not math.isfinite(v):
                raise SceneError(f"{who}: {f} must be a finite number, got {getattr(self, f)!r}")
            object.__setattr__(self, f, v)
        ch = np.asarray(self.chromatic, dtype=np.float64)
        if ch.shape != (3,) or not np.all(np.isfinite(ch)) or np.any(ch <= 0):
            raise SceneError(f"{who}: chromatic must be 3 positive scales (red, green, blue), got {self.chromatic!r}")
        object.__setattr__(self, "chromatic", tuple(float(v) for v in ch))
        if self.lens_to_screen >= self.focal_length:
            raise SceneError(
                f"{who}: lens_to_screen ({self.lens_to_screen:g} mm) must be less than the focal "
                f"length ({self.focal_length:g} mm): otherwise the lens forms no virtual image"
            )
        if self.ipd >= self.screen_width:
            raise SceneError(
                f"{who}: ipd ({self.ipd:g} mm) must be less than the screen width ({self.screen_width:g} mm)"
            )
        half = self.screen_width / 2.0
        if self.lens_diameter > min(half, self.screen_height):
            raise SceneError(
                f"{who}: lens_diameter ({self.lens_diameter:g} mm) is larger than its "
                f"half of the screen ({half:g} x {self.screen_height:g} mm)"
            )
        check_radial_monotonic(self.k1, self.k2, self.lens_radius_tan, who)

    # --- construction -----------------------------------------------------------------------
    @classmethod
    def preset(cls, name: str) -> HMD:
        """A named HMD (see HMD_PRESETS)."""
        if name not in HMD_PRESETS:
            raise SceneError(f"unknown hmd preset {name!r}: choose from {', '.join(HMD_PRESETS)}")
        return HMD_PRESETS[name]

    @classmethod
    def from_dict(cls, d: dict, who: str = "hmd") -> HMD:
        """An HMD from a mapping of its fields; ``preset: NAME`` starts from a preset."""
        if not isinstance(d, dict):
            raise SceneError(f"{who}: an hmd must be a mapping of its parameters, got {type(d).__name__}")
        d = dict(d)
        base = cls.preset(d.pop("preset")) if "preset" in d else cls()
        return base.replace(who=who, **d)

    def replace(self, who: str = "hmd", **changes) -> HMD:
        """A copy with some parameters changed (unknown names are refused)."""
        names = [f.name for f in fields(self)]
        for k in changes:
            if k not in names:
                raise SceneError(f"{who}: unknown parameter {k!r}; allowed: {', '.join(names)}")
        values = {n: getattr(self, n) for n in names}
        values.update(changes)
        if "resolution" in changes and isinstance(values["resolution"], list):
            values["resolution"] = tuple(values["resolution"])
        return HMD(**values)

    def to_dict(self) -> dict:
        """The fields as plain values (the inverse of from_dict)."""
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out["resolution"] = list(out["resolution"])
        out["chromatic"] = list(out["chromatic"])
        if out["name"] is None:
            del out["name"]
        return out

    # --- the lens -----------------------------------------------------------------------------
    @property
    def image_distance(self) -> float:
        """d, the signed distance of the screen's image from the lens, in mm, by the Gaussian
        thin-lens formula 1/d + 1/d' = 1/f: d = 1 / (1/f - 1/d'), negative (a virtual image on
        the screen's side of the lens)."""
        return 1.0 / (1.0 / self.focal_length - 1.0 / self.lens_to_screen)

    @property
    def magnification(self) -> float:
        """M = f / (f - d'): how much larger the virtual image is than the screen."""
        return self.focal_length / (self.focal_length - self.lens_to_screen)

    @property
    def eye_to_image(self) -> float:
        """D = |d| + d_eye: from the eye to the virtual image, in mm."""
        return abs(self.image_distance) + self.eye_relief

    @property
    def pixels_per_mm(self) -> tuple:
        """(x, y) screen pixels per millimetre."""
        return (self.resolution[0] / self.screen_width, self.resolution[1] / self.screen_height)

    @property
    def lens_radius_screen(self) -> float:
        """Radius, in mm on the screen, of what the eye sees through the lens: the ray from the
        eye past the lens rim (lens_diameter / 2 at d_eye) reaches the virtual image at
        (lens_diameter / 2) D / d_eye, which is the screen point (lens_diameter / 2) D / (d_eye M)."""
        return 0.5 * self.lens_diameter * self.eye_to_image / (self.eye_relief * self.magnification)

    @property
    def lens_radius_tan(self) -> float:
        """The same radius in tan-angle units of the distortion model (mm / d')."""
        return self.lens_radius_screen / self.lens_to_screen

    # --- per eye ------------------------------------------------------------------------------
    def _eye(self, eye):
        if eye not in EYES:
            raise SceneError(f"eye must be 'left' or 'right', got {eye!r}")
        return -1.0 if eye == "left" else 1.0

    def viewport(self, eye: str) -> tuple:
        """(x, y, width, height) in screen pixels of the eye's half of the screen."""
        s = self._eye(eye)
        w, h = self.resolution
        return (0 if s < 0 else w // 2, 0, w // 2, h)

    def lens_center(self, eye: str) -> tuple:
        """(x, y) in screen pixels of the point where the eye's optical axis meets the screen:
        IPD / 2 from the screen's centre line (not the centre of the half-screen), on its
        horizontal centre line."""
        s = self._eye(eye)
        px, py = self.pixels_per_mm
        return ((self.screen_width / 2.0 + s * self.ipd / 2.0) * px, self.screen_height / 2.0 * py)

    def frustum_bounds(self, eye: str, near: float, region=None) -> tuple:
        """(left, right, bottom, top) on the near plane z_near of the eye's off-axis frustum.

        By similar triangles, the virtual image at distance D = |d| + d_eye: a screen point h mm
        from the lens centre is seen at the tangent M h / D, so top = z_near M h' / (2 D),
        bottom = -top, and for the left eye right = z_near M (ipd / 2) / D (towards the nose),
        left = -z_near M (w' - ipd) / 2 / D; the right eye is mirrored.

        region : (x0, y0, x1, y1) in screen pixels of the area the image covers (default: the
        eye's viewport); a larger one gives the bounds of a larger eye buffer.
        """
        near = _positive("frustum", "near", near)
        if region is None:
            x, y, w, h = self.viewport(eye)
            region = (x, y, x + w, y + h)
        x0, y0, x1, y1 = (float(v) for v in region)
        cx, cy = self.lens_center(eye)
        px, py = self.pixels_per_mm
        k = near * self.magnification / self.eye_to_image  # near-plane units per screen mm
        return (k * (x0 - cx) / px, k * (x1 - cx) / px, k * (cy - y1) / py, k * (cy - y0) / py)

    def eye_offset(self, eye: str) -> float:
        """The eye's x position in head space, in scene units: -IPD/2 (left), +IPD/2 (right)."""
        return self._eye(eye) * 0.5 * self.ipd * 1e-3 / self.meters_per_unit

    def view_from_head(self, eye: str) -> np.ndarray:
        """(4, 4) T(-/+ IPD/2, 0, 0): the left eye sits at -IPD/2 in head space, so its matrix
        translates by +IPD/2 (in scene units, see meters_per_unit)."""
        m = np.eye(4)
        m[0, 3] = -self.eye_offset(eye)
        return m

    def eye_camera(self, eye: str, head_from_world=None, near=0.01, far=100.0, region=None, name=None) -> Camera:
        """The eye's camera: view_from_world = view_from_head @ head_from_world with its
        off-axis frustum (``Camera(kind="frustum")``)."""
        hw = np.eye(4) if head_from_world is None else np.asarray(head_from_world, dtype=np.float64)
        left, right, bottom, top = self.frustum_bounds(eye, near, region)
        return Camera(
            self.view_from_head(eye) @ hw,
            kind="frustum",
            left=left,
            right=right,
            bottom=bottom,
            top=top,
            near=near,
            far=far,
            name=name or f"{eye} eye",
        )

    def __repr__(self) -> str:
        return (
            f"<HMD {self.name or ''} f={self.focal_length:g} d'={self.lens_to_screen:g} "
            f"ipd={self.ipd:g} mm, {self.resolution[0]}x{self.resolution[1]}>"
        ).replace("  ", " ")


#: Named HMDs. ``viewmaster``: the View-Master VR / Google Cardboard v1 geometry with
#: Cardboard v1's published radial coefficients; the eye relief (18 mm) is not published and
#: is a typical value; ``chromatic`` is the dispersion of an acrylic lens by the thin-lens
#: model (:func:`dispersion_scales`). ``viewmaster-ideal``: the same without distortion or
#: chromatic aberration.
HMD_PRESETS = {  # HMD()'s defaults are the viewmaster's geometry
    "viewmaster": HMD(chromatic=dispersion_scales(45.0, 42.0, 18.0), name="viewmaster"),
    "viewmaster-ideal": HMD(k1=0.0, k2=0.0, name="viewmaster-ideal"),
}
