"""The one set of numba options that every kernel of capbem.bem is compiled with.

cache: compiled code is kept beside the sources, so a new process loads it
instead of compiling. numba keys a cached kernel on its own file only: after
an edit to a callee in another file (elliptic.py under kernels.py), delete
capbem/bem/__pycache__/*.nbi and *.nbc, or the old callee stays compiled in.
nogil: kernels may run on threads. error_model numpy: a division by zero gives
inf/nan as in numpy instead of raising, so that the Python wrappers, which
validate input, decide what an invalid value means.
"""

JIT = dict(cache=True, nogil=True, error_model="numpy")
