"""Renderers: orchestration in Python, hot loops in durer.kernels."""
