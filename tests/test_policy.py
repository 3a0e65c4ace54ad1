"""Policy files: round trip, validation errors, and `swarmkit policy show`."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from swarmkit.cases import get_case
from swarmkit.cli import main
from swarmkit.errors import SwarmkitError
from swarmkit.policy import Policy, format_policy, read_policy, validate_policy, write_policy


@pytest.mark.parametrize("name", ["A", "B1", "B2", "C"])
def test_round_trip_is_exact(tmp_path, name):
    case = get_case(name)
    matrix = case.random_policy(np.random.default_rng(4))
    matrix[0, 0] = 1e-300  # full precision, not %.3f
    if case.policy_kind == "categorical":
        matrix[0] /= matrix[0].sum()
    policy = Policy(name, matrix, {"source": "test", "fitness": np.float64(2.5), "sizes": (1, 2)})
    path = tmp_path / "p.yaml"
    write_policy(path, policy, metadata={"seed": np.int64(3)})
    back = read_policy(path, case=name)
    np.testing.assert_array_equal(back.matrix, matrix)
    assert back.case == name
    assert dict(back.metadata) == {"source": "test", "fitness": 2.5, "sizes": [1, 2], "seed": 3}
    assert back.labels == (case.state_labels, case.action_labels)
    doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    assert doc["format"] == "swarmkit-policy" and doc["version"] == 1
    assert doc["kind"] == case.policy_kind and doc["actions"] == list(case.action_labels)
    assert [e["label"] for e in doc["states"]] == list(case.state_labels)
    # one line per state: the file reads as a table
    assert len(
        [ln for ln in path.read_text(encoding="utf-8").splitlines() if ln.startswith("- {state:")]
    ) == (case.n_states)
    assert [p.name for p in tmp_path.iterdir()] == ["p.yaml"]


def _write(path, case="A", kind="bernoulli", states=None, **extra):
    if states is None:
        states = [{"state": s, "p": [0.5]} for s in range(8)]
    doc = {"format": "swarmkit-policy", "version": 1, "case": case, "kind": kind, "states": states, **extra}
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return path


def test_hand_written_file_is_accepted(tmp_path):
    # States in any order, scalars for a one-action case, integers, no labels.
    states = [{"state": s, "p": 1 if s % 2 else 0} for s in reversed(range(8))]
    pol = read_policy(_write(tmp_path / "p.yaml", states=states))
    np.testing.assert_array_equal(pol.matrix[:, 0], [0, 1, 0, 1, 0, 1, 0, 1])


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"case": "Z"}, r"unknown case 'Z'"),
        ({"kind": "categorical"}, r"kind 'categorical' does not match case A"),
        (
            {"states": [{"state": s, "p": [0.5]} for s in range(7)]},
            r"7 states; case A expects 8 .*missing state\(s\) 7",
        ),
        (
            {"states": [{"state": s, "p": [0.5, 0.5]} for s in range(8)]},
            r"state 0 \(0 neighbours\): 2 probabilities",
        ),
        (
            {"states": [{"state": s, "p": [-0.1 if s == 3 else 0.5]} for s in range(8)]},
            r"state 3 \(3 neighbours\).*>= 0",
        ),
        ({"states": [{"state": s, "p": [1.5 if s == 6 else 0.5]} for s in range(8)]}, r"state 6 .*<= 1"),
        (
            {"states": [{"state": s, "p": [float("nan") if s == 2 else 0.5]} for s in range(8)]},
            r"state 2 .*finite",
        ),
        (
            {"states": [{"state": s, "p": ["x" if s == 1 else 0.5]} for s in range(8)]},
            r"state 1 .*expected a number",
        ),
        ({"states": [{"state": 0, "p": [0.5]}] * 8}, r"state 0 is listed twice"),
        ({"states": [{"state": 9, "p": [0.5]}]}, r"state 9 is not in 0..7"),
    ],
)
def test_validation_errors_name_file_and_state(tmp_path, kwargs, message):
    path = _write(tmp_path / "bad.yaml", **kwargs)
    with pytest.raises(SwarmkitError, match=message) as err:
        read_policy(path)
    assert str(path) in str(err.value)


def test_categorical_rows_must_sum_to_one(tmp_path):
    states = [{"state": s, "p": [0.125] * 8} for s in range(16)]
    states[5]["p"] = [0.2] * 8
    path = _write(tmp_path / "b.yaml", case="B1", kind="categorical", states=states)
    with pytest.raises(SwarmkitError, match=r"state 5 \(left\+right\): .*sum to 1, got 1.6"):
        read_policy(path)
    states[5]["p"] = [0.125 + 1e-8] + [0.125] * 7  # within 1e-6
    assert read_policy(_write(tmp_path / "c.yaml", case="B1", kind="categorical", states=states)).case == "B1"


def test_file_level_errors(tmp_path):
    with pytest.raises(SwarmkitError, match="no such policy file"):
        read_policy(tmp_path / "absent.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("states: [unclosed", encoding="utf-8")
    with pytest.raises(SwarmkitError, match=f"{bad}: not a valid YAML policy file"):
        read_policy(bad)
    bad.write_text("0.1 0.2 0.3\n", encoding="utf-8")  # the original's format
    with pytest.raises(SwarmkitError, match="not a swarmkit policy file"):
        read_policy(bad)
    good = _write(tmp_path / "a.yaml")
    with pytest.raises(SwarmkitError, match="policy is for case A; expected a policy for case B1"):
        read_policy(good, case="B1")
    assert read_policy(good, case=get_case("A")).case == "A"
    _write(bad, version=2)
    with pytest.raises(SwarmkitError, match="format version 2"):
        read_policy(bad)


def test_validate_policy_checks_shape():
    case = get_case("B1")
    with pytest.raises(SwarmkitError, match=r"shape \(16, 7\); case B1 expects \(16, 8\)"):
        validate_policy(np.full((16, 7), 1 / 7), case)
    with pytest.raises(SwarmkitError, match="shape"):
        Policy("A", np.full((8, 2), 0.5))


def test_policy_show_prints_labelled_table(tmp_path, capsys):
    case = get_case("B1")
    matrix = np.full(case.policy_shape, 1 / 8)
    matrix[3] = [0.5, 0.5, 0, 0, 0, 0, 0, 0]
    path = tmp_path / "b1.yaml"
    write_policy(path, Policy("B1", matrix))
    assert main(["policy", "show", str(path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert "case B1" in out[0]
    assert all(label in out[1] for label in case.action_labels)
    row3 = next(ln for ln in out if ln.split()[:2] == ["3", "back+right"])
    assert row3.split()[2:] == ["0.500", "0.500"] + ["0.000"] * 6
    assert len(out) == 3 + case.n_states + 1
    assert "does not record which states are unobserved or blind spots" in out[-1]  # no metadata: no marks
    assert format_policy(Policy("B1", matrix)).splitlines() == out


def test_policy_show_bad_file_exits_2(tmp_path, capsys):
    bad = _write(tmp_path / "bad.yaml", states=[{"state": s, "p": [-1.0]} for s in range(8)])
    assert main(["policy", "show", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("swarmkit policy: error:") and str(bad) in err[0]


def test_the_example_in_docs_formats_is_a_valid_policy_file(tmp_path):
    """docs/formats.md shows a policy file: it must read, and write back byte for byte."""
    import re
    from pathlib import Path

    text = (Path(__file__).parents[1] / "docs" / "formats.md").read_text(encoding="utf-8")
    example = re.search(r"```yaml\n(.*?)```", text, re.S).group(1)
    path = tmp_path / "example.yaml"
    path.write_text(example, encoding="utf-8")
    policy = read_policy(path, case="A")
    write_policy(tmp_path / "again.yaml", policy)
    assert (tmp_path / "again.yaml").read_text(encoding="utf-8") == example


def _row(out: list[str], state: int) -> list[str]:
    return next(ln for ln in out if ln.split()[:1] == [str(state)]).split()


def test_policy_show_marks_unobserved_and_blind_spot_states(tmp_path, capsys):
    """The optimize step's metadata (unobserved, blind_spots) marks rows that are the training policy."""
    case = get_case("B1")
    path = tmp_path / "pr.yaml"
    meta = {"unobserved": [5], "blind_spots": [3, 5]}
    write_policy(path, Policy("B1", np.full(case.policy_shape, 1 / 8), meta))
    assert main(["policy", "show", str(path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[1].split()[-1] == "note"
    assert _row(out, 3)[-2:] == ["blind", "spot"]
    assert _row(out, 5)[-3:] == ["unobserved,", "blind", "spot"]
    assert _row(out, 4)[-1] == "0.125"  # an optimised row has no mark
    assert [ln.split(":")[0] for ln in out[3 + case.n_states :]] == ["unobserved", "blind spot"]


def test_policy_show_marks_a_models_unobserved_states(tmp_path, capsys):
    """A policy whose file records nothing (an evolved one) gets Model 2's unobserved states with --model2."""
    from swarmkit.model2.estimator import TransitionModel

    counts = np.zeros((2, 8, 8), dtype=np.int64)
    for s in (0, 1, 2, 3, 4, 5, 7):  # state 6 never occurs
        counts[0, s, (s + 1) % 6] = 3
    model_file = tmp_path / "model2.json"
    TransitionModel(case="A").fit(counts).save(model_file)
    path = tmp_path / "evolved.yaml"
    write_policy(path, Policy("A", np.full((8, 1), 0.5)))
    assert main(["policy", "show", str(path), "--model2", str(model_file)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert _row(out, 6)[-1] == "unobserved" and _row(out, 5)[-1] == "0.500"
    assert out[-1] == "(this file does not record which states are blind spots)"


def _case_d_policy(path):
    states = [{"state": s, "p": [0.5]} for s in range(8)]
    doc = {"format": "swarmkit-policy", "version": 1, "case": "D", "kind": "bernoulli", "states": states}
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return path


def test_policy_show_loads_the_case_modules_of_the_config(registry, tmp_path, monkeypatch, capsys):
    """A case the run's config loads through case_modules: --configfile, or the workflow's own config."""
    case_d = Path(__file__).parent / "cases" / "case_d.py"
    policy = _case_d_policy(tmp_path / "d.yaml")
    monkeypatch.chdir(tmp_path)  # no Snakefile here
    assert main(["policy", "show", str(policy)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "case 'D'" in err[0] and "--configfile" in err[0]

    mine = tmp_path / "mine.yaml"
    mine.write_text(f"case_modules: [{case_d}]\n", encoding="utf-8")
    repo = Path(__file__).parents[1]
    assert main(["policy", "show", str(policy), "--configfile", str(mine), "--workflow", str(repo)]) == 0
    assert "policy for case D" in capsys.readouterr().out


def test_policy_show_reads_the_workflows_config_for_an_unknown_case(registry, tmp_path, monkeypatch, capsys):
    case_d = Path(__file__).parent / "cases" / "case_d.py"
    (tmp_path / "Snakefile").write_text("")
    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "config.yaml").write_text(f"case_modules: [{case_d}]\n", encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    assert main(["policy", "show", str(_case_d_policy(tmp_path / "d.yaml"))]) == 0
    assert "policy for case D" in capsys.readouterr().out


def test_policy_show_says_when_no_blind_spots_were_looked_for(tmp_path, capsys):
    """The paper's method pins nothing (blind_spot_delta null): an empty blind_spots is no all-clear."""
    path = tmp_path / "paper.yaml"
    meta = {"unobserved": [7], "blind_spots": [], "blind_spot_delta": None}
    write_policy(path, Policy("A", np.full((8, 1), 0.5), meta))
    assert main(["policy", "show", str(path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert _row(out, 7)[-1] == "unobserved"
    assert out[-1].startswith("(its optimiser looked for no blind spots")
