"""durer: a 3D rendering engine, the classic graphics pipeline on the CPU."""
from durer.errors import DurerError, DurerWarning, MeshFormatError, RenderError, SceneError

__version__ = "0.1.0"
