"""The run-time projection and the progress reader (swarmkit.eta): the weighting of jobs by their projected
cost, the jobs' progress records, the reader on synthetic and on the tiny config's results trees (a running,
a stalled and a killed job), the calibration cache, and the commands' errors. Nothing here times anything:
the costs are given."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import scaled

from swarmkit.cli import main
from swarmkit.eta import calibrate as cal_mod
from swarmkit.eta.cost import Cost, job_costs, project, swarmkit_argv
from swarmkit.eta.progress import SPEED_RANGE, read_run, render, stall_after
from swarmkit.eta.record import JobProgress, progress_path, read_record, record_path_for_log
from swarmkit.eta.schedule import Job, cached_dag_jobs, schedule
from swarmkit.workflow_config import load_config

ROOT = Path(__file__).resolve().parents[1]


# ------------------------------------------------------------------------------------------ the weighting
def _job(jobid, rule, deps=(), threads=1, priority=0.0, command="", **wild):
    return Job(
        rule=rule,
        wildcards={k: str(v) for k, v in wild.items()},
        inputs=[],
        outputs=[f"results/out{jobid}"],
        threads=threads,
        jobid=jobid,
        priority=priority,
        deps=set(deps),
        logs=[f"results/logs/job{jobid}.log"],
        command=command,
    )


#: Rates per unit of declared work (swarmkit.cli_steps.COST_UNITS), and the start-ups.
RATES = {
    "A": {
        "robot-step": Cost(1e-3, 1e-3),
        "written instant": Cost(1e-4, 1e-4),
        "evolution robot-step": Cost(1e-4, 1e-4),
        "hybrid robot-step": Cost(2e-4, 2e-4),
        "hybrid sample": Cost(1e-3, 1e-3),
        "hybrid generation": Cost(0.5, 0.5),
        "sample-epoch": Cost(1e-2, 1e-2),
        "curve sample": Cost(1e-3, 1e-3),
    }
}
STARTS = {"light": Cost(1.0, 1.0), "numba": Cost(2.0, 2.0)}
LIGHT = STARTS["light"]
SK = "swarmkit "


def _shard(jobid: int, shard: int, **kw) -> Job:
    # 9 runs of 1-3 robots (mean 2) over 10 s (200 steps, 20 logged instants), a third of them per shard
    cmd = f"simulate A --dataset train --runs 9 --robots 1-3 --duration 10 --shard {shard}/3"
    cmd += f" --out results/A/data/train/shards/{shard} 2> results/A/logs/simulate_train_{shard}.log"
    return _job(jobid, "simulate_shard", command=SK + cmd, case="A", dataset="train", shard=shard, **kw)


EVOLVE = (
    "resume=''; if [ -f x.ckpt ]; then resume=--resume; fi; swarmkit evolve A --variant {variant} --rep 0"
    " --generations 10 --population 4 --reruns 2 --robots 10-12 --duration 10 --model1-max-samples 100"
    " --checkpoint x.ckpt $resume --out-logbook x.csv --out-policy x.yaml --threads 2 --no-progress 2> x.log"
)


def test_the_command_a_job_runs_is_read_from_its_shell_line() -> None:
    argv = swarmkit_argv(EVOLVE.format(variant="standard"))
    assert argv[:3] == ["evolve", "A", "--variant"] and argv[-3:] == ["--threads", "2", "--no-progress"]
    assert "$resume" not in argv and "x.log" not in argv
    line = "swarmkit check-case A > log 2>&1 && cp log out"
    assert swarmkit_argv(line) == ["check-case", "A"]
    assert swarmkit_argv("cp a b") is None


def test_job_cost_is_the_steps_declared_work_times_the_rates() -> None:
    """Each job's cost comes from its step's declaration (the command's own settings), not its rule's name:
    a shard's robot-steps, the combined dataset's instants, Model 1's sample-epochs over the dataset the
    earlier jobs make, an evolution's evaluations with its later generations' growth."""
    shards = [_shard(i, i) for i in range(3)]
    parts = " ".join(f"results/A/data/train/shards/{i}" for i in range(3))
    combine_cmd = SK + "combine --out results/A/data/train " + parts
    combine = _job(3, "combine_dataset", deps=[0, 1, 2], command=combine_cmd, case="A")
    vs1 = SK + "simulate A --dataset vs1 --runs 2 --robots 1-3 --duration 10 --out results/A/data/vs1"
    val = _job(4, "simulate_dataset", command=vs1, case="A")
    model1 = SK + "train-model1 --train results/A/data/train --validate results/A/data/vs1 --names VS1"
    model1 += " --epochs 2 --record-every 3 --threads 1 --out results/A/model1/model1.pt 2> log"
    train = _job(5, "train_model1", deps=[3, 4], command=model1, case="A")
    figure = _job(6, "figure", command=SK + "figure fig4 --case A --out x results/A/model1", case="A")
    evo = _job(7, "evolve", command=EVOLVE.format(variant="model-based"), case="A")
    std = _job(8, "evolve", command=EVOLVE.format(variant="standard"), case="A")
    jobs = [train, figure, evo, std, combine, val, *shards]  # in any order: the declarations follow the deps
    costs, unmeasured = job_costs(jobs, RATES, STARTS, {"A": {"model-based": 1.5}})
    assert costs[0].cpu == pytest.approx(2.0 + 3 * 2 * 200 * 1e-3)  # start-up + 3 runs x 2 robots x 200 steps
    assert costs[3].cpu == pytest.approx(2.0 + 9 * 20 * 1e-4)  # the 9 runs' 20 instants written again
    # 9 runs x 20 instants x 2 epochs; a curve point every 3 runs (3), each over VS1's 2 runs x 20 instants
    assert costs[5].cpu == pytest.approx(1.0 + 9 * 20 * 2 * 1e-2 + 3 * 2 * 20 * 1e-3)
    assert (costs[6], unmeasured) == (LIGHT, {"figure": 1})
    # population 4 x 2 reruns = 8 runs of 11 robots x 200 steps; Model 1's pass capped at 100 samples (8 runs
    # x 20 instants), a rerun's 2 x 20; the 10 later generations grown x1.5 (the hybrid's), the standard's not
    init = 8 * 11 * 200 * 2e-4 + 100 * 1e-3
    later = 10 * ((8 + 2) * 11 * 200 * 2e-4 + (100 + 40) * 1e-3 + 0.5)
    assert costs[7].cpu == pytest.approx(1.0 + init + 1.5 * later)
    assert costs[8].cpu == pytest.approx(1.0 + 11 * 8 * 11 * 200 * 1e-4)
    # a case without rates (not calibrated): a start-up only
    costs, unmeasured = job_costs([std], {}, STARTS)
    assert costs[8] == LIGHT and unmeasured == {"evolve": 1}


def test_a_new_step_is_priced_from_its_own_declaration(monkeypatch: pytest.MonkeyPatch) -> None:
    """A step that eta has never heard of (here one registered at run time, as a plugin's would be) is priced
    by what it declares: no name of it in swarmkit.eta."""
    import types
    from dataclasses import dataclass

    from swarmkit import commands
    from swarmkit.cli_steps import CostCall, StepCommand, Work
    from swarmkit.settings import setting

    @dataclass(frozen=True)
    class Settings:
        walkers: int = setting(1, "walkers")

    def cost(c: CostCall) -> Work:
        return Work({"robot-step": c.settings.walkers * 1000.0}, start="numba")

    module = types.ModuleType("my_plugin_step")
    module.CLI = StepCommand(lambda *a: None, Settings, cost=cost)
    monkeypatch.setitem(sys.modules, "my_plugin_step", module)
    monkeypatch.setitem(commands.COMMANDS, "walk", commands.Command("my_plugin_step:CLI", "walk"))
    job = _job(1, "a_rule_eta_does_not_know", command=SK + "walk --walkers 3 2> log", case="A")
    costs, unmeasured = job_costs([job], RATES, STARTS)
    assert costs[1].cpu == pytest.approx(2.0 + 3000 * 1e-3) and not unmeasured
    # a command that does not parse (an option this version lacks): a start-up only, said so
    job.command = SK + "walk --runners 3"
    assert job_costs([job], RATES, STARTS)[1] == {"a_rule_eta_does_not_know": 1}


def test_projection_schedules_the_weighted_jobs() -> None:
    """Two shards, then two evolutions and a figure that needs neither: on 2 cores the shards run side by
    side, then the evolutions; the job that needs no evolution is done with the shards' successor."""
    jobs = [_shard(1, 0, priority=100), _shard(2, 1, priority=100)]
    jobs += [
        _job(3, "evolve", deps=[1, 2], command=EVOLVE.format(variant="standard"), case="A", priority=2),
        _job(4, "evolve", deps=[1, 2], command=EVOLVE.format(variant="model-based"), case="A", priority=3),
        _job(5, "figure", deps=[1], case="A", stem="fig4", priority=100),
    ]
    costs, unmeasured = job_costs(jobs, RATES, STARTS)
    assert unmeasured == {"figure": 1}
    shard, std, mb = costs[1].cpu, costs[3].cpu, costs[4].cpu
    assert shard == pytest.approx(3.2) and std == pytest.approx(1 + 11 * 8 * 11 * 200 * 1e-4)
    assert mb > std  # the hybrid's reruns, Model 1 passes and optimisers
    p = project(jobs, costs, cores=2)
    # shards side by side; then the figure (1 s) and the model-based evolution start, the standard one when
    # the figure ends
    assert p.finish[5] == pytest.approx(shard + 1.0)
    assert p.makespan == pytest.approx(max(shard + mb, shard + 1 + std))
    assert p.standalone == pytest.approx(shard + 1.0)
    assert p.core_seconds["evolve"] == pytest.approx(std + mb)
    # the CPU clock divides a job's CPU seconds by its threads
    jobs[3].threads = 2
    assert project(jobs, costs, cores=2).core_seconds["evolve"] == pytest.approx(std + mb)


# ------------------------------------------------------------------------------------------ the records
def test_record_is_written_atomically_and_rated(tmp_path: Path) -> None:
    clock = [1000.0]
    path = tmp_path / "logs" / "evolve_standard_0.progress.json"
    rec = JobProgress(
        path, command="evolve", job="evolve A", unit="generation", total=10, clock=lambda: clock[0]
    )
    assert read_record(path)["state"] == "running" and read_record(path)["done"] == 0
    clock[0] = 1010.0
    rec.rebase(2, 10)  # resumed at generation 2: the rate counts from here
    for g in (3, 4):
        clock[0] += 5.0
        rec.update(g)
    data = read_record(path)
    assert data["done"] == 4 and data["done_at_start"] == 2
    assert rec.seconds_per_unit == pytest.approx(5.0)
    assert data["expected_end"] == pytest.approx(1020.0 + 6 * 5.0)
    assert not list(path.parent.glob(".*.tmp"))  # atomic: no temporary file left behind
    rec.finish(ok=False)
    assert read_record(path)["state"] == "failed"
    with JobProgress(path, command="x", job="x", unit="run", total=3, clock=lambda: clock[0]) as r:
        r.update(3)
    assert read_record(path)["state"] == "done"


def test_record_updates_are_throttled(tmp_path: Path) -> None:
    clock = [0.0]
    path = tmp_path / "r.progress.json"
    rec = JobProgress(
        path, command="c", job="j", unit="run", total=100, min_interval=10, clock=lambda: clock[0]
    )
    clock[0] = 1.0
    rec.update(1)
    assert read_record(path)["done"] == 0  # too soon after the last write
    clock[0] = 11.0
    rec.update(2)
    assert read_record(path)["done"] == 2
    rec.update(100)  # the last unit is always written
    assert read_record(path)["done"] == 100


def test_record_without_a_place_writes_nothing(tmp_path: Path) -> None:
    rec = JobProgress(None, command="c", job="j", unit="run", total=2)
    rec.update(1)
    rec.finish()
    assert not list(tmp_path.iterdir())
    assert read_record(tmp_path / "missing.progress.json") is None
    (tmp_path / "bad.progress.json").write_text("{not json")
    assert read_record(tmp_path / "bad.progress.json") is None


def test_record_path_from_env_and_from_stderr(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    assert record_path_for_log("results/A/logs/evolve_standard_0.log") == Path(
        "results/A/logs/evolve_standard_0.progress.json"
    )
    monkeypatch.setenv("SWARMKIT_PROGRESS_FILE", str(tmp_path / "x.json"))
    assert progress_path() == tmp_path / "x.json"
    monkeypatch.setenv("SWARMKIT_PROGRESS_FILE", "off")
    assert progress_path() is None
    monkeypatch.delenv("SWARMKIT_PROGRESS_FILE")
    if not Path("/proc/self/fd").is_dir():
        pytest.skip("no /proc: the record's place comes from $SWARMKIT_PROGRESS_FILE only")
    log = tmp_path / "job.log"
    code = "from swarmkit.eta.record import progress_path; print(progress_path())"
    env = {k: v for k, v in os.environ.items() if k != "SWARMKIT_PROGRESS_FILE"}
    with log.open("w") as err:  # what a rule's `2> {log}` does
        out = subprocess.run(
            [sys.executable, "-c", code],
            stderr=err,
            capture_output=False,
            text=True,
            env=env,
            stdout=subprocess.PIPE,
            check=True,
            timeout=scaled(120),
        ).stdout
    assert out.strip() == str(tmp_path / "job.progress.json")
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True, timeout=scaled(120)
    ).stdout
    assert out.strip() == "None"  # stderr a pipe: no record


# ------------------------------------------------------------------------------------------ the reader
def _write_record(path: Path, **fields) -> None:
    now = time.time()
    rec = {
        "format": "swarmkit.progress",
        "version": 1,
        "command": "evolve",
        "job": fields.pop("job", "a job"),
        "unit": "generation",
        "done": 0,
        "total": 10,
        "done_at_start": 0,
        "started": now - 100,
        "since": now - 100,
        "updated": now,
        "expected_end": None,
        "state": "running",
        "pid": os.getpid(),
        "host": socket.gethostname(),
    }
    rec.update(fields)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(rec))


@pytest.fixture
def live_pid():
    """A running process whose command line names swarmkit, as a job's does (a reused pid would not)."""
    proc = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(300)", "swarmkit-job"])
    yield proc.pid
    proc.kill()
    proc.wait()


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def _synthetic_run(tmp_path: Path, live_pid: int):
    """Six jobs of 100 projected seconds: one done, one running (half), one killed, one stalled on another
    host, one failed, one pending after the running one."""
    jobs = [_job(i, "evolve", case="A", variant="standard", rep=i) for i in range(1, 6)]
    jobs.append(_job(6, "figure", deps=[2], case="A", stem="fig11"))
    res = tmp_path / "results"
    (res / "logs").mkdir(parents=True)
    (res / "out1").write_text("done")
    now = time.time()
    logs = {j.jobid: res / "logs" / f"job{j.jobid}.log" for j in jobs}
    for i in (2, 3, 4, 5):
        logs[i].write_text("")
    _write_record(
        record_path_for_log(logs[2]), done=5, started=now - 50, since=now - 50, updated=now, pid=live_pid
    )
    _write_record(record_path_for_log(logs[3]), done=3, pid=_dead_pid())
    _write_record(
        record_path_for_log(logs[4]),
        done=7,
        host="elsewhere",
        started=now - 9000,
        since=now - 9000,
        updated=now - 7200,
    )
    _write_record(record_path_for_log(logs[5]), done=1, state="failed", updated=now - 10)
    return res, jobs, {j.jobid: 100.0 for j in jobs}, now


def test_reader_weights_jobs_and_finds_stalled_and_killed_ones(tmp_path: Path, live_pid: int) -> None:
    res, jobs, costs, now = _synthetic_run(tmp_path, live_pid)
    p = read_run(res, jobs, costs, cores=2, now=now)
    state = {s.job.jobid: s.state for s in p.jobs}
    assert state == {1: "done", 2: "running", 3: "stopped", 4: "stalled", 5: "failed", 6: "pending"}
    # weighted by cost: 1 + 0.5 + 0.3 + 0.7 + 0.1 + 0 of 6 equal jobs
    assert p.fraction == pytest.approx((1 + 0.5 + 0.3 + 0.7 + 0.1) / 6)
    assert p.active and not p.complete
    # the speed: the run has gone on since the stalled job's record started (2 h 30 min ago), for 280
    # projected seconds of work: as slow as the reader counts
    speed = SPEED_RANGE[1]
    assert p.speed == speed
    # the running job: 5 more generations at its own 10 s each; the rest at `speed` x their projected cost
    # (the stopped, stalled and failed evolutions resume: 0.7, 0.3, 0.9 of 100 s left; the figure, 100 s,
    # after the running job): on 2 cores the failed one beside the running one, then the figure, then the
    # stopped one when the failed one ends, the stalled one after the figure
    running = next(s for s in p.jobs if s.job.jobid == 2)
    assert running.remaining == pytest.approx(50.0)
    assert p.eta == pytest.approx((90 + 70) * speed)
    text = "\n".join(render(p, target="reproduce-paper", results=str(res)))
    assert "stopped: its process" in text and "stalled: no update for 120 min" in text
    assert "failed" in text and "ETA" in text


def test_a_run_with_no_job_running_is_stopped_unless_snakemake_holds_its_lock(tmp_path: Path) -> None:
    """Under SLURM a run's jobs can all wait in the queue: no record or log is fresh, yet the run goes on.
    Snakemake's lock in the workflow folder tells that from a run that has stopped."""
    res = tmp_path / "results"
    jobs = [_job(1, "evolve", case="A", variant="standard", rep=0), _job(2, "evolve", deps=[1], case="A")]
    (res / "out1").parent.mkdir(parents=True)
    (res / "out1").write_text("done")
    p = read_run(res, jobs, {1: 100.0, 2: 100.0}, cores=2)
    assert not p.active and not p.locked
    assert "the run has stopped" in "\n".join(render(p, target="reproduce-paper", results=str(res)))
    locks = tmp_path / ".snakemake" / "locks"
    locks.mkdir(parents=True)
    (locks / "0.output.lock").write_text(str(res / "out2"))
    p = read_run(res, jobs, {1: 100.0, 2: 100.0}, cores=2)
    text = "\n".join(render(p, target="reproduce-paper", results=str(res)))
    assert p.locked and "the run has stopped" not in text
    assert "holds the workflow's lock" in text and "cluster's queue" in text


def test_a_target_rule_without_output_is_done_once_its_jobs_are(tmp_path: Path) -> None:
    """A finished `case_A` run: its target rule has no output, and read from the files alone it is done
    once the jobs it waits for are (it had said '96.8 % ... 40 of 41 done ... the run has stopped')."""
    res = tmp_path / "results"
    jobs = [_job(1, "evolve", case="A", variant="standard", rep=0), _job(2, "figure", deps=[1], case="A")]
    target = _job(3, "case_A", deps=[1, 2])
    target.outputs, target.logs = [], []
    (res / "logs").mkdir(parents=True)
    (res / "out1").write_text("done")
    p = read_run(res, [*jobs, target], {1: 100.0, 2: 1.0, 3: 1.0}, cores=2)
    assert {s.job.jobid: s.state for s in p.jobs} == {1: "done", 2: "pending", 3: "pending"}
    (res / "out2").write_text("done")
    p = read_run(res, [*jobs, target], {1: 100.0, 2: 1.0, 3: 1.0}, cores=2)
    assert p.complete and p.fraction == 1.0
    text = "\n".join(render(p, target="case_A", results=str(res)))
    assert "complete: every job of case_A is done" in text and "stopped" not in text


def test_snakemakes_verdict_decides_what_is_done_and_what_is_outdated(tmp_path: Path) -> None:
    """Given what snakemake's dry run would run (``todo``), a job it would not run is done, outputs or
    not; one whose outputs are there but made with other parameters is outdated: work still to do."""
    from swarmkit.eta.progress import job_key

    res = tmp_path / "results"
    jobs = [_job(i, "simulate_dataset", case="A", dataset=f"vs{i}") for i in (1, 2, 3)]
    (res / "logs").mkdir(parents=True)
    (res / "out1").write_text("done")
    (res / "out2").write_text("made with --runs 4")
    todo = {
        job_key(jobs[1]): "Params have changed since last execution: before: '--runs 4', now: '--runs 5'",
        job_key(jobs[2]): "Missing output files: results/out3",
    }
    p = read_run(res, jobs, {1: 10.0, 2: 10.0, 3: 10.0}, cores=2, todo=todo)
    assert [s.state for s in p.jobs] == ["done", "outdated", "pending"]
    assert p.fraction == pytest.approx(1 / 3) and not p.complete and p.checked
    text = "\n".join(render(p, target="case_A", results=str(res)))
    assert "1 job(s) have outputs made with other parameters" in text and "Params have changed" in text
    p = read_run(
        res, jobs, {1: 10.0, 2: 10.0, 3: 10.0}, cores=2, todo={}
    )  # nothing to do: done, files or not
    assert p.complete
    assert "snakemake's dry run has nothing to do" in "\n".join(render(p, target="x", results=str(res)))


def test_progress_reads_the_run_it_follows(tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch) -> None:
    """A real run (one dataset job of the tiny config, in a folder of its own): the workflow records its
    target, -j and config at its start (results/logs/run.json), and `swarmkit progress` without flags
    reads that run, says it is complete, and finds outputs made with other parameters when given another
    config."""
    monkeypatch.setenv("SWARMKIT_CACHE_DIR", str(tmp_path / "cache"))
    target = "results/A/data/vs1/runs.parquet"
    cmd = [str(Path(sys.executable).parent / "snakemake"), "-s", str(ROOT / "Snakefile"), "-d", str(tmp_path)]
    cmd += ["-j1", target, "--configfile", str(ROOT / "config" / "test.yaml")]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=scaled(600))
    assert proc.returncode == 0, proc.stderr[-3000:]
    record = json.loads((tmp_path / "results" / "logs" / "run.json").read_text())
    assert record["targets"] == [target] and record["cores"] == 1
    assert record["config"]["datasets"]["vs1"]["runs"] == 4 and "evolution" in record["config"]
    results = str(tmp_path / "results")
    assert main(["progress", results, "--workflow", str(ROOT)]) == 0
    out = capsys.readouterr().out
    assert "the run's own, as" in out and "config/test.yaml" in out
    assert f"complete: every job of {target} is done" in out and "1 of 1 done" in out
    other = tmp_path / "other.yaml"
    other.write_text((ROOT / "config" / "test.yaml").read_text().replace("vs1: {runs: 4", "vs1: {runs: 5"))
    assert main(["progress", results, "--workflow", str(ROOT), "--configfile", str(other)]) == 0
    out = capsys.readouterr().out
    assert "complete" not in out and "0 of 1 done" in out
    assert "outdated: snakemake reruns it: Params have changed\n" in out
    assert "the run recorded its own target and config in logs/run.json" in out


def test_progress_of_a_users_own_case_needs_no_flags(
    tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A run of case D, from a case module the config names relative to the run's folder: read without
    --configfile or --target, from another folder, it is complete."""
    import shutil

    import yaml
    from test_workflow import D_CONFIG

    monkeypatch.setenv("SWARMKIT_CACHE_DIR", str(tmp_path / "cache"))
    run = tmp_path / "run"
    (run / "cases").mkdir(parents=True)
    shutil.copy(ROOT / "tests" / "cases" / "case_d.py", run / "cases" / "case_d.py")
    config = dict(D_CONFIG)
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())
    if "check_case" in schema["properties"]:  # its check at the case's own scale takes up to its budget
        config["check_case"] = {"quick": True}
    (run / "d.yaml").write_text(yaml.safe_dump(config))
    cmd = [str(Path(sys.executable).parent / "snakemake"), "-s", str(ROOT / "Snakefile"), "-d", str(run)]
    cmd += ["-j1", "results/D/data/vs1/runs.parquet", "--configfile", str(run / "d.yaml")]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=scaled(600))
    assert proc.returncode == 0, proc.stderr[-3000:]
    monkeypatch.chdir(tmp_path)
    assert main(["progress", str(run / "results"), "--workflow", str(ROOT)]) == 0
    out = capsys.readouterr().out
    assert "complete: every job of results/D/data/vs1/runs.parquet is done" in out and "2 of 2 done" in out


def test_reader_weights_by_cost_not_by_jobs(tmp_path: Path, live_pid: int) -> None:
    res, jobs, costs, now = _synthetic_run(tmp_path, live_pid)
    costs = {**costs, 1: 1000.0}  # the one done job is the dear one
    p = read_run(res, jobs, costs, cores=2, now=now)
    assert p.fraction == pytest.approx((1000 + 50 + 30 + 70 + 10) / 1500)


def test_reader_speed_from_the_jobs_rates(tmp_path: Path, live_pid: int) -> None:
    """Jobs taking twice their projected time per unit: the pending work is priced twice as dear."""
    res = tmp_path / "results"
    jobs = [_job(1, "evolve", case="A", variant="standard", rep=0), _job(2, "evolve", deps=[1], case="A")]
    now = time.time()
    log = res / "logs" / "job1.log"
    log.parent.mkdir(parents=True)
    log.write_text("")
    # 5 of 10 units in 200 s; projected 200 s for all 10
    _write_record(
        record_path_for_log(log), done=5, started=now - 200, since=now - 200, updated=now, pid=live_pid
    )
    os.utime(log, (now, now))  # written as the record was (a loaded machine may take a while here)
    p = read_run(res, jobs, {1: 200.0, 2: 200.0}, cores=2, now=now)
    assert p.speed == pytest.approx(2.0)
    assert p.eta == pytest.approx(200.0 + 400.0)


def test_active_time_leaves_out_pauses() -> None:
    from swarmkit.eta.progress import active_time

    # a job at work 0-100 s, files written at 150 and 400 s, then nothing until a restart at 2000 s
    spans = [(0.0, 100.0), (150.0, 150.0), (400.0, 400.0), (2000.0, 2000.0), (2000.0, 2050.0)]
    assert active_time(spans, pause=600) == pytest.approx(400 + 50)
    assert active_time([]) == 0.0


def test_stall_threshold() -> None:
    assert stall_after(None, None) == 600.0
    assert stall_after(None, 300.0) == 1500.0  # five times the job's time per unit
    rec = {"done": 2, "done_at_start": 0, "started": 0.0, "since": 0.0, "updated": 400.0}
    assert stall_after(rec, 1.0) == 1000.0  # its own rate wins over the projection


def test_reader_refuses_what_is_not_a_results_folder(tmp_path: Path) -> None:
    jobs = [_job(1, "evolve", case="A")]
    from swarmkit.errors import SwarmkitError

    with pytest.raises(SwarmkitError, match="does not exist"):
        read_run(tmp_path / "nope", jobs, {1: 1.0}, cores=2)
    (tmp_path / "file").write_text("x")
    with pytest.raises(SwarmkitError, match="is not a folder"):
        read_run(tmp_path / "file", jobs, {1: 1.0}, cores=2)
    (tmp_path / "empty").mkdir()
    with pytest.raises(SwarmkitError, match="holds no output or log"):
        read_run(tmp_path / "empty", jobs, {1: 1.0}, cores=2)


def test_schedule_starts_running_jobs_first() -> None:
    a = _job(1, "x", priority=1e12)
    b = _job(2, "y", priority=5)
    a.seconds, b.seconds = 10.0, 3.0
    finish: dict[int, float] = {}
    assert schedule([a, b], cores=1, finish=finish) == 13.0 and finish[1] == 10.0


# ------------------------------------------------------------------------------------------ the tiny run
@pytest.fixture(scope="module")
def tiny_jobs(tmp_path_factory: pytest.TempPathFactory) -> list[Job]:
    """The tiny config's DAG (snakemake's dry run, a few seconds)."""
    cache = tmp_path_factory.mktemp("cache")
    return cached_dag_jobs(str(ROOT / "config" / "test.yaml"), 2, workdir=ROOT, cache=cache)


def test_reader_on_the_tiny_configs_run_with_a_killed_evolution(
    tiny_jobs: list[Job], tmp_path: Path, live_pid: int
) -> None:
    """A results tree laid out as the tiny run's: every job that needs no evolution done, one evolution
    killed halfway (its process gone), one running, the rest pending."""
    res = tmp_path / "run" / "results"
    from swarmkit.eta.progress import run_path
    from swarmkit.eta.schedule import without_evolution

    early = {j.jobid for j in without_evolution(tiny_jobs)}
    for j in tiny_jobs:
        if j.jobid in early:
            for o in j.outputs:
                p = run_path(res, o)
                p.parent.mkdir(parents=True, exist_ok=True)
                if j.rule == "simulate_shard":  # a directory output
                    p.mkdir(exist_ok=True)
                    (p / "runs.parquet").write_text("")
                else:
                    p.write_text("")
    evolutions = [j for j in tiny_jobs if j.rule == "evolve"]
    assert len(evolutions) == 8 and all(j.logs for j in evolutions)
    killed, running = evolutions[0], evolutions[1]
    now = time.time()
    for j, fields in ((killed, {"done": 1, "pid": _dead_pid()}), (running, {"done": 1, "pid": live_pid})):
        log = run_path(res, j.logs[0])
        log.parent.mkdir(parents=True, exist_ok=True)
        log.write_text("")
        _write_record(
            record_path_for_log(log), total=2, started=now - 20, since=now - 20, updated=now, **fields
        )
    costs = {j.jobid: 10.0 if j.rule == "evolve" else 1.0 for j in tiny_jobs}
    p = read_run(res, tiny_jobs, costs, cores=2, now=now)
    states = {s.job.jobid: s.state for s in p.jobs}
    assert states[killed.jobid] == "stopped" and states[running.jobid] == "running"
    assert sum(s == "done" for s in states.values()) == len(early)
    total = sum(costs.values())
    assert p.fraction == pytest.approx((len(early) + 2 * 10 * 0.5) / total)
    assert p.eta > 0
    text = "\n".join(render(p, target="reproduce-paper", results=str(res)))
    assert "gone from this host" in text


# ------------------------------------------------------------------------------------------ calibration
def _fake_measure(calls: list):
    def measure(cases, *, log=None):
        calls.append(list(cases))
        return {"key": None, "when": "now", "seconds": 1.0, "cases": {c: {"probe": 1} for c in cases}}

    return measure


def test_calibration_cache_hit_and_miss_by_key(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list = []
    measure = _fake_measure(calls)
    cal, cached = cal_mod.load_or_calibrate(["A", "B1"], cache=tmp_path, measure=measure)
    assert not cached and calls == [["A", "B1"]]
    assert cal["key"] == cal_mod.machine_key()
    cal, cached = cal_mod.load_or_calibrate(["A"], cache=tmp_path, measure=measure)
    assert cached and len(calls) == 1  # a rerun does not repeat it
    cal, cached = cal_mod.load_or_calibrate(["A", "C"], cache=tmp_path, measure=measure)
    assert (
        not cached and calls[-1] == ["C"] and set(cal["cases"]) == {"A", "B1", "C"}
    )  # the missing case only
    for name, value in (("cpu_model", "Another CPU"), ("core_count", 64), ("source_digest", "changed")):
        with monkeypatch.context() as m:
            m.setattr(cal_mod, name, lambda value=value: value)
            _, cached = cal_mod.load_or_calibrate(["A"], cache=tmp_path, measure=measure)
            assert not cached, name  # another machine, or other code: calibrated again
    _, cached = cal_mod.load_or_calibrate(["A"], cache=tmp_path, measure=measure, refresh=True)
    assert not cached


def test_a_busy_machines_calibration_is_measured_again_once_it_is_idle(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A case calibrated at load 2.6 on 2 cores is measured again when the machine's load is 0.2 (and only
    that case); while the machine is still busy the cached one is kept. The load now is the one thing
    faked: no test can choose the machine's load."""
    calls: list = []

    def measure(cases, *, log=None):
        calls.append(list(cases))
        load = 2.6 if len(calls) == 1 else 0.2
        return {"when": f"call {len(calls)}", "seconds": 1.0, "warmup_seconds": 9.0 * len(calls),
                "cases": {c: {"probe": 1, "load": load} for c in cases}}  # fmt: skip

    monkeypatch.setattr(cal_mod, "core_count", lambda: 2)
    monkeypatch.setattr(cal_mod, "load_now", lambda: 3.0)
    cal_mod.load_or_calibrate(["A"], cache=tmp_path, measure=measure)
    cal, cached = cal_mod.load_or_calibrate(["A"], cache=tmp_path, measure=measure)
    assert cached and calls == [["A"]]  # busy then, busy now: kept
    cal, _ = cal_mod.load_or_calibrate(["A", "B1"], cache=tmp_path, measure=measure)
    assert calls[-1] == ["B1"] and cal["warmup_seconds"] == 18.0  # the merged file says this measurement's
    monkeypatch.setattr(cal_mod, "load_now", lambda: 0.2)
    said: list[str] = []
    cal, cached = cal_mod.load_or_calibrate(["A", "B1"], cache=tmp_path, measure=measure, log=said.append)
    assert not cached and calls[-1] == ["A"] and cal["cases"]["A"]["load"] == 0.2
    assert said == ["A measured at load 2.6 on 2 cores; the machine is idle now (load 0.2): measuring again"]
    assert cal_mod.load_or_calibrate(["A", "B1"], cache=tmp_path, measure=measure)[1]  # now idle's: kept


def test_estimate_lists_the_configured_cases_and_says_how_far_off_a_busy_calibration_may_be(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """The calibration cache is shared by every checkout: one that also holds another checkout's case
    (here "Zed") lists only the configured ones. Calibrated at load 2.6 and still busy: the estimate says
    how far off that has been."""
    from swarmkit.eta.reference import REFERENCE

    monkeypatch.setenv("SWARMKIT_CACHE_DIR", str(tmp_path))
    key = cal_mod.machine_key()
    monkeypatch.setattr(cal_mod, "load_now", lambda: 1.5 * key["cores"])  # busy now, on any machine
    cases = {c: {**p, "load": 0.6 * key["cores"] + 1.4} for c, p in REFERENCE["cases"].items()}
    cases["Zed"] = cases["A"]
    cal_mod.save_calibration({**REFERENCE, "key": key, "cases": cases})
    assert main(["estimate", "case_A", "-j", "2", "--configfile", str(ROOT / "config" / "test.yaml")]) == 0
    out = capsys.readouterr().out
    engine = next(line for line in out.splitlines() if line.startswith("engine under evolution"))
    assert "A " in engine and "C " in engine and "Zed" not in engine
    assert (
        "calibration: cached" in out
        and f"calibrated on a busy machine (load {1.5 * key['cores']:.1f} now)" in out
    )
    assert f"off by x{cal_mod.BUSY_ERROR:.2f}" in out


def test_the_lanes_engine_calibrates_on_its_own(monkeypatch: pytest.MonkeyPatch) -> None:
    """Unit costs are the engine's: the lanes engine's calibration has its own key (and file); the scalar
    engine's key is as it was before the choice, so its cached calibrations stay valid."""
    from swarmkit.sim import lanes

    monkeypatch.delenv("SWARMKIT_ENGINE", raising=False)
    scalar = cal_mod.machine_key()
    assert "engine" not in scalar
    monkeypatch.setenv("SWARMKIT_ENGINE", "lanes")
    if not lanes.numba_tested():
        assert cal_mod.machine_key() == scalar  # it falls back: the scalar engine's costs
        return
    key = cal_mod.machine_key()
    assert key == {**scalar, "engine": "lanes"}
    assert cal_mod.cache_file(key) != cal_mod.cache_file(scalar)


def test_cache_dir_is_overridable(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    from swarmkit.eta.cache import cache_dir

    monkeypatch.setenv("SWARMKIT_CACHE_DIR", str(tmp_path / "c"))
    assert cache_dir() == tmp_path / "c"
    monkeypatch.delenv("SWARMKIT_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir() == tmp_path / "xdg" / "swarmkit"


def test_the_tiny_dag_is_priced_by_its_steps_declarations(tiny_jobs: list[Job]) -> None:
    """Every job of the tiny DAG that runs a step declaring its cost is priced from the reference
    calibration's rates (its shell command parsed by the step's parser); an evolution's cost follows its own
    command's population, and two jobs side by side cost SIDE_BY_SIDE more."""
    from dataclasses import replace

    from swarmkit.commands import COMMANDS, load
    from swarmkit.eta.reference import REFERENCE

    starts, rates = cal_mod.rates_for(REFERENCE, cores=1)
    costs, unmeasured = job_costs(tiny_jobs, rates, starts)
    declared = [
        j
        for j in tiny_jobs
        if (argv := swarmkit_argv(j.command)) and getattr(load(COMMANDS[argv[0]].target), "cost", None)
    ]
    assert {swarmkit_argv(j.command)[0] for j in declared} == {
        "simulate", "combine", "benchmark", "evolve", "train-model1", "train-model1-members",
        "check-blind-spots",
    }  # fmt: skip
    assert all(j.measured for j in declared), [j.rule for j in declared if not j.measured]
    assert sum(unmeasured.values()) == len(tiny_jobs) - len(declared)
    evo = next(j for j in declared if j.rule == "evolve" and "--variant standard" in j.command)
    assert "--population 6 " in evo.command
    bigger = replace(evo, command=evo.command.replace("--population 6 ", "--population 60 "))
    big = job_costs([bigger], rates, starts)[0][evo.jobid]
    assert big.cpu - starts["light"].cpu == pytest.approx(10 * (costs[evo.jobid].cpu - starts["light"].cpu))
    side_starts, side = cal_mod.rates_for(REFERENCE, cores=2)
    assert side["A"]["evolution robot-step"].cpu == pytest.approx(
        rates["A"]["evolution robot-step"].cpu * cal_mod.SIDE_BY_SIDE
    )
    paper = load_config([ROOT / "config" / "config.yaml"])
    tiny = load_config([ROOT / "config" / "test.yaml"])
    growth = cal_mod.growth_for(paper, ["A", "B1"])
    assert growth["B1"]["model-based"] == cal_mod.GENERATION_GROWTH["B1"]["model-based"]
    assert cal_mod.growth_for(tiny, ["B1"])["B1"]["model-based"] < 1.01  # 2 generations: no learning yet


# ------------------------------------------------------------------------------------------ the CLI
def test_progress_cli_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["progress", str(tmp_path / "nope"), "--configfile", str(ROOT / "config" / "test.yaml")]) == 2
    assert "does not exist" in capsys.readouterr().err
    (tmp_path / "f").write_text("")
    assert main(["progress", str(tmp_path / "f")]) == 2
    assert "is not a folder" in capsys.readouterr().err
    assert main(["progress", str(tmp_path), "-j", "0"]) == 2
    assert "-j 0" in capsys.readouterr().err
    assert main(["progress", str(tmp_path), "--workflow", str(tmp_path)]) == 2
    assert "has no Snakefile" in capsys.readouterr().err
    assert main(["progress", str(tmp_path), "--configfile", str(tmp_path / "no.yaml")]) == 2
    assert "config file" in capsys.readouterr().err


def test_estimate_cli_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["estimate", "-j", "0"]) == 2
    assert "-j 0" in capsys.readouterr().err
    assert main(["estimate", "--workflow", str(tmp_path)]) == 2
    assert "has no Snakefile" in capsys.readouterr().err


# ------------------------------------------------------------------------------------------ a real job
def test_evolve_writes_its_record_and_the_same_outputs(tmp_path: Path, monkeypatch, capsys) -> None:
    """``swarmkit evolve`` with a progress record (and its log lines) writes the very outputs it writes
    without one: the logbook but for its wall_s, the policy, the checkpoint's arrays."""
    import zipfile

    import pandas as pd

    def run(folder: Path, record: Path | None) -> None:
        monkeypatch.setenv("SWARMKIT_PROGRESS_FILE", str(record) if record else "off")
        args = [
            "evolve", "A", "--variant", "model-based", "--generations", "2", "--population", "4",
            "--reruns", "2", "--robots", "10-12", "--duration", "10", "--seed", "5",
            "--pr-generations", "5", "--checkpoint", str(folder / "ev.ckpt"), "--out-logbook",
            str(folder / "lb.csv"), "--out-policy", str(folder / "best.yaml"), "--no-progress",
            "--threads", "1",
        ]  # fmt: skip
        assert main(args) == 0

    a, b = tmp_path / "a", tmp_path / "b"
    record = a / "logs" / "evolve.progress.json"
    run(a, record)
    err = capsys.readouterr().err
    assert "initial population evaluated, generation 0/2" in err and "generation 2/2" in err
    run(b, None)
    data = read_record(record)
    assert data["state"] == "done" and (data["done"], data["total"]) == (2, 2)
    assert data["unit"] == "generation" and data["job"] == "evolve A model-based rep 0"
    assert not (b / "logs").exists()
    cols = [c for c in pd.read_csv(a / "lb.csv").columns if c != "wall_s"]
    pd.testing.assert_frame_equal(pd.read_csv(a / "lb.csv")[cols], pd.read_csv(b / "lb.csv")[cols])
    assert (a / "best.yaml").read_bytes() == (b / "best.yaml").read_bytes()
    with zipfile.ZipFile(a / "ev.ckpt") as za, zipfile.ZipFile(b / "ev.ckpt") as zb:
        names = [n for n in za.namelist() if n != "state.json"]
        assert names == [n for n in zb.namelist() if n != "state.json"]
        assert all(za.read(n) == zb.read(n) for n in names)


def test_a_given_config_file_is_layered_on_the_workflows_as_snakemake_does():
    """``--configfile`` overrides config/config.yaml rather than replacing it: the dispersion example's file
    names no vs4, yet the run makes VS4 (the default's), so the estimate must price it (it raised KeyError
    'vs4' when it read the given file alone)."""
    from swarmkit.eta.estimate import config_files

    given = "examples/dispersion/config.yaml"
    files = config_files([given], ROOT)
    assert files == [(ROOT / "config" / "config.yaml").resolve(), (ROOT / given).resolve()]
    assert config_files(None, ROOT) == files[:1]
    config = load_config(files)
    assert config["datasets"]["vs4"]["engine"] == "pymunk" and config["datasets"]["train"]["runs"] == 120
