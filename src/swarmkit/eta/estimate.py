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


def _deep_update(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        out[k] = _deep_update(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _schema_defaults(schema: dict) -> dict:
    """The ``default`` values of a JSON schema's object properties, nested (no $ref resolution)."""
    out: dict[str, Any] = {}
    for name, prop in schema.get("properties", {}).items():
        if not isinstance(prop, dict):
            continue
        if "default" in prop:
            out[name] = prop["default"]
        if prop.get("type") == "object" and "properties" in prop:
            sub = _schema_defaults(prop)
            if sub:
                out[name] = _deep_update(out.get(name, {}) if isinstance(out.get(name), dict) else {}, sub)
    return out


def read_config(configfiles: list[Path], workflow: Path) -> dict:
    """The config files layered as snakemake does (later ones win, mappings merged), over the schema's
    defaults (workflow/schemas/config.schema.yaml)."""
    import yaml

    config: dict = {}
    schema = workflow / "workflow" / "schemas" / "config.schema.yaml"
    if schema.is_file():
        config = _schema_defaults(yaml.safe_load(schema.read_text()))
    for f in configfiles:
        try:
            data = yaml.safe_load(Path(f).read_text()) or {}
        except OSError as exc:
            raise SwarmkitError(f"config file {f}: cannot be read ({exc.strerror})") from None
        if not isinstance(data, dict):
            raise SwarmkitError(f"config file {f}: expected a mapping of settings")
        config = _deep_update(config, data)
    for key in ("cases", "datasets"):
        if key not in config:
            raise SwarmkitError(f"config {', '.join(map(str, configfiles))}: has no {key!r}")
    return config


def config_files(given: list[str] | None, workflow: Path) -> list[Path]:
    """The config files (default: the workflow's config/config.yaml), relative to the current folder, else
    to the workflow's."""
    if not given:
        return [workflow / "config" / "config.yaml"]
    out = []
    for g in given:
        p = Path(g)
        if not p.is_file() and not p.is_absolute() and (workflow / p).is_file():
            p = workflow / p
        if not p.is_file():
            raise SwarmkitError(f"config file {g}: does not exist")
        out.append(p.resolve())
    return out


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
    target: str,
    cores: int,
    configfiles: list[Path],
    workflow: Path,
    calibration: dict,
) -> Estimate:
    """Project ``target`` at ``-j cores`` with ``calibration`` (:mod:`swarmkit.eta.calibrate`)."""
    from swarmkit.eta.calibrate import growth_for, units_for_config
    from swarmkit.eta.cost import job_costs, job_seconds, project
    from swarmkit.eta.schedule import cached_dag_jobs

    config = read_config(configfiles, workflow)
    jobs = cached_dag_jobs([str(f) for f in configfiles], cores, workdir=workflow, target=target)
    light, units = units_for_config(calibration, config, cores)
    growth = growth_for(config, list(units))
    costs, unmeasured = job_costs(jobs, units, light, config, growth)
    proj = project(jobs, costs, cores)
    seconds = {j.jobid: job_seconds(j, costs[j.jobid], cores) for j in jobs}
    return Estimate(target, cores, config, jobs, costs, seconds, proj, unmeasured, growth, light)


__all__ = ["Estimate", "config_files", "estimate", "read_config", "workflow_dir"]
