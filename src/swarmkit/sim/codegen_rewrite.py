"""Rewriting one part of a behaviour (:mod:`swarmkit.sim.behaviour`) into engine code: the robot's view.

Every ``me.NAME`` of a part becomes the engine's array element of this robot (``me.timer`` ->
``_TIMER[_i]``), every ``params.NAME`` a packed parameter, ``run.NAME`` a run slot, ``me.uniform()`` a draw
from the run's generator, and what the part reads of its own module is bound under a private alias. The
tables below are the whole view, and the API reference (docs/behaviour-reference.md) is generated from them
(:mod:`swarmkit.sim.api_reference`). Why rewriting rather than an object with attributes: numba compiles
attribute access on a per-robot object to a structure copy or a reference count per access; a rewritten
element access is one load, and the author never sees the layout, which a later engine changes.

Errors in a part (a field read that is not declared, a write to an engine field, a parameter that does not
exist, the other agent's motion) are a :class:`BehaviourError` naming the function's file and line.
"""

from __future__ import annotations

import ast
import builtins
import difflib
import inspect
import textwrap
from dataclasses import dataclass, field
from typing import Any

from swarmkit.errors import SwarmkitError
from swarmkit.sim import behaviour as BH


class BehaviourError(SwarmkitError):
    """A part of a behaviour cannot be compiled: the message names its file and line."""


# --- the robot's view: name -> (resource, doc) -----------------------------------------------------------
#: What ``me.NAME`` reads (the engine's; read-only), with the resource array and its meaning (the API
#: reference, docs/behaviour-reference.md, is generated from these tables).
ENGINE_VIEW: dict[str, tuple[str, str]] = {
    "x": ("_X", "position x [m] at the start of the step"),
    "y": ("_Y", "position y [m] at the start of the step"),
    "heading": ("_PSI", "heading psi [rad] (not wrapped)"),
    "cos": ("_CS", "cos(heading) (oriented agents; kept in step with the heading)"),
    "sin": ("_SN", "sin(heading) (oriented agents)"),
    "vx": ("_VX", "velocity x [m/s] (the agent's state, not the command)"),
    "vy": ("_VY", "velocity y [m/s]"),
    "n_neighbours": ("_CNT", "neighbours closer than the sensing range (1.8 m, strict)"),
    "lattice_x": ("_LGX", "lattice term x, global frame [m/s] (paper § 4)"),
    "lattice_y": ("_LGY", "lattice term y, global frame [m/s]"),
    "sensed": ("_SENSED", "the OR of this step's ``pair`` results over the neighbours in range (0: none)"),
    "state": ("_ST", "local state of the robot's latest decision (-1 before the first)"),
    "timer": ("_TIMER", "decision timer: 1 on the step a timer decision is due, then 2, 3, ... period"),
}
#: ``me.NAME`` values that are no array element.
ENGINE_SCALARS: dict[str, str] = {
    "action": "the action in force (IDLE = -1: none, the robot was idle or a wall interrupted it); in act, "
    "the one before this decision",
    "held": "the motion held since the last decision, as the tuple a motion primitive returns",
    "held_vx": "particle: the held velocity's x [m/s]",
    "held_vy": "particle: the held velocity's y [m/s]",
    "held_speed": "oriented: the held forward speed [m/s]",
    "held_yaw_rate": "oriented: the held yaw rate [rad/s]",
    "index": "the robot's index in its run (0..n-1)",
    "step": "the step number (1 on the first step; 20 steps per second)",
    "n_states": "the case's number of local states",
    "n_actions": "the case's number of actions",
}
#: ``me.NAME(...)`` methods.
ME_METHODS: dict[str, str] = {
    "uniform": "uniform() -> float on [0, 1) from the run's generator",
    "normal": "normal() -> a standard normal draw",
    "randint": "randint(k) -> an integer uniform on 0..k-1",
    "decide": "decide(state, under) -> action (lower level, step only): count the transition from the "
    "previous decision's state to ``state`` under ``under`` (an action, or ENVIRONMENT), draw the next "
    "action from the policy row (bernoulli: 0 or IDLE) and make ``state`` the robot's",
    "restart_timer": "restart_timer() (lower level): the timer counts from 1 again (next step: 2)",
    "find_item": "find_item(radius) -> the lowest-indexed item within ``radius`` [m] not taken this step, "
    "or -1",
    "take_item": "take_item(f): take item f (it respawns uniformly in free space when the step ends)",
}
#: ``swarm.NAME`` in a fitness: arrays over the robots (index them: ``swarm.x[i]``) and values.
SWARM_VIEW: dict[str, str] = {
    "n": "the swarm size",
    "x": "positions x [m]",
    "y": "positions y [m]",
    "heading": "headings [rad]",
    "state": "local states of the latest decisions (-1 before the first)",
    "clusters": "clusters() -> connected clusters of the graph 'closer than 1.8 m'",
}
_PAIR_OTHER = ("x", "y", "heading", "cos", "sin", "vx", "vy", "state")
_F_ROWS = {"_X": 0, "_Y": 1, "_VX": 2, "_VY": 3, "_PSI": 4, "_CS": 5, "_SN": 6}
_HELD = {"particle": ("held_vx", "held_vy"), "oriented": ("held_speed", "held_yaw_rate")}


@dataclass
class Layout:
    """Where a behaviour's fields live in the engines' run arrays (only this module and the engines know)."""

    float_rows: dict[str, int]
    int_rows: dict[str, int]
    run_slots: dict[str, int]
    counter_slots: dict[str, int]
    param_index: dict[str, int]

    @classmethod
    def of(cls, b: BH.Behaviour) -> Layout:
        from swarmkit.sim import kernels as K

        floats = ["_held0", "_held1"] + [f for f, t in b.fields.items() if t == "float"]
        ints = ["_timer", "_action"] + [f for f, t in b.fields.items() if t == "int"]
        return cls(
            float_rows={f: K.F_FREE + k for k, f in enumerate(floats)},
            int_rows={f: K.I_FREE + k for k, f in enumerate(ints)},
            run_slots={f: k for k, f in enumerate(b.run_fields)},
            counter_slots={f: K.S_FREE + k for k, f in enumerate(b.counters)},
            param_index={p: k for k, p in enumerate(b.params)},
        )

    def resource(self, name: str) -> str:
        """The generated code's expression that makes resource ``name`` a local (hoisted per step call)."""
        if name in _F_ROWS:
            return f"F[{_F_ROWS[name]}]"
        fixed = {
            "_CNT": "n_nb",
            "_LGX": "lgx",
            "_LGY": "lgy",
            "_SENSED": "sensed",
            "_ST": "I[0]",
            "_MOVING": "I[1]",
            "_TIMER": f"I[{self.int_rows['_timer']}]",
            "_ACTION": f"I[{self.int_rows['_action']}]",
            "_H0": f"F[{self.float_rows['_held0']}]",
            "_H1": f"F[{self.float_rows['_held1']}]",
        }
        if name in fixed:
            return fixed[name]
        if name.startswith("_fld_"):
            f = name[5:]
            return f"F[{self.float_rows[f]}]" if f in self.float_rows else f"I[{self.int_rows[f]}]"
        return {
            "_RS": "RS",
            "_stats": "stats",
            "_rng": "rng",
            "_params": "params",
            "_policy": "policy",
            "_counts": "counts",
            "_rcounts": "rcounts",
            "_world": "world",
            "_stepno": "stepno",
            "_n": "n",
            "_F": "F",
            "_I": "I",
            "_parent": "parent",
            "_order": "order",
        }[name]


# --- rewriting one part -------------------------------------------------------------------------------------
@dataclass
class Part:
    """One rewritten part: its generated function's source, the resources it takes, what it binds."""

    name: str
    source: str
    args: list[str]
    bindings: dict[str, Any] = field(default_factory=dict)
    returns: bool = False


def _near(name: str, known: list[str]) -> str:
    close = difflib.get_close_matches(name, known, n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


class _Rewriter(ast.NodeTransformer):
    def __init__(self, b: BH.Behaviour, layout: Layout, part: str, fn: Any, tag: str):
        self.b, self.layout, self.part, self.fn, self.tag = b, layout, part, fn, tag
        code = fn.__code__
        self.file = code.co_filename
        self.line0 = code.co_firstlineno - 1
        self.where = f"{getattr(fn, '__module__', '?')}.{fn.__qualname__}"
        self.used: set[str] = set()
        self.bindings: dict[str, Any] = {}
        self.roles = set(BH.PARTS[part])
        self.locals: set[str] = set(BH.PARTS[part])
        self.returns = False

    def fail(self, node: ast.AST, message: str) -> BehaviourError:
        line = self.line0 + getattr(node, "lineno", 1)
        return BehaviourError(
            f"{self.file}:{line}: behaviour {self.b.name!r}, {self.part} ({self.where}): {message}"
        )

    def use(self, res: str) -> ast.expr:
        self.used.add(res)
        return ast.Name(id=res, ctx=ast.Load())

    # -- helpers building expressions
    def _elem(self, res: str, index: str, ctx: ast.expr_context) -> ast.expr:
        return ast.Subscript(value=self.use(res), slice=ast.Name(id=index, ctx=ast.Load()), ctx=ctx)

    def _call(self, helper: str, args: list[ast.expr]) -> ast.expr:
        self.used.add(helper)
        return ast.Call(func=ast.Name(id=helper, ctx=ast.Load()), args=args, keywords=[])

    # -- the robot
    def robot(self, node: ast.Attribute, who: str, ctx: ast.expr_context) -> ast.expr:
        name = node.attr
        index = "_i" if who == "me" else "_j"
        store = isinstance(ctx, ast.Store | ast.Del)
        own = name in self.b.fields
        engine = name in ENGINE_VIEW or name in ENGINE_SCALARS
        if who == "other" and not own and name not in _PAIR_OTHER:
            raise self.fail(
                node,
                f"other.{name} is not readable in pair; other has {', '.join(_PAIR_OTHER)} "
                "and the behaviour's own fields",
            )
        if store and (who == "other" or self.part == "pair"):
            raise self.fail(
                node,
                f"{who}.{name} is read-only in pair (sensing changes no state: return bits for me.sensed)",
            )
        if own:
            return self._elem(f"_fld_{name}", index, ctx)
        if engine and store:
            raise self.fail(
                node,
                f"me.{name} is the engine's and read-only: a behaviour moves the robot by "
                "returning a motion (velocity/forward/stand_still) and keeps its own state in "
                "fields={...}",
            )
        if self.part == "on_start" and name not in ("x", "y", "heading", "index"):
            raise self.fail(
                node,
                f"me.{name} is not known at t = 0; on_start reads me.x, me.y, me.heading, "
                "me.index and the robot's own fields",
            )
        if name in ENGINE_VIEW:
            res = ENGINE_VIEW[name][0]
            if res in ("_CNT", "_LGX", "_LGY", "_SENSED") and self.part == "pair":
                raise self.fail(node, f"me.{name} is the result of sensing, not known during it")
            return self._elem(res, index, ctx)
        if name == "action":
            if self.b.interrupt == "never":
                return self._elem("_ACTION", index, ctx)
            return ast.IfExp(
                test=ast.Compare(
                    left=self._elem("_MOVING", index, ast.Load()),
                    ops=[ast.NotEq()],
                    comparators=[ast.Constant(0)],
                ),
                body=self._elem("_ACTION", index, ast.Load()),
                orelse=ast.Constant(BH.IDLE),
            )
        held = _HELD[self.b.agent]
        if name == "held":
            return ast.Tuple(
                elts=[self._elem("_H0", index, ctx), self._elem("_H1", index, ctx)], ctx=ast.Load()
            )
        if name in held:
            return self._elem("_H0" if name == held[0] else "_H1", index, ctx)
        if name in ("held_vx", "held_vy", "held_speed", "held_yaw_rate"):
            raise self.fail(
                node, f"me.{name} is for the other agent; a {self.b.agent} agent holds {', '.join(held)}"
            )
        if name == "index":
            return ast.Name(id=index, ctx=ast.Load())
        if name == "step":
            return self.use("_stepno")
        if name in ("n_states", "n_actions"):
            shape = ast.Attribute(value=self.use("_policy"), attr="shape", ctx=ast.Load())
            return ast.Subscript(
                value=shape, slice=ast.Constant(1 if name == "n_states" else 2), ctx=ast.Load()
            )
        known = sorted([*self.b.fields, *ENGINE_VIEW, *ENGINE_SCALARS])
        raise self.fail(
            node,
            f"{who}.{name} is not a field of the robot{_near(name, known)}; declare the "
            f"behaviour's own fields with fields={{'{name}': float}} (known: {', '.join(known)})",
        )

    def method(self, node: ast.Call, attr: ast.Attribute) -> ast.expr:
        name = attr.attr
        args = [self.visit(a) for a in node.args]
        if node.keywords:
            raise self.fail(node, f"me.{name}(...) takes positional arguments only")
        lower = {"decide": 2, "restart_timer": 0}
        want = {"uniform": 0, "normal": 0, "randint": 1, "find_item": 1, "take_item": 1, **lower}
        if name not in want:
            raise self.fail(
                node,
                f"me.{name}() is no method of the robot{_near(name, list(want))} "
                f"(methods: {', '.join(want)})",
            )
        if len(args) != want[name]:
            raise self.fail(node, f"me.{name}() takes {want[name]} argument(s), not {len(args)}")
        if self.part == "pair":
            raise self.fail(
                node, f"me.{name}() is not allowed in pair (sensing draws nothing and changes nothing)"
            )
        if name in lower and self.part != "step":
            raise self.fail(node, f"me.{name}() is the lower level's: only a step part decides itself")
        if self.part == "on_start" and name not in ("uniform", "normal", "randint"):
            raise self.fail(node, f"me.{name}() is not available at t = 0")
        if name in ("find_item", "take_item") and self.b.items is None:
            raise self.fail(node, f"me.{name}() needs items: declare Behaviour(items=..., item_radius=...)")
        rng = self.use("_rng")
        i = ast.Name(id="_i", ctx=ast.Load())
        if name == "uniform":
            return self._call("_sk_uniform", [rng])
        if name == "normal":
            return self._call("_sk_normal", [rng])
        if name == "randint":
            return self._call("_sk_randint", [rng, args[0]])
        if name == "decide":
            res = [self.use(r) for r in ("_I", "_policy", "_counts", "_stats", "_rcounts")]
            return self._call("_sk_decide", [i, args[0], args[1], *res, rng])
        if name == "restart_timer":
            return self._call("_sk_restart", [self.use("_TIMER"), i])
        if name == "find_item":
            return self._call(
                "_sk_find_item",
                [
                    self._elem("_X", "_i", ast.Load()),
                    self._elem("_Y", "_i", ast.Load()),
                    args[0],
                    self.use("_world"),
                    self.use("_stepno"),
                ],
            )
        return self._call("_sk_take_item", [self.use("_world"), args[0], self.use("_stepno"), rng])

    def run_attr(self, node: ast.Attribute, ctx: ast.expr_context) -> ast.expr:
        name = node.attr
        if name in self.layout.run_slots:
            return ast.Subscript(
                value=self.use("_RS"), slice=ast.Constant(self.layout.run_slots[name]), ctx=ctx
            )
        if name in self.layout.counter_slots:
            if self.part in ("begin_run", "begin_step", "end_step"):
                raise self.fail(
                    node, f"run.{name} is a counter: robots count (in their parts), run hooks do not"
                )
            return ast.Subscript(
                value=self.use("_stats"), slice=ast.Constant(self.layout.counter_slots[name]), ctx=ctx
            )
        known = [*self.b.run_fields, *self.b.counters]
        raise self.fail(
            node,
            f"run.{name} is not declared{_near(name, known)}; declare run_fields=('{name}',) "
            f"or counters=('{name}',) (known: {', '.join(known) or 'none'})",
        )

    def param_attr(self, node: ast.Attribute, ctx: ast.expr_context) -> ast.expr:
        if not isinstance(ctx, ast.Load):
            raise self.fail(node, f"params.{node.attr} is read-only")
        if node.attr not in self.layout.param_index:
            known = list(self.layout.param_index)
            raise self.fail(
                node,
                f"params.{node.attr} is not a parameter of the behaviour{_near(node.attr, known)} "
                f"(params: {', '.join(known) or 'none'})",
            )
        return ast.Subscript(
            value=self.use("_params"), slice=ast.Constant(self.layout.param_index[node.attr]), ctx=ctx
        )

    def swarm_attr(self, node: ast.Attribute, index: ast.expr | None) -> ast.expr:
        name = node.attr
        if name == "n":
            if index is not None:
                raise self.fail(node, "swarm.n is a number, not an array")
            return self.use("_n")
        rows = {"x": ("_F", 0), "y": ("_F", 1), "heading": ("_F", 4), "state": ("_I", 0)}
        if name in self.b.fields:
            lay = self.layout
            rows[name] = (
                ("_F", lay.float_rows[name]) if name in lay.float_rows else ("_I", lay.int_rows[name])
            )
        if name not in rows:
            known = sorted([*SWARM_VIEW, *self.b.fields])
            raise self.fail(
                node, f"swarm.{name} is not readable{_near(name, known)} (known: {', '.join(known)})"
            )
        arr, row = rows[name]
        if index is None:  # the whole row, the swarm's robots only
            sl = ast.Tuple(elts=[ast.Constant(row), ast.Slice(upper=self.use("_n"))], ctx=ast.Load())
        else:
            sl = ast.Tuple(elts=[ast.Constant(row), index], ctx=ast.Load())
        return ast.Subscript(value=self.use(arr), slice=sl, ctx=ast.Load())

    # -- the visitor
    def visit_Attribute(self, node: ast.Attribute) -> ast.AST:
        base = node.value
        if isinstance(base, ast.Name) and base.id in self.roles:
            who = base.id
            if who in ("me", "other"):
                return self.robot(node, who, node.ctx)
            if who == "run":
                return self.run_attr(node, node.ctx)
            if who == "params":
                return self.param_attr(node, node.ctx)
            if who == "swarm":
                if not isinstance(node.ctx, ast.Load):
                    raise self.fail(node, "swarm is read-only in a fitness")
                return self.swarm_attr(node, None)
            raise self.fail(node, f"{who} is a number; it has no attribute {node.attr!r}")
        return self.generic_visit(node)

    def visit_Subscript(self, node: ast.Subscript) -> ast.AST:
        v = node.value
        if isinstance(v, ast.Attribute) and isinstance(v.value, ast.Name) and v.value.id == "swarm":
            if not isinstance(node.ctx, ast.Load):
                raise self.fail(node, "swarm is read-only in a fitness")
            return self.swarm_attr(v, self.visit(node.slice))
        return self.generic_visit(node)

    def visit_Call(self, node: ast.Call) -> ast.AST:
        f = node.func
        if isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name) and f.value.id in ("me", "other"):
            if f.value.id == "other":
                raise self.fail(node, "other has no methods")
            return self.method(node, f)
        if isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name) and f.value.id == "swarm":
            if f.attr != "clusters" or node.args:
                raise self.fail(node, f"swarm.{f.attr}() is no method of the swarm (methods: clusters())")
            args = [self.use(r) for r in ("_F", "_n", "_parent", "_order")]
            return self._call("_sk_clusters", args)
        self._check_motion(node)
        return self.generic_visit(node)

    def _check_motion(self, node: ast.Call) -> None:
        target = self._resolve(node.func)
        if target is None:
            return
        own = BH.MOTIONS[self.b.agent]
        other = [m for m in (BH.velocity, BH.forward) if m not in own]
        if target in other:
            raise self.fail(
                node,
                f"{target.__name__}() is the other agent's motion; a {self.b.agent} agent "
                f"moves with {' or '.join(m.__name__ + '()' for m in own)}",
            )

    def _resolve(self, f: ast.expr) -> Any:
        g = self.fn.__globals__
        if isinstance(f, ast.Name):
            return g.get(f.id)
        if isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name):
            return getattr(g.get(f.value.id), f.attr, None)
        return None

    def visit_Return(self, node: ast.Return) -> ast.AST:
        if node.value is not None:
            self.returns = True
        return self.generic_visit(node)

    def visit_Name(self, node: ast.Name) -> ast.AST:
        name = node.id
        if (
            name in self.roles
            and isinstance(node.ctx, ast.Load)
            and name in ("me", "other", "run", "params", "swarm")
        ):
            raise self.fail(
                node, f"{name} can only be used as {name}.NAME (it is the engine's view, not a value)"
            )
        if isinstance(node.ctx, ast.Load) and name not in self.locals:
            g = self.fn.__globals__
            if name in g:
                alias = f"_g{self.tag}_{name}"
                self.bindings[alias] = g[name]
                return ast.copy_location(ast.Name(id=alias, ctx=ast.Load()), node)
            if not hasattr(builtins, name):
                raise self.fail(node, f"name {name!r} is not defined")
        return node


def _assigned_names(tree: ast.FunctionDef) -> set[str]:
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store | ast.Del):
            out.add(node.id)
    return out


def rewrite(b: BH.Behaviour, layout: Layout, part: str, fn: Any, tag: str) -> Part:
    """The generated function of ``part`` (named ``_part_<part>``): ``_i`` (and ``_j`` for pair), its value
    arguments, then the resources it uses."""
    try:
        src = textwrap.dedent(inspect.getsource(fn))
    except (OSError, TypeError):
        raise SwarmkitError(
            f"behaviour {b.name!r}: the source of {part} cannot be read; define it in a file"
        ) from None
    tree = ast.parse(src)
    fdef = tree.body[0]
    if not isinstance(fdef, ast.FunctionDef):
        raise SwarmkitError(f"behaviour {b.name!r}: {part} must be a def function (not a lambda)")
    rw = _Rewriter(b, layout, part, fn, tag)
    rw.locals |= _assigned_names(fdef)
    new_body = [rw.visit(stmt) for stmt in fdef.body]
    values = [a for a in BH.PARTS[part] if a in ("action", "dx", "dy")]
    idx = {"pair": ["_i", "_j"], "begin_run": [], "begin_step": [], "end_step": [], "fitness": []}.get(
        part, ["_i"]
    )
    helpers = sorted(r for r in rw.used if r.startswith("_sk_"))
    resources = sorted(r for r in rw.used if not r.startswith("_sk_"))
    args = idx + values + resources
    fdef.name = f"_part_{part}"
    fdef.decorator_list = []
    fdef.args = ast.arguments(
        posonlyargs=[], args=[ast.arg(arg=a) for a in args], kwonlyargs=[], kw_defaults=[], defaults=[]
    )
    fdef.body = new_body
    fdef.returns = None
    ast.fix_missing_locations(fdef)
    text = "@_nb.njit(inline='always', cache=True, error_model='numpy')\n" + ast.unparse(fdef) + "\n"
    del helpers  # the generated module imports every helper (codegen_helpers.EXPORTS)
    return Part(part, text, args[len(idx) + len(values) :], dict(rw.bindings), rw.returns)
