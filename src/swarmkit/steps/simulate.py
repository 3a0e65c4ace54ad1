"""The ``simulate`` and ``combine`` steps: a dataset (or one shard of it) of simulated runs written as three
Parquet tables (runs, log, transitions), and the shards of a dataset concatenated into one.

A run's result depends only on ``(root_seed, case, dataset, run index)`` (:mod:`swarmkit.seeding`), so a
dataset simulated as k shards and combined is byte-identical to one simulated by a single job. The runs are
planned and turned into table rows by :mod:`swarmkit.data.dataset` (arrays in, tables out); this module owns
the files: it checks the output folder, streams the batches into :class:`swarmkit.data.TableWriter` on
temporary files and moves the three tables into place only when all are complete."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from swarmkit.cli_steps import (
    THREADS,
    Arg,
    Call,
    CostCall,
    Data,
    StepCommand,
    Work,
    arg,
    case_arg,
    log_instants,
    steps_of,
)
from swarmkit.settings import setting

if TYPE_CHECKING:
    from swarmkit.cases import CaseStudy
    from swarmkit.data.io import TableWriter

Path_ = str | os.PathLike[str]


@dataclass(frozen=True)
class Settings:
    dataset: str = setting("train", "dataset name, part of every run's seed")
    runs: int = setting(500, "runs in the whole dataset", config="datasets.{dataset}.runs", minimum=1)
    robots: str | None = setting(None, "swarm size N, or a range LO-HI drawn uniformly (None: 1-<case max>)")
    duration: float | None = setting(
        None, "simulated time T [s]", config="case_overrides.{case}.duration", exclusive_minimum=0
    )
    arena: str = setting(
        "square20", "square20 | square10 | random | wall file", config="datasets.{dataset}.arena"
    )
    policy: str = setting("random", "'random' (one per run) or a policy file")
    seed: int = setting(0, "root seed", config="root_seed", minimum=0)
    shard: str | None = setting(
        None, "write only shard I (0-based) of K (None: the whole dataset)", metavar="I/K"
    )
    engine: str = setting(
        "numba",
        "numba (point robots, the original's physics) or pymunk (rigid discs)",
        config="datasets.{dataset}.engine",
        choices=("numba", "pymunk"),
    )
    progress: bool = setting(True, "a progress bar on stderr")


@dataclass(frozen=True)
class Sharding:
    """``datasets.<name>.shards`` of the workflow: jobs a dataset is split into (never changes the bytes)."""

    shards: int = setting(
        1, "jobs the dataset is split into", config="datasets.{dataset}.shards", cli=False, minimum=1
    )


@dataclass(frozen=True)
class Inputs:
    #: The case study, with its controller-parameter overrides applied.
    case: CaseStudy = case_arg()


@dataclass(frozen=True)
class Outputs:
    #: The dataset (or shard) folder.
    folder: Path_ = arg("output dataset folder", flag="--out")


def run(
    settings: Settings,
    inputs: Inputs,
    outputs: Outputs,
    *,
    threads: int | None = None,
    on_progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Simulate the dataset (or the shard) of ``settings`` into ``outputs.folder`` (``on_progress``: see
    :func:`simulate_dataset`)."""
    from swarmkit.data.dataset import parse_shard
    from swarmkit.sim.plan import parse_robots

    s = settings
    return simulate_dataset(
        inputs.case,
        dataset=s.dataset,
        n_runs=s.runs,
        robots=parse_robots(s.robots) if s.robots is not None else None,
        arena=s.arena,
        duration=s.duration,
        policy=s.policy,
        root_seed=s.seed,
        shard=parse_shard(s.shard) if s.shard is not None else None,
        out=outputs.folder,
        threads=threads,
        progress=s.progress,
        engine=s.engine,
        on_progress=on_progress,
    )


def run_combine(shards: Sequence[Path_], outputs: Outputs) -> Path:
    """The ``combine`` step: the shard folders (any order) of one dataset -> one dataset folder."""
    return combine_datasets(outputs.folder, shards)


@contextlib.contextmanager
def _dataset_writers(
    out: Path, config: Mapping[str, Any], shard: tuple[int, int] | None
) -> Iterator[dict[str, TableWriter]]:
    """Writers of the three tables on temporary files; all three are moved into place only on success."""
    from swarmkit.atomic import atomic_path
    from swarmkit.data.io import TABLE_FILES, TableWriter

    with contextlib.ExitStack() as stack:
        # Temporary paths first, writers second: on exit every writer is closed (footer written) before
        # the first file is moved into place, so a failure while finishing leaves no table behind.
        tmps = {name: stack.enter_context(atomic_path(out / fname)) for name, fname in TABLE_FILES.items()}
        writers = {
            name: stack.enter_context(TableWriter(tmp, name, config=config, shard=shard))
            for name, tmp in tmps.items()
        }
        yield writers


def simulate_dataset(
    case: str | CaseStudy,
    *,
    dataset: str,
    n_runs: int = 500,
    robots: tuple[int, int] | None = None,
    arena: str = "square20",
    duration: float | None = None,
    policy: str | os.PathLike[str] = "random",
    root_seed: int = 0,
    shard: tuple[int, int] | None = None,
    out: str | os.PathLike[str],
    threads: int | None = None,
    progress: bool = True,
    batch_runs: int | None = None,
    engine: str = "numba",
    on_progress: Callable[[int, int], None] | None = None,
) -> Path:
    """Simulate a dataset (or one shard of it) and write runs/log/transitions.parquet into ``out``.

    Args:
        case: a case name or a CaseStudy (its ``params`` are recorded in the config).
        dataset: the dataset's name (part of every run's seed).
        n_runs: runs in the whole dataset (also when writing one shard).
        robots: swarm sizes U{lo..hi}; default 1..case.train_max_robots.
        arena: ``square20``, ``square10``, ``random`` (a new arena per run) or a wall file.
        duration: simulated time T [s]; default case.duration.
        policy: ``"random"`` (a random policy per run, as the original's data generation) or a policy file
            used by every run.
        root_seed: the root of every run's seed.
        shard: ``(i, k)``: write only shard i of k (run indices :func:`shard_range`); None: the whole set.
        out: the folder to write (created if needed).
        threads: numba worker threads for the engine (None: numba's default); with ``engine="pymunk"``
            the number of worker processes (None: one per CPU).
        progress: a tqdm progress bar over runs on stderr.
        batch_runs: runs per engine call (default :data:`BATCH_RUNS`; bounded memory; never changes the
            result).
        engine: ``"numba"`` (the batched engine) or ``"pymunk"`` (rigid discs, :mod:`swarmkit.sim.rigid`);
            recorded in the config (as ``engine``) only when it is not the default, so that numba datasets
            are the same files as before the choice existed. The numba engine's loop (``$SWARMKIT_ENGINE``,
            :mod:`swarmkit.sim.lanes`) is recorded as ``numba_engine`` when it is not the scalar one: its
            datasets have other bits, and shards of two loops do not combine.
        on_progress: called with (runs done, runs of this job) before the first batch and after each one
            (the job's progress record, :mod:`swarmkit.eta.record`); never changes the files.

    Every argument is checked before anything is written; on any error no table file is left in ``out``.
    """
    from swarmkit import seeding
    from swarmkit.cases import get_case
    from swarmkit.data.dataset import _validate, plan_runs, result_tables, shard_range
    from swarmkit.errors import SwarmkitError
    from swarmkit.policy import read_policy
    from swarmkit.sim.case import require_simulable
    from swarmkit.sim.plan import BATCH_RUNS, ArenaSource
    from swarmkit.sim.threads import limit_threads

    study = require_simulable(get_case(case) if isinstance(case, str) else case, "simulate")
    duration = float(study.duration if duration is None else duration)
    lo, hi = (1, study.train_max_robots) if robots is None else (int(robots[0]), int(robots[1]))
    _validate(study, dataset, n_runs, (lo, hi), duration, root_seed, shard)
    batch_runs = int(batch_runs or BATCH_RUNS)
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int) or threads < 1):
        raise SwarmkitError(f"threads {threads!r}: expected an integer >= 1")
    from swarmkit.sim import check_engine

    check_engine(engine)
    policy_source = str(policy)
    fixed_policy = None if policy_source == "random" else read_policy(policy, study).matrix
    run_ids = shard_range(n_runs, *shard) if shard is not None else range(n_runs)
    arenas = ArenaSource(str(arena))
    # Build (and so validate) the arena of the first run now, before any file is created.
    first = run_ids[0] if len(run_ids) else 0
    first_seq = seeding.run_seed(root_seed, study.name, dataset, first)
    arenas.get(lambda: seeding.rng(seeding.stream(first_seq, "arena")))
    out_dir = Path(out)
    if out_dir.exists() and not out_dir.is_dir():
        raise SwarmkitError(
            f"output {out_dir}: exists and is not a folder; expected a folder for the dataset"
        )
    config = {
        "case": study.name,
        "params": dict(study.params),
        "dataset": dataset,
        "n_runs": int(n_runs),
        "robots": [lo, hi],
        "arena": str(arena),
        "duration": duration,
        "policy": policy_source,
        "root_seed": int(root_seed),
    }
    if engine != "numba":
        config["engine"] = engine
    else:
        from swarmkit.sim.lanes import engine_name

        loop = engine_name()  # $SWARMKIT_ENGINE: the numba engine's loop (swarmkit.sim.lanes)
        if loop != "scalar":  # recorded when not the default: scalar datasets stay the same files
            config["numba_engine"] = loop
    from tqdm import tqdm

    from swarmkit.sim import simulate

    with (
        limit_threads(threads if engine == "numba" else None),
        _dataset_writers(out_dir, config, shard) as writers,
        tqdm(
            total=len(run_ids),
            desc=f"{study.name}/{dataset}",
            unit="run",
            disable=not progress,
        ) as bar,
    ):
        if on_progress is not None:
            on_progress(0, len(run_ids))
        for start in range(0, len(run_ids), batch_runs):
            ids = run_ids[start : start + batch_runs]
            planned = plan_runs(
                study,
                dataset=dataset,
                run_ids=ids,
                robots=(lo, hi),
                arena=str(arena),
                policy=fixed_policy,
                root_seed=int(root_seed),
                arenas=arenas,
            )
            result = simulate(study, [p.spec for p in planned], duration, engine=engine, processes=threads)
            tables = result_tables(
                result,
                planned,
                case=study.name,
                dataset=dataset,
                root_seed=int(root_seed),
                policy_source=policy_source,
                duration=duration,
            )
            for name, tbl in tables.items():
                writers[name].write(tbl)
            bar.update(len(ids))
            if on_progress is not None:
                on_progress(start + len(ids), len(run_ids))
    return out_dir


def combine_datasets(out: str | os.PathLike[str], shard_folders: Sequence[str | os.PathLike[str]]) -> Path:
    """Concatenate the shards of one dataset into ``out``: byte-identical to a single job's dataset.

    Checks that every folder is a shard of the same dataset (same producing config and shard count), that no
    shard is given twice and that together they cover every run index exactly once. Streams row groups, so
    memory stays bounded.
    """
    import numpy as np

    from swarmkit.data.dataset import shard_range
    from swarmkit.data.io import TABLE_FILES, iter_table, table_info
    from swarmkit.errors import SwarmkitError

    if not shard_folders:
        raise SwarmkitError("combine: no shard folders given; expected the folders of every shard")
    shards: list[tuple[Path, dict[str, Any], tuple[int, int]]] = []
    for folder in map(Path, shard_folders):
        if not folder.is_dir():
            raise SwarmkitError(f"{folder}: no such shard folder")
        per_table = {name: table_info(folder / fname, name) for name, fname in TABLE_FILES.items()}
        runs = per_table["runs"]
        for info in per_table.values():
            if info.config != runs.config or info.shard != runs.shard:
                raise SwarmkitError(f"{info.path}: written by a different job than {runs.path}")
        if runs.shard is None:
            raise SwarmkitError(f"{folder}: holds a whole dataset, not a shard (no swarmkit.shard metadata)")
        shards.append((folder, runs.config, runs.shard))
    first_folder, config, (_, count) = shards[0]
    by_index: dict[int, Path] = {}
    for folder, cfg, (i, k) in shards:
        if cfg != config:
            raise SwarmkitError(
                f"{folder}: a shard of a different dataset than {first_folder} (its swarmkit.config differs)"
            )
        if k != count:
            raise SwarmkitError(f"{folder}: shard of {k} shards; {first_folder} is one of {count}")
        if i in by_index:
            raise SwarmkitError(f"{folder}: shard {i}/{count} given twice (also {by_index[i]})")
        by_index[i] = folder
    missing = sorted(set(range(count)) - set(by_index))
    if missing:
        raise SwarmkitError(
            f"combine: shard(s) {', '.join(f'{i}/{count}' for i in missing)} missing; expected all {count}"
        )
    if not isinstance(config.get("n_runs"), int):
        raise SwarmkitError(
            f"{first_folder}: its swarmkit.config has no n_runs; expected shards from 'simulate'"
        )
    n_runs = config["n_runs"]
    ordered = [by_index[i] for i in range(count)]
    blocks = [shard_range(n_runs, i, count) for i in range(count)]
    for i, folder in enumerate(ordered):
        ids = [t.column("run_id").to_numpy() for t in iter_table(folder / TABLE_FILES["runs"], "runs")]
        got = np.concatenate(ids) if ids else np.zeros(0, dtype=np.int32)
        if not np.array_equal(got, np.arange(blocks[i].start, blocks[i].stop)):
            raise SwarmkitError(
                f"{folder}: its runs table does not hold exactly run ids "
                f"{blocks[i].start}..{blocks[i].stop - 1}, shard {i}/{count} of {n_runs} runs"
            )
    out_dir = Path(out)
    with _dataset_writers(out_dir, config, None) as writers:
        for name, fname in TABLE_FILES.items():
            for i, folder in enumerate(ordered):
                for tbl in iter_table(folder / fname, name):
                    ids = tbl.column("run_id").to_numpy()
                    if len(ids) and (ids.min() < blocks[i].start or ids.max() >= blocks[i].stop):
                        raise SwarmkitError(f"{folder / fname}: run ids outside shard {i}/{count}'s runs")
                    writers[name].write(tbl)
    return out_dir


def _job_name(c: Call) -> str:
    shard = f" shard {c.settings.shard}" if c.settings.shard else ""
    return f"simulate {c.args.case} {c.settings.dataset}{shard}"


def _made(c: CostCall) -> Data:
    """The runs this call writes (its shard's share of the dataset's) and their logged instants."""
    s = c.settings
    share = 1.0 / int(s.shard.split("/")[1]) if s.shard else 1.0
    duration = s.duration if s.duration is not None else c.case().duration
    return Data(runs=s.runs * share, instants=log_instants(duration))


def _cost(c: CostCall) -> Work:
    """Robot-steps: the runs' mean swarm size x their steps (pymunk: spread over its worker processes)."""
    from swarmkit.sim.plan import parse_robots

    s = c.settings
    lo, hi = parse_robots(s.robots) if s.robots is not None else (1, c.case().train_max_robots)
    duration = s.duration if s.duration is not None else c.case().duration
    robot_steps = _made(c).runs * (lo + hi) / 2 * steps_of(duration)
    if s.engine == "pymunk":
        return Work({"pymunk robot-step": robot_steps}, workers=c.args.threads or 1, start="numba")
    return Work({"robot-step": robot_steps}, start="numba")


def _combine_cost(c: CostCall) -> Work | None:
    """The shards' runs written once more (read and written again)."""
    made = _combined(c)
    return None if made is None else Work({"written instant": made.runs * made.instants}, start="numba")


def _combined(c: CostCall) -> Data | None:
    shards = [c.data(str(p)) for p in c.args.shards]
    if not shards or any(d is None for d in shards):
        return None
    return Data(runs=sum(d.runs for d in shards), instants=shards[0].instants)


#: ``swarmkit simulate`` (swarmkit.cli_steps).
CLI = StepCommand(
    run,
    Settings,
    Inputs,
    Outputs,
    extra=(THREADS,),
    progress=("run", _job_name),
    cost=_cost,
    makes=lambda c: {str(c.args.out): _made(c)},
)
#: ``swarmkit combine``.
COMBINE = StepCommand(
    run_combine,
    outputs=Outputs,
    extra=(Arg(("shards",), "the shard folders (any order)", nargs="+", metavar="SHARD_DIR"),),
    call=lambda step, c: step(c.extra["shards"], c.outputs),
    cost=_combine_cost,
    makes=lambda c: {} if _combined(c) is None else {str(c.args.out): _combined(c)},
)
