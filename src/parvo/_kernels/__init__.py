"""Numba kernels: the hot loops of the pipeline, each small and named after what it does.

Public modules check their input and then call these. With ``NUMBA_DISABLE_JIT=1`` they run
as plain Python (slowly), which makes them easy to step through.
"""
