"""Resolve: a visibility buffer (item id and depth per pixel) to a list of fragments.

The rasterizer stores only which item won each pixel; the barycentrics are reconstructed here,
once per surviving fragment, from the item's window corners and the pixel centre, rather than
for every fragment that passes the depth test on its way. With the screen-space barycentrics
l_k = e_k / area (e_k the edge function opposite corner k, exact for snapped corners and pixel
centres) and u_k = l_k / w_k, the perspective-correct barycentrics are b_k = u_k / q with
q = sum_k u_k. A clipped piece's corners carry barycentrics with respect to the source face
(rows of a 3 x 3 matrix B); clip-space interpolation is linear, so b_face = b_piece @ B.

Derivatives (for mipmapping) are exact at the pixel centre, per one-pixel step in +x (column)
and +y (row, downward): u_k is affine in the window position, so db_k = (du_k - b_k dq) / q.
"""

from __future__ import annotations

from durer.kernels._jit import inline, pjit, prange

__all__ = ["resolve_kernel", "attributes_kernel", "setup", "barycentrics"]


@inline
def setup(t, n_faces, win, faces, sub_win):
    """Corner data of item t: (x0, y0, x1, y1, x2, y2, u-scales s0, s1, s2) with s_k = (1/w_k) / area."""
    if t < n_faces:
        i0 = faces[t, 0]
        i1 = faces[t, 1]
        i2 = faces[t, 2]
        x0, y0, w0 = win[i0, 0], win[i0, 1], win[i0, 3]
        x1, y1, w1 = win[i1, 0], win[i1, 1], win[i1, 3]
        x2, y2, w2 = win[i2, 0], win[i2, 1], win[i2, 3]
    else:
        p = t - n_faces
        x0, y0, w0 = sub_win[p, 0, 0], sub_win[p, 0, 1], sub_win[p, 0, 3]
        x1, y1, w1 = sub_win[p, 1, 0], sub_win[p, 1, 1], sub_win[p, 1, 3]
        x2, y2, w2 = sub_win[p, 2, 0], sub_win[p, 2, 1], sub_win[p, 2, 3]
    inv_area = 1.0 / ((x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0))
    return x0, y0, x1, y1, x2, y2, w0 * inv_area, w1 * inv_area, w2 * inv_area


@inline
def barycentrics(t, px, py, corner, n_faces, sub_bary, sub_face, derivatives):
    """Source face, barycentrics and their derivatives of item t at pixel centre (px, py).

    corner : the item's ``setup``. Returns (face, b0, b1, b2, dx0, dx1, dx2, dy0, dy1, dy2),
    the derivatives 0 unless asked for.
    """
    x0, y0, x1, y1, x2, y2, s0, s1, s2 = corner
    u0 = ((x2 - x1) * (py - y1) - (y2 - y1) * (px - x1)) * s0  # edge functions opposite each corner
    u1 = ((x0 - x2) * (py - y2) - (y0 - y2) * (px - x2)) * s1
    u2 = ((x1 - x0) * (py - y0) - (y1 - y0) * (px - x0)) * s2
    iq = 1.0 / (u0 + u1 + u2)
    b0, b1, b2 = u0 * iq, u1 * iq, u2 * iq
    dx0 = dx1 = dx2 = dy0 = dy1 = dy2 = 0.0
    if derivatives:
        ux0, ux1, ux2 = (y1 - y2) * s0, (y2 - y0) * s1, (y0 - y1) * s2  # d e_k / dx = -(yb - ya)
        uy0, uy1, uy2 = (x2 - x1) * s0, (x0 - x2) * s1, (x1 - x0) * s2  # d e_k / dy = xb - xa
        qx = ux0 + ux1 + ux2
        qy = uy0 + uy1 + uy2
        dx0, dx1, dx2 = (ux0 - b0 * qx) * iq, (ux1 - b1 * qx) * iq, (ux2 - b2 * qx) * iq
        dy0, dy1, dy2 = (uy0 - b0 * qy) * iq, (uy1 - b1 * qy) * iq, (uy2 - b2 * qy) * iq
    if t < n_faces:
        return t, b0, b1, b2, dx0, dx1, dx2, dy0, dy1, dy2
    p = t - n_faces  # piece barycentrics to source-face barycentrics: b @ B
    B = sub_bary[p]
    return (sub_face[p],
            b0 * B[0, 0] + b1 * B[1, 0] + b2 * B[2, 0],
            b0 * B[0, 1] + b1 * B[1, 1] + b2 * B[2, 1],
            b0 * B[0, 2] + b1 * B[1, 2] + b2 * B[2, 2],
            dx0 * B[0, 0] + dx1 * B[1, 0] + dx2 * B[2, 0],
            dx0 * B[0, 1] + dx1 * B[1, 1] + dx2 * B[2, 1],
            dx0 * B[0, 2] + dx1 * B[1, 2] + dx2 * B[2, 2],
            dy0 * B[0, 0] + dy1 * B[1, 0] + dy2 * B[2, 0],
            dy0 * B[0, 1] + dy1 * B[1, 1] + dy2 * B[2, 1],
            dy0 * B[0, 2] + dy1 * B[1, 2] + dy2 * B[2, 2])


@inline
def _fragment(f, t, px, py, corner, n_faces, sub_bary, sub_face, derivatives, out_face, out_bary,
              out_dbdx, out_dbdy):
    """Write fragment f: the source face and barycentrics of item t at pixel centre (px, py)."""
    face, b0, b1, b2, dx0, dx1, dx2, dy0, dy1, dy2 = barycentrics(t, px, py, corner, n_faces, sub_bary,
                                                                  sub_face, derivatives)
    out_face[f] = face
    out_bary[f, 0], out_bary[f, 1], out_bary[f, 2] = b0, b1, b2
    if derivatives:
        out_dbdx[f, 0], out_dbdx[f, 1], out_dbdx[f, 2] = dx0, dx1, dx2
        out_dbdy[f, 0], out_dbdy[f, 1], out_dbdy[f, 2] = dy0, dy1, dy2


@pjit
def resolve_kernel(ids, depth, rows, row_start, win, faces, sub_win, sub_bary, sub_face, n_faces,
                   derivatives, nthreads, out_pixel, out_depth, out_face, out_bary, out_dbdx, out_dbdy):
    """Fragments of the covered pixels of a visibility buffer, in row-major pixel order.

    ids : (H, W) int32 item per pixel (face id, n_faces + piece, or -1); depth : (H, W) float32;
    rows : (H, 3) int64 per row: covered pixels, first and last covered column (from the
    rasterizer); row_start : (H,) int64 first fragment of each row; win : (N, 4) float64 window coordinates
    (x, y, z, 1/w); faces (M, 3) int32; sub_win (P, 3, 4) float64, sub_bary (P, 3, 3) float64,
    sub_face (P,) int32: the pieces of clipped faces. Out: out_pixel (F,) int64 row * W + column,
    out_depth (F,) float32, out_face (F,) int32, out_bary (F, 3) float32, and when derivatives,
    out_dbdx and out_dbdy (F, 3) float32. Rows are interleaved over the threads.
    """
    height, width = ids.shape
    for t in prange(nthreads):
        for r in range(t, height, nthreads):
            f = row_start[r]
            last = -1
            corner = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            for c in range(rows[r, 1], rows[r, 2] + 1):  # only the covered extent of the row
                item = ids[r, c]
                if item < 0:
                    continue
                if item != last:  # neighbouring pixels mostly share their item: set it up once
                    corner = setup(item, n_faces, win, faces, sub_win)
                    last = item
                out_pixel[f] = r * width + c
                out_depth[f] = depth[r, c]
                _fragment(f, item, c + 0.5, r + 0.5, corner, n_faces, sub_bary, sub_face, derivatives,
                          out_face, out_bary, out_dbdx, out_dbdy)
                f += 1


@pjit
def attributes_kernel(pixel, item, width, win, faces, sub_win, sub_bary, sub_face, n_faces, derivatives,
                      out_face, out_bary, out_dbdx, out_dbdy):
    """Source face and barycentrics (and derivatives) of a list of fragments.

    pixel : (F,) int64 row * width + column; item : (F,) int32 drawn item; other arguments and
    outputs as in resolve_kernel.
    """
    for f in prange(pixel.shape[0]):
        t = item[f]
        row = pixel[f] // width
        corner = setup(t, n_faces, win, faces, sub_win)
        _fragment(f, t, pixel[f] - row * width + 0.5, row + 0.5, corner, n_faces, sub_bary, sub_face,
                  derivatives, out_face, out_bary, out_dbdx, out_dbdy)
