"""The Snakemake workflow: lint, DAG, config validation, and the whole DAG end to end on the tiny config.

The end-to-end test runs ``snakemake -j2 reproduce-paper --configfile config/test.yaml`` in a scratch folder
(a few minutes on 2 cores) and checks that every expected figure and report exists and is non-empty.
"""

from __future__ import annotations

import os
import re
import shutil
import sys
from pathlib import Path

import pytest
import yaml
from conftest import Watched, run_watched

from swarmkit.plots.registry import FIGURES as REGISTRY

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = shutil.which("snakemake", path=str(Path(sys.executable).parent)) or shutil.which("snakemake")
pytestmark = pytest.mark.skipif(SNAKEMAKE is None, reason="snakemake is not installed")

CASES = ("A", "B1", "B2", "C")
#: Registry figures not drawn for every case (Fig. 12: only the cases of `online.cases`, checked below).
NOT_DRAWN = {"online"}
#: The figure stems every case gets, from the plot registry (the only list of figures).
FIGURES = tuple(spec.stem for spec in REGISTRY.values() if spec.name not in NOT_DRAWN)
#: ``swarmkit inspect``'s pictures (PNG and PDF each), in results/<case>/inspect/.
INSPECT = ("policy_heatmap", "transition_graph", "counterexamples")


def snakemake(*args: str, workdir: Path, budget_s: float = 600) -> Watched:
    """Snakemake on the repository's workflow; stopped only if it hangs (conftest.run_watched)."""
    env_path = f"{Path(sys.executable).parent}:{os.environ.get('PATH', '')}"
    return run_watched(
        [SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "--directory", str(workdir), *args],
        budget_s=budget_s,
        what=f"snakemake {' '.join(args[:2])}",
        env={**os.environ, "PATH": env_path},
    )


def test_lint_is_clean() -> None:
    res = snakemake("--lint", workdir=ROOT, budget_s=600)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "Lints for" not in res.stdout + res.stderr


def test_dry_run_builds_the_whole_dag(tmp_path: Path) -> None:
    res = snakemake(
        "-n", "reproduce-paper", "--configfile", str(ROOT / "config/config.yaml"), workdir=tmp_path
    )
    assert res.returncode == 0, res.stderr
    out = res.stdout + res.stderr
    for rule in ("simulate_shard", "train_model1", "optimize_policy", "verify_policy", "evolve", "summary"):
        assert rule in out
    assert "inspect_policy" in out
    for rule in ("model1_curve_pymunk", "benchmark_pymunk", "sim2sim_case"):
        assert rule in out  # VS4 and the sim-to-sim products


def test_workflow_figure_list_is_the_registrys(tmp_path: Path) -> None:
    """The figure jobs of a dry run are exactly the registry's figures of each case (PDFs declared)."""
    from swarmkit.plots.registry import expected_for

    res = snakemake(
        "-n", "-p", "reproduce-paper", "--configfile", str(ROOT / "config/test.yaml"), workdir=tmp_path
    )
    assert res.returncode == 0, res.stderr
    out = res.stdout + res.stderr
    online = yaml.safe_load((ROOT / "config/test.yaml").read_text())["online"]["cases"]
    for case in CASES:
        want = {spec.stem for spec in expected_for(case) if spec.name != "online" or case in online}
        got = set(re.findall(rf"results/{case}/figures/(fig\d+_[a-z_]+?)\.pdf", out))
        assert got == want, (case, got ^ want)


@pytest.mark.parametrize("config_file", ["config/config.yaml", "config/test.yaml"])
def test_every_rule_command_parses_with_the_cli(tmp_path: Path, config_file: str) -> None:
    """Each job's `swarmkit` command (a dry run's shell lines) is accepted by the CLI's own parser: the flags
    workflow/rules/args.smk builds from the Settings are the commands' options."""
    import shlex

    from swarmkit.cli import build_parser

    res = snakemake("-n", "-p", "reproduce-paper", "--configfile", str(ROOT / config_file), workdir=tmp_path)
    assert res.returncode == 0, res.stderr
    commands = [line[line.index("swarmkit ") :] for line in res.stdout.splitlines() if "swarmkit " in line]
    commands = [c for c in commands if not c.startswith("swarmkit config")]
    assert len(commands) > 100
    seen = set()
    for command in commands:
        words = shlex.split(command)
        for redirect in ("2>", ">"):
            if redirect in words:
                words = words[: words.index(redirect)]
        argv = [w for w in words[1:] if w != "$resume"]
        build_parser([argv[0]]).parse_args(argv)  # exits (SystemExit) on an unknown flag or a bad value
        seen.add(argv[0])
    assert {"simulate", "train-model1", "optimize", "evolve", "online", "benchmark", "inspect"} <= seen


def test_mistyped_case_parameter_fails_at_start_up(tmp_path: Path) -> None:
    """The workflow runs the config checks at start-up: a controller-parameter name the case module does not
    know fails before any job runs, naming it (the checks themselves: tests/test_workflow_config.py)."""
    config = yaml.safe_load((ROOT / "config/test.yaml").read_text())
    config["case_overrides"]["B1"]["params"] = {"decison_period": 41}
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(config))
    res = snakemake("-j1", "reproduce-paper", "--configfile", str(bad), workdir=tmp_path, budget_s=600)
    assert res.returncode != 0
    err = res.stdout + res.stderr
    assert "case_overrides.B1.params" in err and "decison_period" in err
    assert not (tmp_path / "results").exists()


@pytest.mark.parametrize(
    ("bad", "line"),
    [
        (
            "evolutoin: {population: 8}\n",
            "bad.yaml: config key 'evolutoin': unknown key (did you mean 'evolution'?); expected one of ",
        ),
        (
            "datasets: {train: {arena: square30}}\n",
            "bad.yaml: config key 'datasets.train.arena': unknown arena 'square30'"
            " (did you mean 'square20'?)",
        ),
    ],
)
def test_a_config_problem_is_one_line_before_the_dag(tmp_path: Path, bad: str, line: str) -> None:
    """A typo in a key, or an arena nothing defines, is refused at start-up in one line and a count, before
    the DAG (a dry run), layered on config/config.yaml as a run would be (snakemake's validate printed
    1,289 lines for the key; the arena passed the dry run and failed in its job)."""
    (tmp_path / "config").mkdir()
    shutil.copy(ROOT / "config/config.yaml", tmp_path / "config/config.yaml")
    (tmp_path / "bad.yaml").write_text(bad, encoding="utf-8")
    res = snakemake(
        "-n", "case_A", "--configfile", str(tmp_path / "bad.yaml"), workdir=tmp_path, budget_s=300
    )
    assert res.returncode == 1
    ours = [
        x
        for x in (res.stdout + res.stderr).splitlines()
        if not x.startswith(("Using workflow specific profile", "Config file config/config.yaml is extended"))
    ]
    assert len(ours) == 2, ours
    assert ours[0].startswith(line), ours
    assert ours[1].startswith("config: 1 problem (read config/config.yaml, then bad.yaml;"), ours


#: Where the tiny run's results/ is copied when set: CI (.ci/run) compares the SLURM run of the same
#: configuration with it (scripts/compare-results.py), instead of running the tiny configuration a third time.
KEEP_TINY = "SWARMKIT_KEEP_TINY_RESULTS"


def _keep_tiny_results(results: Path) -> None:
    """Copy a finished tiny run's results/ to ``$SWARMKIT_KEEP_TINY_RESULTS`` (whole or not at all)."""
    target = os.environ.get(KEEP_TINY)
    if not target:
        return
    dest = Path(target)
    if dest.exists():
        raise FileExistsError(f"{KEEP_TINY}={dest}: already exists (CI gives a fresh path)")
    partial = dest.with_name(dest.name + ".partial")
    shutil.rmtree(partial, ignore_errors=True)
    shutil.copytree(results, partial, symlinks=True)
    partial.rename(dest)


def test_tiny_config_end_to_end(tmp_path: Path) -> None:
    res = snakemake(
        "-j2",
        "reproduce-paper",
        "--configfile",
        str(ROOT / "config/test.yaml"),
        workdir=tmp_path,
        # The slowest host seen ran the tiny configuration in 687 s before it was made tiny: a bound
        # against hangs at several times that, not an expected duration.
        budget_s=3600,
    )
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    results = tmp_path / "results"
    _keep_tiny_results(results)
    expected = [results / "index.md", results / "reproduction.md"]
    for case in CASES:
        for fig in FIGURES:
            expected += [results / case / "figures" / f"{fig}.png", results / case / "figures" / f"{fig}.pdf"]
        expected += [
            results / case / name
            for name in (
                "verification.md",
                "verification.json",
                "policy_pr.yaml",
                "policy_pr_paper.yaml",
                "model2/action_evidence.json",
                "benchmark/pr_paper.parquet",
            )
        ]
        for pic in INSPECT:
            expected += [results / case / "inspect" / f"{pic}.{ext}" for ext in ("png", "pdf")]
        expected.append(results / case / "inspect" / "transition_graph.dot")
        # VS4 (pymunk) and the sim-to-sim products
        expected += [results / case / "data" / "vs4" / f"{t}.parquet" for t in ("runs", "log", "transitions")]
        expected += [results / case / "model1" / "curve_vs4.csv", results / case / "sim2sim.csv"]
        expected += [results / case / "figures" / f"sim2sim_box.{ext}" for ext in ("png", "pdf")]
        stems = ("pr", "random", "evolved")
        expected += [results / case / "benchmark" / f"pymunk_{s}.parquet" for s in stems]
    expected.append(results / "sim2sim.csv")
    for case in ("A", "B1"):  # online learning (Fig. 12)
        expected += [results / case / "figures" / f"fig12_online.{ext}" for ext in ("png", "pdf")]
        expected += [
            results / case / "online" / m / f"{v}.{ext}"
            for m in ("exact", "nelder-mead")  # online.methods' default: both
            for v in ("local", "shared")
            for ext in ("parquet", "npz")
        ]
    missing = [str(p.relative_to(tmp_path)) for p in expected if not p.is_file() or p.stat().st_size == 0]
    assert not missing, f"missing or empty outputs: {missing}"
    index = (results / "index.md").read_text()
    for case in CASES:
        assert f"{case}/figures/fig4_learning_curve.png" in index
        assert f"{case}/inspect/transition_graph.png" in index
    assert "| P 1 |" in (results / "A" / "verification.md").read_text()
    import json

    for case in CASES:  # S_des from Model 1 and the test config's 2 more networks: the mean network's best
        desired = json.loads((results / case / "desired.json").read_text())
        assert len(desired["members"]) == 2 and len(desired["confidence"]["members"]) == 3
        tie = desired["tie"]
        assert desired["desired"] == tie["desired"] and tie["sets"] and tie["resolved"]
        assert tie["sets"][0]["states"] == desired["desired"] == desired["top"][0]["states"]
    report = (results / "reproduction.md").read_text()
    assert all(f"## Case {case}" in report for case in CASES)
    from swarmkit.evaluate.benchmark import read_benchmark

    series = set(read_benchmark(results / "B1" / "benchmark" / "pr_paper.parquet")["series"])
    assert series == {"PR-based (paper's method)"}
    import pandas as pd

    table = pd.read_csv(results / "sim2sim.csv")
    assert set(table["case"]) == set(CASES) and set(table["engine"]) == {"numba", "pymunk"}
    assert set(table["series"]) == {"PR-based", "Random", "Simulation-based"}
    assert "VS4, pymunk" in set(pd.read_csv(results / "A" / "model1" / "curve_vs4.csv")["set"])
    assert not key_numbers_out_of_range(results)
    assert not blank_figures(results)


#: The distributions the tiny run's random-policy numbers are draws from, drawn at paper scale by
#: scripts/record-tiny-ranges.py (its docstring says when to rerun it).
TINY_RANGES = Path(__file__).resolve().parent / "data" / "tiny_ranges.json"


def key_numbers_out_of_range(results: Path, ranges_file: Path = TINY_RANGES, k: float = 4.0) -> list[str]:
    """The tiny run's key numbers whose mean is more than ``k`` standard errors from the paper-scale draw.

    Per case: F_g at T of the random-policy benchmark and of the training runs (random policies). The
    standard error combines both samples' (the tiny one's from the reference's sd: 4 draws have no sd of
    their own worth the name)."""
    import json
    import math

    from swarmkit.data import read_dataset
    from swarmkit.evaluate.benchmark import read_benchmark

    ranges = json.loads(ranges_file.read_text())["cases"]
    problems = []
    for case, keys in sorted(ranges.items()):
        for key, ref in sorted(keys.items()):
            if key == "benchmark_random":
                table = read_benchmark(results / case / "benchmark" / "random.parquet")
                values = table[table["time"] == table["time"].max()]["fitness"]
            else:
                values = read_dataset(results / case / "data" / "train").runs["fitness"]
            se = ref["sd"] * math.sqrt(1 / len(values) + 1 / ref["n"])
            z = (float(values.mean()) - ref["mean"]) / se
            if not math.isfinite(z) or abs(z) > k:
                problems.append(
                    f"{case} {key}: tiny mean {values.mean():.4g} (n {len(values)}) is {z:+.1f} SE from the "
                    f"paper-scale {ref['mean']:.4g} ± {ref['sd']:.3g} (n {ref['n']}; {ranges_file.name})"
                )
    return problems


def blank_figures(results: Path) -> list[str]:
    """Every PNG under ``results``, decoded: those that do not decode, or show (nearly) one colour only."""
    import matplotlib.image as mpimg
    import numpy as np

    problems = []
    pngs = sorted(results.rglob("*.png"))
    if not pngs:
        return [f"{results}: no PNG at all"]
    for png in pngs:
        try:
            img = mpimg.imread(png)
        except Exception as exc:  # a truncated or corrupt file  # noqa: BLE001
            problems.append(f"{png}: does not decode ({exc})")
            continue
        pixels = img.reshape(-1, img.shape[-1]) if img.ndim == 3 else img.reshape(-1, 1)
        background = np.all(np.isclose(pixels, pixels[0]), axis=1).mean()
        if background > 0.995:
            problems.append(f"{png}: {background:.1%} of its pixels are its corner's colour (blank?)")
    return problems


def test_the_tiny_runs_checks_catch_a_shifted_mean_and_a_blank_figure(tmp_path: Path) -> None:
    """The end-to-end test's two content checks fail on planted faults: a random-policy benchmark whose
    F_g is 27 % off (10 % is within 4 standard errors of 4 draws), and a figure that is all white (and one
    that does not decode)."""
    import json

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pyarrow as pa
    import pyarrow.parquet as pq

    from swarmkit.evaluate.benchmark import BENCHMARK_SCHEMA

    ref = {"mean": 1.2, "sd": 0.1, "n": 400, "command": "planted"}
    ranges = tmp_path / "ranges.json"
    ranges.write_text(json.dumps({"cases": {"A": {"benchmark_random": ref}}}))
    bench = tmp_path / "results" / "A" / "benchmark"
    bench.mkdir(parents=True)

    def write(fitness: list[float]) -> None:
        n = len(fitness)
        cols = {"series": ["Random"] * n, "policy": list(range(n)), "run": list(range(n)),
                "n_robots": [30] * n, "time": [20.0] * n, "fitness": fitness}  # fmt: skip
        pq.write_table(pa.Table.from_pydict(cols, schema=BENCHMARK_SCHEMA), bench / "random.parquet")

    write([1.18, 1.25, 1.15, 1.22])
    assert key_numbers_out_of_range(tmp_path / "results", ranges) == []
    write([1.32, 1.37, 1.27, 1.34])  # +10 %: 2.5 SE, within the bound (4 draws tell no more)
    assert key_numbers_out_of_range(tmp_path / "results", ranges) == []
    write([1.52, 1.57, 1.47, 1.54])  # +27 %: 6.5 SE
    (problem,) = key_numbers_out_of_range(tmp_path / "results", ranges)
    assert problem.startswith("A benchmark_random: tiny mean 1.525 (n 4) is +6.5 SE from the paper-scale 1.2")

    figs = tmp_path / "results" / "A" / "figures"
    figs.mkdir(parents=True)
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    fig.savefig(figs / "drawn.png")
    plt.close(fig)
    assert blank_figures(tmp_path / "results") == []
    fig = plt.figure()
    fig.savefig(figs / "blank.png")
    plt.close(fig)
    (figs / "cut.png").write_bytes((figs / "drawn.png").read_bytes()[:200])
    problems = blank_figures(tmp_path / "results")
    assert len(problems) == 2, problems
    assert "blank.png: 100.0% of its pixels" in problems[0] and "cut.png: does not decode" in problems[1]


# ---------------------------------------------------------------- a case study from outside the package
#: A tiny configuration for case D (tests/cases/case_d.py), whose module the config names by a path relative
#: to the working directory (the module is copied there).
D_CONFIG = {
    "root_seed": 7,
    "cases": ["D"],
    "case_modules": ["cases/case_d.py"],
    "datasets": {
        "train": {"runs": 6, "arena": "square10"},  # robots meet in 20 s
        "vs1": {"runs": 2, "arena": "square20"},
        "vs2": {"runs": 2, "arena": "square10"},
        "vs3": {"runs": 2, "arena": "random"},
    },
    "model1": {"epochs": 1, "batch_size": 16, "record_every": 4},
    "desired": {"members": 1},  # Model 1 alone (the confidence rule needs more data than this)
    "optimize": {"population": 8, "generations": 10},
    "benchmark": {"runs": 2, "random_policies": 2},
}


def _outside_case_workdir(tmp_path: Path, **changes) -> Path:
    (tmp_path / "cases").mkdir()
    shutil.copy(ROOT / "tests" / "cases" / "case_d.py", tmp_path / "cases" / "case_d.py")
    (tmp_path / "d.yaml").write_text(yaml.safe_dump({**D_CONFIG, **changes}))
    return tmp_path / "d.yaml"


def test_dry_run_of_a_case_from_a_case_module(tmp_path: Path) -> None:
    """No inspect.threshold or evolution.generations entry for D, and its settings come from its module."""
    config = _outside_case_workdir(tmp_path)
    res = snakemake("-n", "-p", "reproduce-paper", "--configfile", str(config), workdir=tmp_path)
    assert res.returncode == 0, res.stderr
    out = res.stdout + res.stderr
    assert "swarmkit check-case D" in out and "results/D/check_case.txt" in out
    # the config's check_case defaults, and D's scale as the config sets it (here: D's module's)
    scale = "--robots 8 --duration 20.0 --train-robots 8 --arena square10"
    assert f"swarmkit check-case D --no-quick --budget 300.0 {scale} " in out
    import shlex

    from swarmkit.cli import build_parser

    (check,) = [line[line.index("swarmkit ") :] for line in out.splitlines() if "swarmkit check-case" in line]
    words = shlex.split(check)
    args = build_parser(["check-case"]).parse_args(words[1 : words.index(">")])  # the CLI's own options
    assert (args.quick, args.budget, args.no_progress, args.arena) == (False, 300.0, True, "square10")
    assert "swarmkit simulate D --dataset train" in out and "--robots 1-8" in out
    benchmarks = [line for line in out.splitlines() if "swarmkit benchmark D" in line]
    assert benchmarks and all("--arena square10" in line for line in benchmarks)  # D's benchmark_arena
    assert "swarmkit inspect D" in out and "--threshold 0.05" in out  # D's edge_threshold
    assert "--generations 2" not in out and "swarmkit evolve D" in out  # D's 2 generations: the step's
    assert "cross_case_curve" not in out  # no other case shares D's states


def _rules_of_a_case() -> set[str]:
    """The rules whose outputs belong to one case (a ``{case}`` segment in an output path), read from the
    rule files."""
    rules = set()
    for path in (ROOT / "workflow" / "rules").glob("*.smk"):
        for name, body in re.findall(r"^rule (\w+):\n((?:[ \t]+.*\n|\n)*)", path.read_text(), re.M):
            output = re.search(r"^    output:\n((?:        .*\n)+)", body, re.M)
            if output and re.search(r"\{\{?case\b", output.group(1)):
                rules.add(name)
    return rules


def test_check_case_precedes_every_job_of_a_case_that_is_not_built_in(tmp_path: Path) -> None:
    """The DAG of D's whole workflow (VS4 and sim-to-sim too): every job of a rule of a case waits for D's
    check_case job, the jobs that nothing of the case precedes (random benchmarks, evolutions, the pymunk
    random series, the datasets) included; before, benchmark_random ran first and was the first to fail."""
    datasets = {**D_CONFIG["datasets"], "vs4": {"runs": 2, "arena": "square20", "engine": "pymunk"}}
    config = _outside_case_workdir(tmp_path, datasets=datasets)
    res = snakemake("--dag", "dot", "--configfile", str(config), "--", "reproduce-paper", workdir=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    rule_of = {int(k): v for k, v in re.findall(r'^\s*(\d+)\[label = "(\w+)', res.stdout, re.M)}
    parents: dict[int, set[int]] = {k: set() for k in rule_of}
    for a, b in re.findall(r"^\s*(\d+) -> (\d+)", res.stdout, re.M):
        parents[int(b)].add(int(a))  # a is an input of b

    def ancestors(job: int) -> set[int]:
        seen, todo = set(), [job]
        while todo:
            for p in parents[todo.pop()] - seen:
                seen.add(p)
                todo.append(p)
        return seen

    (check,) = [k for k, r in rule_of.items() if r == "check_case"]
    of_case = _rules_of_a_case() - {"check_case"}
    ungated = sorted({r for k, r in rule_of.items() if r in of_case and check not in ancestors(k)})
    assert ungated == []
    assert {"benchmark_random", "evolve", "benchmark_pymunk", "simulate_dataset"} <= set(rule_of.values())


def test_a_case_module_that_fails_stops_the_workflow_at_start_up(tmp_path: Path) -> None:
    config = _outside_case_workdir(tmp_path, case_modules=["cases/missing.py"])
    res = snakemake("-n", "standalone", "--configfile", str(config), workdir=tmp_path)
    assert res.returncode != 0
    assert "case module 'cases/missing.py' failed to import: FileNotFoundError" in res.stdout + res.stderr
    assert not (tmp_path / "results").exists()


def test_a_case_from_a_case_module_checks_and_simulates(tmp_path: Path) -> None:
    """One real run: `swarmkit check-case D` in a job, then D's training set, the module found by each job
    through SWARMKIT_CASE_MODULES."""
    config = _outside_case_workdir(tmp_path)
    target = "results/D/data/train/runs.parquet"
    res = snakemake("-j1", target, "--configfile", str(config), workdir=tmp_path, budget_s=600)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    report = (tmp_path / "results" / "D" / "check_case.txt").read_text()
    assert "PASS engine pymunk" in report and "PASS numba: start regions: 5 runs x 8 robots x 20 s" in report
    assert report.splitlines()[-1] == "check-case D: all 18 checks passed"  # at its scale, in seconds
    from swarmkit.data import read_dataset

    ds = read_dataset(tmp_path / "results" / "D" / "data" / "train")
    assert ds.case == "D" and len(ds.runs) == 6 and ds.config["params"]["decision_period"] == 21.0
    # A partial run ends as a full one does: with the summary page of what results/ holds (figures.smk's
    # onsuccess), and Snakemake's report works on it (before: "File results/D/figures/... marked for report
    # but does not exist").
    index = (tmp_path / "results" / "index.md").read_text()
    assert "- **Case D" in index and "0 figures, no verification report" in index
    res = snakemake("--report", "report.html", "--configfile", str(config), workdir=tmp_path, budget_s=600)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    assert (tmp_path / "report.html").stat().st_size > 0


@pytest.mark.slow
def test_a_case_from_a_case_module_end_to_end(tmp_path: Path) -> None:
    """The standalone framework for case D (about 80 s on 2 cores): its report is a plain summary and its
    header names the command that ran."""
    config = _outside_case_workdir(tmp_path)
    res = snakemake("-j2", "standalone", "--configfile", str(config), workdir=tmp_path, budget_s=1200)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    report = (tmp_path / "results" / "reproduction_standalone.md").read_text()
    assert f"- command: snakemake -s {ROOT / 'Snakefile'} --directory {tmp_path} -j2 standalone" in report
    assert "Not a case study of the paper: its results, with no claim to check." in report
    for pic in INSPECT:
        assert (tmp_path / "results" / "D" / "inspect" / f"{pic}.png").is_file()
