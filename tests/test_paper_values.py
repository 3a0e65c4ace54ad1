"""The paper's values the reproduction report judges against (report/claims.py PAPER_*), checked against a
table typed again, independently, from Coppola et al. (2020).

Why: the report's verdicts compare our numbers with these constants; a mistyped state or a flipped True would
turn a claim's verdict with no test noticing, since the report's own tests feed claims.py its own constants.
Each value below was read from the paper, at the place named beside it (sections and tables as the paper
numbers and titles them), not copied from claims.py.
"""

from __future__ import annotations

import inspect

from swarmkit.report import claims

#: S_des per case: the captions of Table 2's sub-tables, one per case (the checks of Propositions 1 and 2),
#: "S_des = {s_1, ..., s_5}", "{s_1-15}", "{s_1-14}", "{s_12, s_13, s_15-29}"; section "Performance analysis",
#: "Performance for case studies A, B1, and B2": "all local states featuring one or more neighbors".
DESIRED = {
    "A": {1, 2, 3, 4, 5},
    "B1": set(range(1, 15 + 1)),
    "B2": set(range(1, 14 + 1)),
    "C": {12, 13} | set(range(15, 29 + 1)),
}

#: Table 2, the outcome of each condition: P 1 (Proposition 1), P 2.1 and P 2.2 (Proposition 2, in order).
TABLE2 = {
    "A": {"P 1": False, "P 2.1": True, "P 2.2": False},  # Table 2, case study A: False, True, False
    "B1": {"P 1": True, "P 2.1": True, "P 2.2": True},  # Table 2, case study B1: all True
    "B2": {"P 1": True, "P 2.1": True, "P 2.2": True},  # Table 2, case study B2: all True
    "C": {"P 1": False, "P 2.1": True, "P 2.2": True},  # Table 2, case study C: P 1 False, then True
}

#: S_static, section "Understandability and verification analysis", "Analysis of potential deadlocks":
#: A {s_1, s_2, s_3, s_4}; B1 and B2 the empty set; C {s_0, s_2, s_3, s_4, s_6, s_9, s_12}.
STATIC = {"A": {1, 2, 3, 4}, "B1": set(), "B2": set(), "C": {0, 2, 3, 4, 6, 9, 12}}

#: Whether the PR-based policy matches the evolved one: section "Performance for case studies A, B1, and B2"
#: ("Case studies A and B1 match the policy evolved ...", "B2 did not match the true optimum"); section
#: "Performance for case study C (foraging)" ("it matches the performance of an evolved policy").
MATCHES_EVOLVED = {"A": True, "B1": True, "B2": False, "C": True}

#: The absolute levels of F_g(200 s) in words: section "Framework implementation with online learning",
#: "an evolved run of Study Case A reached, on average, F_g(t) ≈ 3.0 at t = 200 s, and an optimized run of
#: Study Case B1 reached, on average, F_g(t) ≈ 2.5".
REFERENCE = {"A": ("evolved", 3.0), "B1": ("optimised", 2.5)}

#: Section "Performance for case study C (foraging)": "S_des was only composed of states where f_g ≥ -1.2069".
C_LOSS_BOUND = "1.2069"


def test_desired_states_are_the_papers() -> None:
    assert {c: set(v) for c, v in claims.PAPER_DESIRED.items()} == DESIRED


def test_table2_outcomes_are_the_papers() -> None:
    assert claims.PAPER_TABLE2 == TABLE2


def test_static_states_are_the_papers() -> None:
    assert {c: set(v) for c, v in claims.PAPER_STATIC.items()} == STATIC


def test_which_pr_policies_match_the_evolved_ones_is_the_papers() -> None:
    assert claims.PAPER_PR_MATCHES_EVOLVED == MATCHES_EVOLVED


def test_the_reference_levels_are_the_papers() -> None:
    assert set(claims.PAPER_REFERENCE) == set(REFERENCE)
    for case, (policy, level) in REFERENCE.items():
        ours_policy, ours_level = claims.PAPER_REFERENCE[case]
        assert ours_level == level, case
        # claims.py names the policies by its benchmark series: A's evolved one, B1's PR-based (optimised) one
        assert ours_policy == {"evolved": "evolved", "optimised": claims.PR}[policy], case


def test_cs_loss_bound_is_the_papers() -> None:
    # the lowest desired state of C is the bound's state, and the claim quotes the paper's number
    assert claims.C_LOSS_BOUND_STATE == min(DESIRED["C"])
    assert f"f_g ≥ −{C_LOSS_BOUND}" in inspect.getsource(claims)
