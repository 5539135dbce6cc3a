"""Applications on top of the facade: the command line, regime maps, the paper's figures, outputs.

Owns ``cli`` (the ``capbem`` command and its exit codes), ``maps`` (grids of
solves) and ``executors`` (where the points run: serial, process pool, Dask),
``figdata`` (the data of the paper's figures), ``output`` (the one
refuse-to-overwrite check and atomic write, the errors they raise) and
``plots`` (everything that touches matplotlib, through one guard). It may
import every layer below it except ``capbem.bem``, and no underscore name from
another subpackage.
"""
