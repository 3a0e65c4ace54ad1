"""``swarmkit import`` and data-only cases: a user's table turned into a dataset (docs/formats.md, "Importing
your own runs"), every wrong input refused with one message naming the file and the column, and a case
without a controller refused by every command that simulates, before it writes anything."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import case_registry_restored

import swarmkit.cases
from swarmkit.cli import main
from swarmkit.data import read_dataset
from swarmkit.data.samples import count_arrays, state_fractions

#: The data-only cases Toy (3 states, one action) and Toy2 (2 states, 2 actions), from outside the package.
TOY_MODULE = Path(__file__).parent / "cases" / "case_toy.py"

#: A tiny table whose dataset is worked out by hand below: run 0 (robots 0 and 1, robot 1 without a state
#: at t = 1) and run 5 (robot 0). Its transitions (module swarmkit.data.importing: consecutive decisions of a
#: robot, under the action taken at the first): run 0 robot 0: 0 -> 1 (action 0), 1 -> 1 (environment);
#: robot 1: 2 -> 2 (action 0); run 5 robot 0: 2 -> 0 (action 0).
TABLE = pd.DataFrame(
    {
        "run_id": [0, 0, 0, 0, 0, 0, 5, 5],
        "time": [1.0, 1.0, 2.0, 2.0, 3.0, 3.0, 1.0, 2.0],
        "robot": [0, 1, 0, 1, 0, 1, 0, 0],
        "state": [0, -1, 1, 2, 1, 2, 2, 0],
        "action": [0, -1, -1, 0, 0, -1, 0, -1],
        "fitness": [0.5, 0.5, 1.0, 1.0, 1.5, 1.5, 2.0, 3.0],
    }
)
EXPECTED_TRANSITIONS = [  # (run_id, from_state, to_state, action, count), in the simulator's order
    (0, 0, 1, 0, 1),
    (0, 2, 2, 0, 1),
    (0, 1, 1, -1, 1),
    (5, 2, 0, 0, 1),
]
DATA_ONLY = (
    "case 'Toy' is data-only (no controller): it cannot be simulated; import its runs with swarmkit import"
)


@pytest.fixture(autouse=True)
def toy_cases(monkeypatch):
    """The test cases found by the case discovery, as a user's case module is (SWARMKIT_CASE_MODULES);
    gone from the registry afterwards."""
    with case_registry_restored():
        monkeypatch.setenv(swarmkit.cases.ENV_VAR, str(TOY_MODULE))
        yield


def _cli(argv: list[str]) -> int:
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code)


def _import(tmp_path: Path, table: pd.DataFrame | Path, *extra: str, name: str = "t.csv", case: str = "Toy"):
    path = table if isinstance(table, Path) else tmp_path / name
    if not isinstance(table, Path):
        table.to_csv(path, index=False) if name.endswith(".csv") else table.to_parquet(path, index=False)
    out = tmp_path / "ds"
    return _cli(["import", str(path), "--case", case, "--out", str(out), *extra]), out


def _one_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    return err


def test_a_csv_imports_to_the_dataset_worked_out_by_hand(tmp_path, capsys):
    code, out = _import(tmp_path, TABLE)
    assert code == 0, capsys.readouterr().err
    assert "2 runs, 8 log rows, 4 transitions from the action column (7 decisions)" in capsys.readouterr().out
    ds = read_dataset(out)
    assert ds.case == "Toy"
    assert ds.config["imported"]["table"]["name"] == "t.csv"
    assert ds.config["transitions_from"] == "action"
    runs = ds.runs
    assert runs["run_id"].tolist() == [0, 5]
    assert runs["n_robots"].tolist() == [2, 1]
    assert runs["duration"].tolist() == [3.0, 2.0]  # each run's last logged time (no --duration)
    assert runs["fitness"].tolist() == [1.5, 3.0]  # F_g at the run's last time
    assert runs["arena"].tolist() == ["external"] * 2
    assert runs["policy_source"].tolist() == ["imported"] * 2
    assert [len(p) for p in runs["policy"]] == [0, 0]
    log = ds.log
    assert log["state"].dtype == np.int8 and log["time"].dtype == np.float32
    assert (
        log[["run_id", "time", "robot"]].values.tolist() == TABLE[["run_id", "time", "robot"]].values.tolist()
    )
    assert log["x"].isna().all() and log["heading"].isna().all()  # no pose columns: NaN, not zeros
    got = list(ds.transitions.itertuples(index=False, name=None))
    assert got == EXPECTED_TRANSITIONS
    c = count_arrays(ds.transitions, 3, 1, run_ids=ds.run_ids)
    assert c.shape == (2, 2, 3, 3)
    assert c[0, 0, 0, 1] == c[0, 0, 2, 2] == c[0, 1, 1, 1] == c[1, 0, 2, 0] == 1 and c.sum() == 4
    # Model 1's samples: fractions over the robots with a state, F_g per sample.
    (r0, r5) = state_fractions(ds.log, 3)
    np.testing.assert_array_equal(r0.P_s, [[1, 0, 0], [0, 0.5, 0.5], [0, 0.5, 0.5]])
    np.testing.assert_array_equal(r0.F_g, [0.5, 1.0, 1.5])
    np.testing.assert_array_equal(r5.P_s, [[0, 0, 1], [1, 0, 0]])
    np.testing.assert_array_equal(r5.times, [1.0, 2.0])


def test_a_parquet_file_and_shuffled_rows_give_the_same_tables(tmp_path, capsys):
    code, csv_out = _import(tmp_path, TABLE)
    assert code == 0
    shuffled = TABLE.sample(frac=1.0, random_state=3).assign(time=lambda d: d["time"].astype("float32"))
    (tmp_path / "p").mkdir()
    code, pq_out = _import(tmp_path / "p", shuffled, name="t.parquet", case="Toy")
    assert code == 0, capsys.readouterr().err
    a, b = read_dataset(csv_out), read_dataset(pq_out)
    for name in ("runs", "log", "transitions"):
        pd.testing.assert_frame_equal(getattr(a, name), getattr(b, name))


def test_decisions_or_counts_given_separately(tmp_path, capsys):
    decisions = TABLE[TABLE["state"] >= 0][["run_id", "time", "robot", "state", "action"]]
    decisions.to_csv(tmp_path / "decisions.csv", index=False)
    code, out = _import(
        tmp_path, TABLE.drop(columns="action"), "--decisions", str(tmp_path / "decisions.csv")
    )
    assert code == 0, capsys.readouterr().err
    assert list(read_dataset(out).transitions.itertuples(index=False, name=None)) == EXPECTED_TRANSITIONS
    counts = pd.DataFrame(
        EXPECTED_TRANSITIONS[::-1] + [(0, 0, 1, 0, 2), (5, 1, 1, -1, 0)],
        columns=["run_id", "from_state", "to_state", "action", "count"],
    )
    counts.to_csv(tmp_path / "counts.csv", index=False)
    code, out = _import(tmp_path, TABLE.drop(columns="action"), "--transitions", str(tmp_path / "counts.csv"))
    assert code == 0, capsys.readouterr().err
    summed = [(0, 0, 1, 0, 3)] + EXPECTED_TRANSITIONS[1:]  # summed per key, zero counts dropped, sorted
    assert list(read_dataset(out).transitions.itertuples(index=False, name=None)) == summed


@pytest.mark.parametrize("name", ["t.csv", "t.parquet"])
def test_a_table_without_actions_imports_with_a_warning_that_model2_needs_transitions(tmp_path, capsys, name):
    """No action column and neither --decisions nor --transitions: the import writes the dataset and says at
    once, on stderr, that Model 2 will need the transitions; Model 2 then stops as the warning said."""
    code, out = _import(tmp_path, TABLE.drop(columns="action"), name=name)
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert "0 transitions none: the table has no action column" in captured.out
    (warning,) = captured.err.strip().splitlines()
    assert warning == (
        f"swarmkit import: warning: {tmp_path / name} has no action column, and no decisions or transition "
        "counts were given: the dataset will have no transitions, and Model 2 (swarmkit model2) cannot be "
        "built from it (it stops with 'has no transitions to build Model 2 from'); import it again with "
        "--transitions FILE (counts: run_id, from_state, to_state, action, count) or --decisions FILE (the "
        "robots' decisions: run_id, time, robot, state, action) to give them"
    )
    assert read_dataset(out).transitions.empty
    m2 = ["model2", "--dataset", str(out), "--out", str(tmp_path / "m2.json")]
    assert _cli([*m2, "--evidence-out", str(tmp_path / "ev.json")]) != 0
    assert "has no transitions to build Model 2 from" in capsys.readouterr().err
    # with the action column (or decisions, or counts), no warning
    code, _ = _import(tmp_path, TABLE, name=name)
    assert code == 0 and capsys.readouterr().err == ""


def test_categorical_actions_are_counted_under_their_index(tmp_path, capsys):
    table = pd.DataFrame(
        {
            "run_id": [0, 0, 0, 0],
            "time": [0.0, 1.0, 2.0, 3.0],
            "robot": [3, 3, 3, 3],
            "state": [0, 1, 1, 0],
            "action": [1, 0, -1, 1],
            "fitness": [0.0, 1.0, 2.0, 3.0],
        }
    )
    code, out = _import(tmp_path, table, case="Toy2")
    assert code == 0, capsys.readouterr().err
    got = list(read_dataset(out).transitions.itertuples(index=False, name=None))
    assert got == [(0, 1, 1, 0, 1), (0, 0, 1, 1, 1), (0, 1, 0, -1, 1)]


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            lambda t: t.drop(columns="fitness"),
            r"t.csv: missing column fitness \(a number: global fitness F_g\(t\) of the run at that time",
        ),
        (
            lambda t: t.assign(state=["zero"] + t["state"].astype(str).tolist()[1:]),
            r"t.csv: column state has type string; expected state \(an integer: the robot's local state",
        ),
        (
            lambda t: t.assign(state=[0, -1, 3, 2, 1, 2, 2, 0]),
            r"t.csv: column state: 1 value\(s\) out of range, first 3 in data row 3; expected -1 \(no state "
            r"yet\) or 0..2",
        ),
        (
            lambda t: t.assign(action=[0, -1, -1, 0, 0, -1, 1, -1]),
            r"t.csv: column action: 1 value\(s\) out of range, first 1 in data row 7; "
            r"expected -1 \(none\) or 0..0",
        ),
        (
            lambda t: t.assign(robot=[0, 1, 0, 1.5, 0, 1, 0, 0]),
            r"t.csv: column robot has type double with the non-integer value 1.5 in data row 4",
        ),
        (
            lambda t: t.assign(fitness=[0.5, 0.7, 1.0, 1.0, 1.5, 1.5, 2.0, 3.0]),
            r"t.csv: column fitness: run 0 at time 1 has different values on its robots' rows \(0.5, 0.7\)",
        ),
        (
            lambda t: t.assign(Stat=1),
            r"t.csv: unexpected column\(s\) Stat in the import table; it reads run_id",
        ),
        (
            lambda t: pd.concat([t, t.iloc[[2]]]),
            r"t.csv: data row 9 repeats run 0, time 2, robot 0; expected one row per \(run, time, robot\)",
        ),
        (
            lambda t: t.assign(state=t["state"].where(t.index != 4)),
            r"t.csv: column state has 1 missing value\(s\) \(first in data row 5\)",
        ),
        (
            lambda t: t.assign(action=[0, 0, -1, 0, 0, -1, 0, -1]),
            r"t.csv: column action: data row 2 has action 0 but state -1",
        ),
        (
            lambda t: t.drop(columns="fitness").assign(state="x"),
            r"t.csv: 2 problems: \(1\) column state has type string; .*; \(2\) missing column fitness",
        ),
    ],
    ids=[
        "missing",
        "string-state",
        "state-range",
        "action-range",
        "fraction",
        "fitness-differs",
        "unexpected",
        "duplicate",
        "missing-value",
        "action-without-state",
        "all-at-once",
    ],
)
def test_each_wrong_input_is_one_error_naming_the_column(tmp_path, capsys, change, message):
    code, out = _import(tmp_path, change(TABLE.copy()))
    assert code == 2
    err = _one_error(capsys)
    assert err.startswith("swarmkit import: error: ")
    assert re.search(message, err), err
    assert not out.exists()  # no dataset, no folder


def test_duration_bounds_the_times_and_is_recorded(tmp_path, capsys):
    code, out = _import(tmp_path, TABLE, "--duration", "2.5")
    assert code == 2
    assert (
        "column time: 2 value(s) out of range, first 3.0 in data row 5; expected a time in 0..2.5"
        in _one_error(capsys)
    )
    assert not out.exists()
    code, out = _import(tmp_path, TABLE, "--duration", "10")
    assert code == 0
    assert read_dataset(out).runs["duration"].tolist() == [10.0, 10.0]


def test_an_existing_dataset_is_kept_when_a_new_import_fails(tmp_path, capsys):
    code, out = _import(tmp_path, TABLE)
    assert code == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    code, _ = _import(tmp_path, TABLE.drop(columns="state"))
    assert code == 2
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_a_wrong_decisions_table_names_its_own_file(tmp_path, capsys):
    pd.DataFrame({"run_id": [7], "time": [1.0], "robot": [0], "state": [9], "action": [0]}).to_csv(
        tmp_path / "d.csv", index=False
    )
    code, out = _import(tmp_path, TABLE.drop(columns="action"), "--decisions", str(tmp_path / "d.csv"))
    assert code == 2
    err = _one_error(capsys)
    assert "d.csv: 2 problems: (1) column state: 1 value(s) out of range, first 9" in err
    assert "(2) column run_id: run(s) 7 have no rows in the imported table" in err
    assert not out.exists()


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "Toy", "--runs", "2", "--out", "{out}"],
        ["benchmark", "Toy", "--policy", "random", "--out", "{out}/b.parquet"],
        ["animate", "--case", "Toy", "--out", "{out}/a.gif"],
        ["evolve", "Toy", "--out-logbook", "{out}/l.csv", "--out-policy", "{out}/p.yaml"],
        ["compare-engines", "Toy", "--out", "{out}/c.csv"],
    ],
    ids=lambda a: a[0],
)
def test_a_data_only_case_cannot_be_simulated(tmp_path, capsys, argv, monkeypatch):
    monkeypatch.setenv("SWARMKIT_PROGRESS_FILE", str(tmp_path / "record.json"))
    out = tmp_path / "out"
    code = _cli([a.replace("{out}", str(out)) for a in argv])
    err = capsys.readouterr().err.strip()
    if code == 2 and "required" in err:  # a command's own required options, not what this test is about
        pytest.fail(err)
    assert code == 2
    assert err == f"swarmkit {argv[0]}: error: {DATA_ONLY}"
    assert not out.exists() and not (tmp_path / "record.json").exists()


def test_the_steps_refuse_a_data_only_case_too(tmp_path):
    from swarmkit.errors import SwarmkitError
    from swarmkit.steps.simulate import simulate_dataset

    with pytest.raises(SwarmkitError, match=re.escape(f"simulate: {DATA_ONLY}")):
        simulate_dataset(swarmkit.cases.get_case("Toy"), dataset="train", n_runs=2, out=tmp_path / "x")
    assert not (tmp_path / "x").exists()


def test_model2_optimise_verify_and_inspect_run_on_an_imported_data_only_case(tmp_path, capsys):
    """What needs no simulator works for a data-only case: the imported runs are Model 2's, the policy is
    optimised for S_des, verified and drawn."""
    rng = np.random.default_rng(0)
    rows = []
    for run in range(6):
        state = rng.integers(0, 3, size=4)
        for t in range(30):
            action = rng.integers(-1, 1, size=4)
            fit = float(np.mean(state))
            rows += [(run, float(t), k, int(state[k]), int(action[k]), fit) for k in range(4)]
            state = np.where(action == 0, np.minimum(state + 1, 2), rng.integers(0, 3, size=4))
    table = pd.DataFrame(rows, columns=["run_id", "time", "robot", "state", "action", "fitness"])
    code, ds = _import(tmp_path, table)
    assert code == 0, capsys.readouterr().err
    desired = tmp_path / "desired.json"
    desired.write_text('{"case": "Toy", "desired": [2]}')
    m2, pol, ver = tmp_path / "m2.json", tmp_path / "policy.yaml", tmp_path / "verification"
    assert (
        _cli(["model2", "--dataset", str(ds), "--out", str(m2), "--evidence-out", str(tmp_path / "ev.json")])
        == 0
    )
    assert (
        _cli(
            [
                "optimize",
                "--model2",
                str(m2),
                "--desired",
                str(desired),
                "--seed",
                "1",
                "--no-progress",
                "--out",
                str(pol),
            ]
        )
        == 0
    )
    assert (
        _cli(
            ["verify", "--model2", str(m2), "--policy", str(pol), "--desired", str(desired)]
            + ["--out-md", f"{ver}.md", "--out-json", f"{ver}.json"]
        )
        == 0
    )
    assert (
        _cli(
            ["inspect", "Toy", "--policy", str(pol), "--model2", str(m2), "--desired", str(desired)]
            + ["--verification", f"{ver}.json", "--out", str(tmp_path / "inspect")]
        )
        == 0
    ), capsys.readouterr().err
    assert (tmp_path / "inspect" / "transition_graph.dot").is_file()
    assert _cli(["policy", "show", str(pol)]) == 0
    assert "crowd" in capsys.readouterr().out
