"""The build step that pyproject.toml cannot declare: compiling durer's kernels into the wheel.

After the package is copied into the build folder, ``python -m durer.precompile`` runs the
common commands once there, so that numba's machine code for them lies in
``durer/kernels/__pycache__`` of the installed package and a first ``durer render`` loads it
instead of compiling (see durer.kernels._cache). ``DURER_PRECOMPILE=0`` skips it (the kernels
then compile on first use, as before); an editable install skips it too. A failure here only
warns: the package works the same, its first render is slower.
"""

import os
import subprocess
import sys

from setuptools import setup
from setuptools.command.build_py import build_py


class build_py_precompiled(build_py):
    def run(self):
        super().run()
        if os.environ.get("DURER_PRECOMPILE", "1") == "0" or getattr(self, "editable_mode", False):
            return
        build_lib = os.path.abspath(self.build_lib)
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [build_lib, os.environ.get("PYTHONPATH")])))
        env.pop("DURER_KERNEL_CACHE", None)
        print("durer: compiling the kernels of the common commands (a few minutes, once)", flush=True)
        done = subprocess.run([sys.executable, "-m", "durer.precompile"], check=False, env=env)
        if done.returncode != 0:
            print(
                "durer: warning: precompiling the kernels failed; they will compile on first use",
                file=sys.stderr,
                flush=True,
            )


setup(cmdclass={"build_py": build_py_precompiled})
