"""A step's sub-command, built from the step's own declarations: its ``Settings``, ``Inputs``, ``Outputs``
and the function that runs it.

A step module declares its command once, next to the classes it is made of::

    @dataclass(frozen=True)
    class Inputs:
        dataset: Path_ = arg("dataset folder (runs, log, transitions)", flag="--dataset")

    @dataclass(frozen=True)
    class Outputs:
        model: Path_ = arg("model file (JSON; the counts go beside it as .npz)", flag="--out")
        evidence: Path_ | None = arg("action-evidence file (JSON)", flag="--evidence-out", default=None)

    CLI = StepCommand(run, Settings, Inputs, Outputs, report=lambda model, call: f"model2: {model.case} ...")

and ``swarmkit.commands.COMMANDS`` names it (``"swarmkit.steps.model2:CLI"``). The command's options are

- one per ``Inputs`` and ``Outputs`` field, declared with :func:`arg` (its flag, or a positional argument,
  and its help): a field without a default is a required option;
- one per ``Settings`` field (:func:`swarmkit.settings.add_settings_arguments`: flag, help, default, range);
- ``extra``: the few that are no field of those classes (``--threads``, ``--no-progress``), as :class:`Arg`.

Running the command builds ``Settings``, ``Inputs`` and ``Outputs`` from the parsed options and calls
``run(settings, inputs, outputs)`` (or the declaration's ``call`` for a step whose function takes other
arguments), then prints what ``report`` makes of the result. The declarations are light (no numpy, torch or
pandas): building one command's parser imports its step module and nothing the step computes with.

Why fields and not hand-written ``add_argument`` calls: the flags restated the dataclasses' fields, one more
copy of each name and help to keep in step (docs/design.md, "Adding a step").

A step declares its cost the way it declares its progress: ``cost(CostCall) -> Work``, the amounts of work
one call does, in the units the calibration of ``swarmkit estimate`` prices (:data:`COST_UNITS`: robot-steps
for a simulation, sample-epochs for Model 1, evaluations' robot-steps for an evolution), read from the call's
own settings (the job's command line); ``makes`` says the size of the dataset a step writes, which a later
step's cost reads (``CostCall.data``). :mod:`swarmkit.eta.cost` reads these declarations and no rule names:
a new step that declares its cost in these units is priced without a line in ``swarmkit.eta``.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

_META = "swarmkit_arg"
#: The help of a case argument.
CASE_HELP = "case study (A, B1, B2, C, or one added with swarmkit --case-module)"


@dataclasses.dataclass(frozen=True)
class Arg:
    """One command-line argument: a flag (``--out``) or, without leading dashes, a positional one.

    ``dest`` is the attribute of the parsed arguments (default: the flag's name, ``--out-md`` -> ``out_md``);
    ``convert`` turns the parsed value into the field's value when the command runs (a case name into its
    :class:`~swarmkit.cases.base.CaseStudy`); ``keyword``: an ``extra`` passed to the step's function as a
    keyword argument of that name (``threads=``). The rest are :meth:`argparse.ArgumentParser.add_argument`'s.
    """

    flags: tuple[str, ...]
    help: str
    dest: str | None = None
    required: bool = False
    default: Any = None
    metavar: str | None = None
    nargs: str | None = None
    type: Callable[[str], Any] | None = None
    #: The allowed values, or a function of none that returns them (called when the parser is built).
    choices: Sequence[Any] | Callable[[], Sequence[Any]] | None = None
    action: str | None = None
    convert: Callable[[Any], Any] | None = None
    keyword: bool = False
    #: A case study: the flags are ``case`` or ``--case`` and, after them, ``--param NAME=VALUE``.
    case: bool = False

    @property
    def positional(self) -> bool:
        return not self.flags[0].startswith("-")

    def name(self) -> str:
        return self.dest or self.flags[0].lstrip("-").replace("-", "_")

    def add_to(self, parser: argparse.ArgumentParser) -> None:
        if self.case:
            add_case_arguments(parser, positional=self.positional)
            return
        kwargs: dict[str, Any] = {"help": self.help.replace("%", "%%")}
        if not self.positional:
            kwargs["dest"] = self.name()
            if self.required:
                kwargs["required"] = True
        for key in ("metavar", "nargs", "type", "action"):
            if getattr(self, key) is not None:
                kwargs[key] = getattr(self, key)
        if callable(self.choices):
            kwargs["choices"] = list(self.choices())
        elif self.choices is not None:
            kwargs["choices"] = list(self.choices)
        if self.default is not None:
            kwargs["default"] = self.default
        parser.add_argument(*self.flags, **kwargs)

    def value(self, args: argparse.Namespace) -> Any:
        """The argument's value for the step (None: not given)."""
        if self.case:
            return resolve_case(args)
        v = getattr(args, self.name())
        if isinstance(v, list):
            v = tuple(v)
        if v is not None and self.convert is not None:
            v = self.convert(v)
        return v


def arg(
    help: str,
    *,
    flag: str | None = None,
    aliases: Sequence[str] = (),
    default: Any = dataclasses.MISSING,
    **kwargs: Any,
) -> Any:
    """A field of a step's ``Inputs`` or ``Outputs`` that is one argument of its command.

    ``flag``: the option (``"--out"``), or a name without dashes for a positional argument (default: the
    field's name, positional); ``aliases``: older spellings of the flag. A field with no ``default`` is a
    required argument; the others' argparse default is None ("not given": the dataclass default applies).
    ``kwargs``: :class:`Arg`'s (``metavar``, ``nargs``, ``type``, ``choices``, ``action``, ``convert``).
    """
    spec = {"help": help, "flag": flag, "aliases": tuple(aliases), "kwargs": kwargs}
    return dataclasses.field(default=default, metadata={_META: spec})


def case_arg(*, positional: bool = True) -> Any:
    """A field holding the case study: ``CASE`` (or ``--case``) and ``--param NAME=VALUE`` overrides, resolved
    by :func:`resolve_case` when the command runs (a data-only case is refused there: it cannot simulate)."""
    return dataclasses.field(metadata={_META: {"case": True, "positional": positional}})


def field_args(cls: type) -> list[tuple[str, Arg]]:
    """``(field name, its Arg)`` of every field of an ``Inputs``/``Outputs`` class declared with :func:`arg`
    (a TypeError names a field declared otherwise: a field the command could not fill)."""
    out = []
    for f in dataclasses.fields(cls):
        if _META not in f.metadata:
            raise TypeError(f"{cls.__qualname__}.{f.name} is not declared with swarmkit.cli_steps.arg()")
        spec = f.metadata[_META]
        if spec.get("case"):
            out.append((f.name, Arg(("case" if spec["positional"] else "--case",), CASE_HELP, case=True)))
            continue
        flag = spec["flag"] or f.name
        required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        dest = f.name if not flag.startswith("-") else None
        out.append(
            (
                f.name,
                Arg((flag, *spec["aliases"]), spec["help"], dest=dest, required=required, **spec["kwargs"]),
            )
        )
    return out


@dataclasses.dataclass(frozen=True)
class Call:
    """What a command hands its step: the parsed arguments and the objects built from them."""

    args: argparse.Namespace
    settings: Any
    inputs: Any
    outputs: Any
    #: The ``extra`` arguments' values, by ``dest``.
    extra: dict[str, Any]
    #: Keyword arguments for the step's function (the ``keyword`` extras, ``on_progress``).
    kwargs: dict[str, Any]


@dataclasses.dataclass(frozen=True)
class StepCommand:
    """A step's sub-command (see the module's docstring): ``add_arguments(parser)`` and ``run(args)``, the
    two functions :mod:`swarmkit.cli` calls.

    Args:
        step: the step's function, called ``step(settings, inputs, outputs, **keywords)``.
        settings, inputs, outputs: the step's classes (None: the step has none of that kind).
        skip: Settings fields not offered as given (an ``extra`` restates them: an alias, a required seed).
        extra: arguments that are no field of those classes.
        call: instead of the call above, ``call(step, Call) -> result`` (a function of other arguments).
        report: the result as the line(s) to print, ``report(result, Call)``.
        progress: the job's progress record (``swarmkit.eta.record``): ``(unit, name(Call))``; the record's
            callback goes to the step as ``on_progress``.
        configure: more for the parser (an epilog listing the choices).
        check: ``check(args)`` before the settings are built: a SwarmkitError in the options' own words.
        cost: what one call costs, ``cost(CostCall) -> Work`` (None: unknown), in :data:`COST_UNITS`.
        makes: the datasets one call writes, ``makes(CostCall) -> {folder: Data}``, for the costs of the
            steps that read them.
    """

    step: Callable[..., Any]
    settings: type | None = None
    inputs: type | None = None
    outputs: type | None = None
    skip: tuple[str, ...] = ()
    extra: tuple[Arg, ...] = ()
    call: Callable[[Callable[..., Any], Call], Any] | None = None
    report: Callable[[Any, Call], str | Iterable[str] | None] | None = None
    progress: tuple[str, Callable[[Call], str]] | None = None
    configure: Callable[[argparse.ArgumentParser], None] | None = None
    check: Callable[[argparse.Namespace], None] | None = None
    cost: Callable[[CostCall], Work | None] | None = None
    makes: Callable[[CostCall], dict[str, Data]] | None = None

    def parse(self, argv: Sequence[str]) -> tuple[argparse.Namespace, Any]:
        """``(args, settings)`` of the command line ``argv`` (the words after the sub-command), without
        running anything or resolving the case (a SwarmkitError when it does not parse)."""
        from swarmkit.errors import SwarmkitError
        from swarmkit.settings import settings_from_args

        class Parser(argparse.ArgumentParser):
            def error(self, message: str) -> Any:  # not argparse's exit with the usage on stderr
                raise SwarmkitError(f"{' '.join(argv)}: does not parse ({message})")

        parser = Parser(add_help=False)
        self.add_arguments(parser)
        args = parser.parse_args(list(argv))
        settings = None if self.settings is None else settings_from_args(self.settings, args)
        return args, settings

    def _fields(self, cls: type | None) -> list[tuple[str, Arg]]:
        return [] if cls is None else field_args(cls)

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        from swarmkit.settings import add_settings_arguments

        if self.configure is not None:
            self.configure(parser)
        for a in self.extra:  # a case taken as such comes first, as an Inputs' case does
            if a.case:
                a.add_to(parser)
        for _, a in self._fields(self.inputs):
            a.add_to(parser)
        if self.settings is not None:
            add_settings_arguments(parser, self.settings, skip=self.skip)
        for _, a in self._fields(self.outputs):
            a.add_to(parser)
        for a in self.extra:
            if not a.case:
                a.add_to(parser)

    def _build(self, cls: type | None, args: argparse.Namespace) -> Any:
        if cls is None:
            return None
        values = {name: a.value(args) for name, a in self._fields(cls)}
        return cls(**{k: v for k, v in values.items() if v is not None})

    def run(self, args: argparse.Namespace) -> int:
        from swarmkit.settings import settings_from_args

        inputs = self._build(self.inputs, args)  # first: a case that cannot simulate fails before anything
        if self.check is not None:
            self.check(args)
        settings = None if self.settings is None else settings_from_args(self.settings, args)
        extra = {a.name(): a.value(args) for a in self.extra}
        kwargs = {a.name(): extra[a.name()] for a in self.extra if a.keyword}
        call = Call(args, settings, inputs, self._build(self.outputs, args), extra, kwargs)
        if self.progress is None:
            result = self._call(call)
        else:
            from swarmkit.eta.record import job_progress

            unit, name = self.progress
            with job_progress(args._name, name(call), unit, 0) as record:
                kwargs["on_progress"] = record.callback()
                result = self._call(call)
        lines = None if self.report is None else self.report(result, call)
        for line in [lines] if isinstance(lines, str) else lines or ():
            print(line)
        return 0

    def _call(self, c: Call) -> Any:
        if self.call is not None:
            return self.call(self.step, c)
        return self.step(c.settings, c.inputs, c.outputs, **c.kwargs)


#: The units a step's cost is declared in (``StepCommand.cost``), each priced per case by the calibration of
#: ``swarmkit estimate`` (:func:`swarmkit.eta.calibrate.rates_for`): what one unit is.
COST_UNITS = {
    "robot-step": "one robot for one step of a dataset's simulation (numba), with its log and tables",
    "pymunk robot-step": "one robot for one step under pymunk (one worker process)",
    "benchmark robot-step": "one robot for one step of a benchmark run (fitness and F_g(t) only)",
    "evolution robot-step": "one robot for one step of an evolution's evaluation (fitness only)",
    "hybrid robot-step": "one robot for one step of a model-based evaluation (with the models' counts)",
    "hybrid sample": "one sample of the hybrid's Model 1 pass",
    "hybrid generation": "one model-based generation's S_des, optimiser and Model 2 (fixed per generation)",
    "sample-epoch": "one logged instant of a training run for one epoch of Model 1",
    "curve sample": "one logged instant of a validation run for one learning-curve point",
    "ensemble sample-epoch": "one logged instant for one epoch of the ensemble's shared work",
    "member sample-epoch": "one logged instant for one epoch of one ensemble network",
    "written instant": "one logged instant of a run written again (combining shards)",
}
#: The start-ups a step's cost declares (``Work.start``): a job importing torch and the plots, or the engine.
START_UPS = ("light", "numba")


@dataclasses.dataclass(frozen=True)
class Data:
    """A dataset's size, as the step that writes it declares it (``StepCommand.makes``)."""

    runs: float
    #: logged instants (Model 1's samples) per run
    instants: float


@dataclasses.dataclass(frozen=True)
class Work:
    """What one call of a step does (``StepCommand.cost``): ``amounts`` of :data:`COST_UNITS`; ``growing``,
    more of them that grow as a population learns (an evolution's later generations: scaled by the growth
    measured for ``growth``, the variant); ``workers``: processes the wall time spreads over; ``start``: its
    start-up (:data:`START_UPS`)."""

    amounts: Mapping[str, float]
    growing: Mapping[str, float] = dataclasses.field(default_factory=dict)
    growth: str | None = None
    workers: int = 1
    start: str = "light"

    def units(self) -> set[str]:
        return set(self.amounts) | set(self.growing)


@dataclasses.dataclass(frozen=True)
class CostCall:
    """What a cost declaration reads: the call's parsed arguments and settings, and ``data(folder)``, the
    size of a dataset another step writes (None: unknown)."""

    args: argparse.Namespace
    settings: Any
    data: Callable[[str], Data | None]

    def case(self) -> Any:
        """The call's case study (its ``case`` argument), for the settings it leaves to the case."""
        return get_case(self.args.case)


def steps_of(duration: float) -> int:
    """Engine steps of a run of ``duration`` seconds."""
    from swarmkit.sim.layout import STEPS_PER_SECOND

    return round(float(duration) * STEPS_PER_SECOND)


def log_instants(duration: float) -> float:
    """Logged instants of a run of ``duration`` seconds (the engine logs every ``LOG_EVERY`` steps)."""
    from swarmkit.sim.layout import K

    return float(steps_of(duration) // K.LOG_EVERY)


def add_case_arguments(parser: argparse.ArgumentParser, *, positional: bool = True) -> None:
    """CASE (positional, or ``--case``) and repeatable ``--param name=value`` parameter overrides."""
    if positional:
        parser.add_argument("case", help=CASE_HELP)
    else:
        parser.add_argument("--case", required=True, help=CASE_HELP)
    parser.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a controller parameter of the case (repeatable), e.g. --param decision_period=41",
    )


def resolve_case(args: argparse.Namespace) -> Any:
    """The case named by ``args.case`` with ``args.param`` overrides applied.

    Every command that calls this simulates the case, so a data-only case (no controller) is refused here,
    before the command writes anything (``swarmkit.sim.case``)."""
    from swarmkit.cases import get_case
    from swarmkit.errors import SwarmkitError
    from swarmkit.sim.case import require_simulable

    case = require_simulable(get_case(args.case))
    overrides: dict[str, float] = {}
    for item in args.param or []:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise SwarmkitError(f"--param {item!r}: expected NAME=VALUE")
        try:
            overrides[name.strip()] = float(value)
        except ValueError:
            raise SwarmkitError(f"--param {item!r}: value {value!r} is not a number") from None
    return case.with_params(**overrides) if overrides else case


def get_case(name: str) -> Any:
    """The registered case study ``name`` (an ``arg(convert=...)``; data-only cases allowed)."""
    from swarmkit.cases import get_case as lookup

    return lookup(name)


#: ``--threads``, passed to the step's function as ``threads=``.
THREADS = Arg(("--threads",), "simulation threads (default: all cores)", type=int, keyword=True)
#: A case study that is no field (a step function that takes the case itself).
CASE = Arg(("case",), CASE_HELP, case=True)
CASE_OPTION = Arg(("--case",), CASE_HELP, case=True)
