"""PLY (Stanford polygon files) <-> TriangleMesh or PointCloud: ASCII, binary little- and big-endian.

| module | what |
|---|---|
| read | ``read_ply``: vertices, faces, tristrips, point clouds |
| header | the header: elements, properties and their types |
| body | the ASCII and binary element data, read column by column |
| write | ``write_ply``: binary little-endian by default, ASCII on request |
"""

from durer.io.ply.read import decode_tristrips, read_ply
from durer.io.ply.write import write_ply

__all__ = ["decode_tristrips", "read_ply", "write_ply"]
