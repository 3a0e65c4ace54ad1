"""``swarmkit online A --variant shared --desired results/A/desired.json --out T.parquet --npz M.npz``.

The robots start from a blank Model 2 and learn it while they run, re-optimising their policy for S_des once
per decision period (paper section "Framework implementation with online learning", Fig. 12). Declared here
rather than in :mod:`swarmkit.steps.online`, whose ``run`` takes the case and S_des file as arguments of their
own: the step's ``Settings`` are its options all the same (swarmkit.cli_steps).
"""

from __future__ import annotations

from pathlib import Path

from swarmkit.cli_steps import CASE, Arg, StepCommand
from swarmkit.steps import online

CLI = StepCommand(
    online.run,
    online.Settings,
    extra=(
        CASE,
        Arg(("--desired",), "desired-state file of the case (desired.json)", required=True),
        Arg(("--out",), "output Parquet table: F_g(t) of every run", required=True, type=Path),
        Arg(("--npz",), "output NPZ file: final policies and models", required=True, type=Path),
    ),
    call=lambda step, c: step(
        c.settings,
        c.extra["case"],
        c.extra["desired"],
        online.Outputs(table=c.extra["out"], npz=c.extra["npz"]),
    ),
)
