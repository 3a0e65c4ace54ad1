# Each rule's `swarmkit` arguments, from the steps' Settings: one helper, `step_args(SettingsClass)`, gives
# `--flag value` for every option of the class that has a config path (`setting(config="section.key")`),
# the value read from the validated config; `{case}`/`{dataset}` paths are the job's wildcards, and
# `case_overrides.{case}.<key>` is the config's override, else the case module's value. The flags are the
# command's own: the command's options come from the same fields (swarmkit.settings.add_settings_arguments;
# tests/test_workflow.py parses every command of a dry run with the CLI's parser). A rule writes on its
# shell line only what is not a setting: files, wildcards, `--threads {threads}`, and what it fixes itself
# (the paper's method of optimize_policy_paper, the random series' runs of benchmark_random).

import shlex

from swarmkit.evolution.settings import EvolutionSettings
from swarmkit.steps.benchmark import Settings as BenchmarkSettings
from swarmkit.steps.blind_spot_check import Settings as BlindSpotCheckSettings
from swarmkit.steps.check_case import Settings as CheckCaseSettings
from swarmkit.steps.desired import Settings as DesiredSettings
from swarmkit.steps.inspect import Settings as InspectSettings
from swarmkit.steps.model1 import MembersSettings as Model1MembersSettings
from swarmkit.steps.model1 import Settings as Model1Settings
from swarmkit.steps.model2 import Settings as Model2Settings
from swarmkit.steps.online import Settings as OnlineSettings
from swarmkit.steps.optimize import Settings as OptimizeSettings
from swarmkit.steps.simulate import Settings as SimulateSettings
from swarmkit.steps.verify import Settings as VerifySettings
from swarmkit.workflow_config import case_value, config_value, step_argv


def step_args(settings_cls, skip=()):
    """The rule's options for `settings_cls`'s command (a params function of the job's wildcards): every
    option with a config path but `skip` (swarmkit.workflow_config.step_argv)."""

    def args(wildcards):
        case, dataset = getattr(wildcards, "case", None), getattr(wildcards, "dataset", None)
        return shlex.join(step_argv(settings_cls, config, case=case, dataset=dataset, skip=skip))

    return args


def setting_value(path, wildcards=None):
    """One setting's value at its config path (a `threads:` directive, a derived argument)."""
    return config_value(config, path, case=getattr(wildcards, "case", None))


def case_setting(case, key):
    """A case's setting: the config's override, else the case module's default."""
    return case_value(config, case, key)


def case_params_args(case):
    """`--param name=value` arguments for the case's controller-parameter overrides."""
    params = config["case_overrides"].get(case, {}).get("params", {})
    return " ".join(f"--param {k}={v}" for k, v in sorted(params.items()))


def simulate_args(wildcards):
    """What a dataset job takes from the case module and the dataset's name (not settings of its own)."""
    args = [f"--robots 1-{case_setting(wildcards.case, 'train_max_robots')}", case_params_args(wildcards.case)]
    return " ".join(a for a in args if a)


def check_case_scale_args(wildcards):
    """The scale of a check_case job's runs at scale: the case's benchmark swarm, duration, training sizes
    and benchmark arena as this config sets them (`case_overrides`, `benchmark.arena`), so that the check
    runs what the case's jobs will run; none with `check_case.quick` (no runs at scale) or for a data-only
    case (no runs at all)."""
    case = wildcards.case
    if setting_value("check_case.quick") or not KNOWN_CASES[case].simulable:
        return ""
    arena = config_value(config, "benchmark.arena.{case}", case=case)
    args = [
        f"--robots {case_setting(case, 'benchmark_robots')}",
        f"--duration {case_setting(case, 'duration')}",
        f"--train-robots {case_setting(case, 'train_max_robots')}",
    ]
    return " ".join(args + ([f"--arena {shlex.quote(str(arena))}"] if arena is not None else []))


def blind_spot_args(wildcards):
    """`--blind-spot-delta` for `swarmkit optimize` when blind spots are pinned (config optimize.blind_spots)."""
    spots = config["optimize"]["blind_spots"]
    return f"--blind-spot-delta {spots['delta']}" if spots["pin"] else ""
