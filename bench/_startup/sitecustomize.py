"""Start-up hook of bench/coldstart.py's child processes: with DURER_COMPILE_LOG set, append one
JSON line per numba compilation to that file: the kernel and its exclusive seconds (the time of
the kernels it compiles on the way taken out)."""

import os

if os.environ.get("DURER_COMPILE_LOG"):
    import json
    import time

    from numba.core import event

    _stack = []  # [start, seconds of nested compiles] per compile in progress

    class _CompileLog(event.Listener):
        def on_start(self, ev):
            _stack.append([time.perf_counter(), 0.0])

        def on_end(self, ev):
            start, nested = _stack.pop()
            took = time.perf_counter() - start
            if _stack:
                _stack[-1][1] += took
            d = ev.data["dispatcher"]
            name = f"{d.py_func.__module__}.{d.py_func.__qualname__}"
            with open(os.environ["DURER_COMPILE_LOG"], "a", encoding="utf-8") as fh:
                fh.write(json.dumps({"kernel": name, "seconds": took - nested}) + "\n")

    event.register("numba:compile", _CompileLog())
