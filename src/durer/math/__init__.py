"""durer.math: pure numpy geometry and colour, no numba, no state.

Conventions: right-handed, +Y up, the camera looks down -Z; (4, 4) float64 matrices on column
vectors named ``a_from_b``; points in rows transform as ``P @ M[:3, :3].T + M[:3, 3]``;
quaternions (w, x, y, z); radians. Modules:

- :mod:`~durer.math.vec` - lengths, normalisation, dot, cross, reflect, refract
- :mod:`~durer.math.transform` - 3D (4, 4) builders, compose, apply, rigid inverse, normals
- :mod:`~durer.math.transform2d` - 2D (3, 3) builders and apply
- :mod:`~durer.math.euler` - Tait-Bryan angles (scipy's order strings) <-> matrices
- :mod:`~durer.math.quat` - the Quaternion value and slerp; :mod:`~durer.math.quat_ops` the
  batched array functions behind it
- :mod:`~durer.math.camera` - look_at, perspective, frustum, ortho, viewport, OpenCV intrinsics
- :mod:`~durer.math.color` - linear <-> sRGB, 8- and 16-bit conversions
- :mod:`~durer.math.bounds` - axis-aligned bounding boxes
"""

from durer.math._validate import MathError
from durer.math.bounds import (
    bounding_box,
    box_center,
    box_corners,
    box_diagonal,
    box_size,
    transform_box,
    union_boxes,
)
from durer.math.camera import (
    cv_from_gl,
    frustum,
    gl_from_cv,
    intrinsics_to_frustum,
    look_at,
    ortho,
    perspective,
    perspective_from_intrinsics,
    viewport,
)
from durer.math.color import (
    from_uint8,
    from_uint16,
    linear_from_srgb,
    srgb_from_linear,
    to_uint8,
    to_uint16,
)
from durer.math.euler import GIMBAL_TOL, GimbalLockWarning, euler_to_matrix, matrix_to_euler
from durer.math.quat import Quaternion, slerp
from durer.math.quat_ops import (
    quat_conjugate,
    quat_from_axis_angle,
    quat_from_matrix,
    quat_from_rotvec,
    quat_multiply,
    quat_normalize,
    quat_rotate,
    quat_slerp,
    quat_to_matrix,
    quat_to_rotvec,
)
from durer.math.transform import (
    affine,
    apply_points,
    apply_vectors,
    compose,
    frame_to_world,
    identity,
    normal_matrix,
    reflect_plane,
    rigid_inverse,
    rotate,
    rotate_about,
    rotate_x,
    rotate_y,
    rotate_z,
    scale,
    shear,
    translate,
)
from durer.math.transform2d import (
    apply_points2d,
    apply_vectors2d,
    reflect2d,
    rotate2d,
    scale2d,
    shear2d,
    translate2d,
)
from durer.math.vec import cross, dot, norm, normalize, reflect, refract

__all__ = [
    # errors and warnings
    "MathError",
    "GimbalLockWarning",
    "GIMBAL_TOL",
    # vec
    "norm",
    "normalize",
    "dot",
    "cross",
    "reflect",
    "refract",
    # transform (3D)
    "identity",
    "affine",
    "translate",
    "scale",
    "rotate_x",
    "rotate_y",
    "rotate_z",
    "rotate",
    "rotate_about",
    "shear",
    "reflect_plane",
    "frame_to_world",
    "compose",
    "apply_points",
    "apply_vectors",
    "rigid_inverse",
    "normal_matrix",
    # transform2d
    "translate2d",
    "scale2d",
    "rotate2d",
    "shear2d",
    "reflect2d",
    "apply_points2d",
    "apply_vectors2d",
    # euler
    "euler_to_matrix",
    "matrix_to_euler",
    # quaternions
    "Quaternion",
    "slerp",
    "quat_multiply",
    "quat_conjugate",
    "quat_normalize",
    "quat_to_matrix",
    "quat_from_matrix",
    "quat_from_axis_angle",
    "quat_from_rotvec",
    "quat_to_rotvec",
    "quat_rotate",
    "quat_slerp",
    # camera
    "look_at",
    "perspective",
    "frustum",
    "ortho",
    "viewport",
    "intrinsics_to_frustum",
    "perspective_from_intrinsics",
    "cv_from_gl",
    "gl_from_cv",
    # color
    "srgb_from_linear",
    "linear_from_srgb",
    "to_uint8",
    "to_uint16",
    "from_uint8",
    "from_uint16",
    # bounds
    "bounding_box",
    "box_center",
    "box_size",
    "box_diagonal",
    "box_corners",
    "transform_box",
    "union_boxes",
]
