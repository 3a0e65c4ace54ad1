"""A target's projection on this machine: the DAG, this machine's calibration, the costing, the schedule.

What ``swarmkit estimate`` prints and ``swarmkit progress`` weights by (both commands are thin over this).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from swarmkit.errors import SwarmkitError


def workflow_dir(given: str | os.PathLike[str] | None = None) -> Path:
    """The workflow's folder (its Snakefile): ``given``, else the current folder if it has a Snakefile,
    else the repository this package was installed from (an editable install)."""
    candidates = [Path(given)] if given is not None else [Path.cwd(), Path(__file__).resolve().parents[3]]
    for c in candidates:
        if (c / "Snakefile").is_file():
            return c.resolve()
    where = given if given is not None else f"{Path.cwd()} (nor the package's repository)"
    raise SwarmkitError(
        f"workflow folder {where}: has no Snakefile; pass --workflow DIR (the repository root)"
    )


def config_files(given: list[str] | None, workflow: Path) -> list[Path]:
    """The config files as snakemake layers them: the workflow's config/config.yaml (the Snakefile's
    ``configfile:``), then the given ones, each relative to the current folder, else to the workflow's.

    Why the workflow's file first even when files are given: snakemake's ``--configfile`` overrides the
    Snakefile's file rather than replacing it, so a given file that names fewer datasets (the dispersion
    example's has no ``vs4``) still runs the default's; read alone, the estimate lacked them (KeyError)."""
    out = [(workflow / "config" / "config.yaml").resolve()]
    for g in given or []:
        p = Path(g)
        if not p.is_file() and not p.is_absolute() and (workflow / p).is_file():
            p = workflow / p
        if not p.is_file():
            raise SwarmkitError(f"config file {g}: does not exist")
        if p.resolve() not in out:
            out.append(p.resolve())
    return out


def run_config_file(record: dict[str, Any]) -> Path:
    """The config a run recorded (:func:`swarmkit.eta.record.write_run_record`) as a file to layer on the
    workflow's own, as the run's files were: content-addressed in the cache (so that the DAG's cache hits),
    else in a temporary folder."""
    import hashlib
    import json
    import tempfile

    from swarmkit.atomic import atomic_write_text
    from swarmkit.eta.cache import cache_dir

    text = json.dumps(record["config"], sort_keys=True, default=str)
    name = f"config-{hashlib.sha256(text.encode()).hexdigest()[:16]}.json"
    for folder in (cache_dir() / "runs", Path(tempfile.gettempdir())):
        try:
            if not (folder / name).is_file():
                atomic_write_text(folder / name, text + "\n")
            return folder / name
        except OSError:
            continue
    raise SwarmkitError(
        f"the run's config: cannot be written in {cache_dir() / 'runs'} nor in a temporary folder"
    )


@dataclass
class Estimate:
    """A target's jobs with their costs on this machine, and its projection."""

    target: str
    cores: int
    config: dict
    jobs: list
    costs: dict  # jobid -> Cost
    seconds: dict  # jobid -> projected wall seconds on the job's threads
    projection: Any  # swarmkit.eta.cost.Projection
    unmeasured: Any  # Counter: rule -> jobs priced at a start-up only
    growth: dict
    light: Any  # the light job's Cost


def estimate(
    target: str | list[str],
    cores: int,
    configfiles: list[Path],
    workflow: Path,
    calibration: dict,
    rundir: Path | None = None,
) -> Estimate:
    """Project ``target`` at ``-j cores`` with ``calibration`` (:mod:`swarmkit.eta.calibrate`); ``rundir``:
    the folder the run works in, if not the workflow's (``snakemake --directory``)."""
    from swarmkit.eta.calibrate import growth_for, rates_for
    from swarmkit.eta.cost import job_costs, job_seconds, project
    from swarmkit.eta.schedule import cached_dag_jobs
    from swarmkit.workflow_config import load_config

    config = load_config(configfiles)  # validated, its defaults filled in, as the workflow reads it
    files = [str(f) for f in configfiles]
    jobs = cached_dag_jobs(files, cores, workdir=workflow, target=target, rundir=rundir)
    starts, rates = rates_for(calibration, cores)
    growth = growth_for(config, [c for c in config["cases"] if c in rates])
    costs, unmeasured = job_costs(jobs, rates, starts, growth)
    proj = project(jobs, costs, cores)
    seconds = {j.jobid: job_seconds(j, costs[j.jobid], cores) for j in jobs}
    return Estimate(target, cores, config, jobs, costs, seconds, proj, unmeasured, growth, starts["light"])


__all__ = ["Estimate", "config_files", "estimate", "run_config_file", "workflow_dir"]
