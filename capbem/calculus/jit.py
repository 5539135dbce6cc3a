"""The one set of numba options that every kernel of capbem is compiled with (capbem.bem, and the
compiled profiles and rigid gap of capbem.model).

cache: compiled code is kept beside the sources, so a new process loads it
instead of compiling. numba keys a cached kernel on its own file only: after
an edit to a callee in another file (elliptic.py or model/shape.py under kernels.py), delete
the *.nbi and *.nbc files under capbem/, or the old callee stays compiled in.
nogil: kernels may run on threads. error_model numpy: a division by zero gives
inf/nan as in numpy instead of raising, so that the Python wrappers, which
validate input, decide what an invalid value means.

no_cfunc_wrapper: no kernel is called through a C function pointer, so numba
need not build, optimise and cache one beside each (3.8 % fewer lines of
LLVM IR for a first call, docs/performance.md, session 13).
JIT_INNER is JIT for the kernels that only other kernels call (the underscore
helpers and the Green function): no CPython wrapper either. An
empty cache compiles in about 15 % less time (docs/performance.md); a call
from one kernel to another never goes through a wrapper, so warm timings are
the same. Such a kernel cannot be called from Python.
"""

JIT = dict(cache=True, nogil=True, error_model="numpy", no_cfunc_wrapper=True)
JIT_INNER = dict(JIT, no_cpython_wrapper=True)
