"""Applications on top of the facade: the command line, regime maps, fits, the paper's figures, outputs.

Owns ``cli`` (the ``capbem`` command and its exit codes), ``maps`` (grids of
solves) and ``executors`` (where the points run: serial, process pool, Dask),
``figdata`` (the data of the paper's figures), ``fit`` (``capbem fit``: least
squares with uncertainties), ``fitparams`` (its parameters, each mapped onto its
domain), ``fitdata`` (its measured data: CSV or AFM
files), ``fitmodels`` (the models it fits), ``sweepout`` (the CSV and summary
of a quantity sweep), ``output`` (the one refuse-to-overwrite check and
atomic write, the errors they raise) and ``plots`` (everything that touches
matplotlib, through one guard: ``figures``, ``curveplot``, ``mapplot``,
``forceplot``, ``sweepplot``, ``roughplot``). It may
import every layer below it except ``capbem.bem``, and no underscore name from
another subpackage.
"""
