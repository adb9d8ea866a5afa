"""Imported by ``robowalk batch``'s fork server: load the compiled kernels once, before any worker forks.

A worker forked from the server then starts with them in memory instead of loading numba's cache
(~0.5 s per process).
"""

from ..multibody.kernels import compile_kernels

compile_kernels()
