"""How long a run of the workflow takes, before and while it runs (docs/performance.md, "On your machine").

:mod:`~swarmkit.eta.schedule` (the DAG as data, the list scheduler), :mod:`~swarmkit.eta.cost` (unit costs to
per-job costs, the projection), :mod:`~swarmkit.eta.calibrate` (this machine's unit costs, cached),
:mod:`~swarmkit.eta.estimate` (``swarmkit estimate``), :mod:`~swarmkit.eta.record` (a job's progress record)
and :mod:`~swarmkit.eta.progress` (``swarmkit progress``). The package imports nothing itself;
``benchmarks/bench_reproduce.py`` shares its DAG reader, scheduler and costing.
"""
