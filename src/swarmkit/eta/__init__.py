"""How long a run of the workflow takes: its DAG as data and a list scheduler (:mod:`~swarmkit.eta.schedule`).

The package imports nothing itself; ``benchmarks/bench_reproduce.py`` projects the main job's wall time
with it.
"""
