"""Applications on top of the facade: the command line, regime maps, the paper's figures, outputs.

Owns ``cli`` (the ``capbem`` command and its exit codes), ``maps`` (grids of
solves on serial, process-pool or Dask executors), ``figdata`` (the data of the
paper's figures), ``output`` (the one refuse-to-overwrite, atomic-write helper)
and ``plots`` (everything that touches matplotlib). It may import every layer
below it except ``capbem.bem``, and no underscore name from another subpackage.
"""
