"""The generated loop over a behaviour's robots (:mod:`swarmkit.sim.codegen`): the source text of the
engines' ``control``, ``init``, run hooks and ``pair`` around the rewritten parts.

The loop owns what a behaviour's author does not write: when a robot decides (its state changed, or its
timer fired), the transition count under the action in force (the environment's when the robot was idle or
a wall interrupted it: ``Behaviour.interrupt``), the draw from the policy row, the timers, the held motion,
the wall probes (``Behaviour.walls``: the original's wall_avoidance_bounce and wall_avoidance_turn) and the
lattice term. Its arithmetic and draw order are the hand-written controllers' of before, so the paper's
datasets are byte-identical (scripts/same-science.sh).
"""

from __future__ import annotations

import textwrap

from swarmkit.sim import behaviour as BH
from swarmkit.sim.codegen_rewrite import Layout, Part


def _call(p: Part, idx: str, values: str = "") -> str:
    args = [idx] if idx else []
    if values:
        args.append(values)
    return f"_part_{p.name}({', '.join(args + p.args)})"


def _hoist(layout: Layout, parts: list[Part], extra: tuple[str, ...] = ()) -> list[str]:
    need = sorted({r for p in parts for r in p.args} | set(extra))
    direct = {
        "_RS",
        "_stats",
        "_rng",
        "_params",
        "_policy",
        "_counts",
        "_rcounts",
        "_world",
        "_stepno",
        "_n",
        "_F",
        "_I",
        "_parent",
        "_order",
    }
    return [f"{r} = {layout.resource(r)}" for r in need if r not in direct or layout.resource(r) != r]


def _motion_check(code: int) -> str:
    return (
        f"if not (_math.isfinite(_m0) and _math.isfinite(_m1)):\n"
        f"    stats[_K.S_MOTION] = {code}\n    _m0 = 0.0\n    _m1 = 0.0\n"
    )


def _indent(text: str, n: int) -> str:
    return textwrap.indent(text, " " * n)


PART_CODES = {"act": 1, "move": 2, "step": 3, "on_start": 4}


def _control(b: BH.Behaviour, lay: Layout, parts: dict[str, Part]) -> str:
    """The generated ``control`` (the engines' signature, :data:`swarmkit.sim.controller.SIGNATURES`)."""
    P = parts
    per_robot = [p for k, p in P.items() if k in ("local_state", "act", "move", "step")]
    extra = ["_TIMER", "_ACTION", "_MOVING", "_ST", "_H0", "_H1", "_X", "_Y"]
    if b.agent == "oriented":
        extra += ["_CS", "_SN"]
    if b.lattice:
        extra += ["_LGX", "_LGY"]
    head = _hoist(lay, per_robot, tuple(extra))
    if b.decision_period is not None:
        head.append(f"_period = int(params[{lay.param_index[b.decision_period]}])")
    head += [
        "_env = policy.shape[2]",
        "_walls = world.walls",
        "_n_walls = world.n_walls",
        "_cidx = world.cidx",
    ]
    body = []
    if b.agent == "oriented":
        body += ["_c = _CS[_i]", "_s = _SN[_i]"]
    body += ["_x = _X[_i]", "_y = _Y[_i]"]
    if b.step is not None:
        body += ["_m0, _m1 = " + _call(P["step"], "_i")]
        body += _motion_check(PART_CODES["step"]).splitlines()
        body += ["_H0[_i] = _m0", "_H1[_i] = _m1"]
        if b.decision_period is not None:
            body += ["_TIMER[_i] = _K.timer_advance(_TIMER[_i], _period)"]
    else:
        body += ["_st = " + _call(P["local_state"], "_i")]
        fires = "_t == 1" if b.decision_period is not None else "False"
        body += ["_t = _TIMER[_i]", f"if _st != _ST[_i] or {fires}:"]
        dec = []
        if b.interrupt == "never":
            dec += ["_af = _ACTION[_i]", "if _af < 0:", "    _af = _env"]
        else:
            dec += ["_af = _ACTION[_i] if _MOVING[_i] != 0 else _env"]
        dec += [
            "_K.transition(_i, _st, _af, I, counts, stats, rcounts)",
            "_a = _sk_draw(rng, policy, _i, _st)",
            "_m0, _m1 = " + _call(P["act"], "_i", "_a"),
        ]
        dec += _motion_check(PART_CODES["act"]).splitlines()
        dec += ["_H0[_i] = _m0", "_H1[_i] = _m1", "_ACTION[_i] = _a"]
        if b.interrupt != "never":
            dec += ["_MOVING[_i] = 1 if _a >= 0 else 0"]
        body += ["    " + line for line in dec]
        if "move" in P:  # most steps keep the held motion: check and store only a change (NaN is one)
            body += ["_m0, _m1 = " + _call(P["move"], "_i"), "if _m0 != _H0[_i] or _m1 != _H1[_i]:"]
            body += ["    " + line for line in _motion_check(PART_CODES["move"]).splitlines()]
            body += ["    _H0[_i] = _m0", "    _H1[_i] = _m1"]
        if b.decision_period is not None:
            body += ["_TIMER[_i] = _K.timer_advance(_t, _period)"]
        if b.interrupt == "one_step":
            body += ["_MOVING[_i] = 1 if _ACTION[_i] >= 0 else 0"]
    body += _motion_out(b)
    text = (
        "@_nb.njit(inline='always', cache=True, error_model='numpy')\n"
        "def control(n, stepno, X, Y, cs, sn, n_nb, lgx, lgy, sensed, cell, F, I, RS, acc, params, policy, "
        "counts, stats, rng, rcounts, world, ref):\n"
    )
    text += _indent("\n".join(head), 4) + "\n    for _i in range(n):\n" + _indent("\n".join(body), 8) + "\n"
    return text


def _motion_out(b: BH.Behaviour) -> list[str]:
    """The held motion, the walls and the lattice into this step's reference ``ref[:, i]``."""
    out = []
    if b.agent == "particle":
        out += ["_vx = _H0[_i]", "_vy = _H1[_i]"]
        if b.walls == "bounce":
            # the probe only where the robot's cell lists a wall (or it is outside the grid): elsewhere it
            # cannot hit, and its square root and divisions were most of a step's controller
            out += [
                "_a0 = cell[0, _i]",
                "if _a0 < 0 or cell[1, _i] > _a0:",
                "    _mag = _math.sqrt(_vx * _vx + _vy * _vy)",
                "    if _mag > 0.0:",
                "        _ex = _K.BOUNCE_PROBE * _vx / _mag",
                "        _ey = _K.BOUNCE_PROBE * _vy / _mag",
                "    else:",
                "        _ex = _K.BOUNCE_PROBE",
                "        _ey = 0.0",
                "    _hit = False",
                "    if _a0 < 0:",
                "        _hit = _hits(_x, _y, _x + _ex, _y + _ey, _walls, _n_walls)",
                "    else:  # the probe (1.8 m) is shorter than the cell list's reach: the list is exact",
                "        for _kw in range(_a0, cell[1, _i]):",
                "            _wk = _cidx[_kw]",
                "            if _cross(_x, _y, _x + _ex, _y + _ey, _walls[_wk, 0], _walls[_wk, 1], "
                "_walls[_wk, 2], _walls[_wk, 3]):",
                "                _hit = True",
                "                break",
                "    if _hit:",
                "        _theta = _K.TWO_PI * _sk_uniform(rng)",
                "        _vx = _mag * _math.cos(_theta)",
                "        _vy = _mag * _math.sin(_theta)",
                "        _H0[_i] = _vx",
                "        _H1[_i] = _vy",
                "        _MOVING[_i] = 0",
            ]
        if b.lattice:
            out += ["ref[0, _i] = _LGX[_i] + _vx", "ref[1, _i] = _LGY[_i] + _vy"]
        else:
            out += ["ref[0, _i] = _vx", "ref[1, _i] = _vy"]
        return out
    if b.lattice:
        out += ["_v = _H0[_i] + (_c * _LGX[_i] + _s * _LGY[_i])"]
        out += ["_w = _H1[_i] + (_c * _LGY[_i] - _s * _LGX[_i])" if b.lattice is True else "_w = _H1[_i]"]
    else:
        out += ["_v = _H0[_i]", "_w = _H1[_i]"]
    if b.walls == "turn":
        out += [
            "_a0 = cell[0, _i]",
            "_a1 = cell[1, _i]",
            "if _a0 < 0 or _a1 > _a0:",
            "    _rt = _K.TURN_PROBE * _K.SQRT_HALF",
            "    _lx1 = _x + _rt * (_c - _s)",
            "    _ly1 = _y + _rt * (_s + _c)",
            "    _lx2 = _x + _rt * (_c + _s)",
            "    _ly2 = _y + _rt * (_s - _c)",
            "    _hit = False",
            "    if _a0 < 0:",
            "        _hit = _hits(_x, _y, _lx1, _ly1, _walls, _n_walls) or _hits("
            "_x, _y, _lx2, _ly2, _walls, _n_walls)",
            "    else:",
            "        for _kw in range(_a0, _a1):",
            "            _wk = _cidx[_kw]",
            "            _wx0 = _walls[_wk, 0]",
            "            _wy0 = _walls[_wk, 1]",
            "            _wx1 = _walls[_wk, 2]",
            "            _wy1 = _walls[_wk, 3]",
            "            if _cross(_x, _y, _lx1, _ly1, _wx0, _wy0, _wx1, _wy1) or _cross(",
            "                _x, _y, _lx2, _ly2, _wx0, _wy0, _wx1, _wy1",
            "            ):",
            "                _hit = True",
            "                break",
            "    if _hit:",
            "        _v = 0.0",
            "        _w = _K.TURN_RATE",
        ]
    out += ["ref[0, _i] = _v", "ref[1, _i] = _w"]
    return out


def _init(b: BH.Behaviour, lay: Layout, parts: dict[str, Part]) -> str:
    P = parts
    used = [P[k] for k in ("on_start", "begin_run") if k in P]
    head = _hoist(lay, used, ("_TIMER", "_H0", "_H1"))
    body: list[str] = []
    if b.decision_period is not None:
        head.append(f"_period = int(params[{lay.param_index[b.decision_period]}])")
        if b.random_phase is True:
            body.append("_TIMER[_i] = _sk_randint(rng, _period)")
        elif isinstance(b.random_phase, str):
            head.append(f"_random = params[{lay.param_index[b.random_phase]}] != 0.0")
            body.append("_TIMER[_i] = _sk_randint(rng, _period) if _random else 0")
    if "on_start" in P:
        call = _call(P["on_start"], "_i")
        if P["on_start"].returns:  # the motion held until the first decision
            body += [f"_H0[_i], _H1[_i] = {call}"]
        else:
            body.append(call)
    text = "@_nb.njit(cache=True, error_model='numpy')\ndef init(n, params, F, I, RS, rng):\n"
    text += _indent("\n".join(head), 4) + "\n"
    if body:
        text += "    for _i in range(n):\n" + _indent("\n".join(body), 8) + "\n"
    if "begin_run" in P:
        text += "    " + _call(P["begin_run"], "") + "\n"
    return text


def _hook(name: str, part: Part | None, lay: Layout) -> str:
    if part is None:
        return ""
    head = _hoist(lay, [part])
    text = f"@_nb.njit(inline='always', cache=True, error_model='numpy')\ndef {name}(RS, acc, params):\n"
    return text + _indent("\n".join(head + [_call(part, "")]), 4) + "\n"


def _pair(part: Part | None, lay: Layout) -> str:
    if part is None:
        return ""
    head = []
    for r in part.args:  # per pair: the rows (F/I views) are cheap, the arrays are the loop's
        if r == "_CS":
            head.append("_CS = cs")
        elif r == "_SN":
            head.append("_SN = sn")
        else:
            head.append(f"{r} = {lay.resource(r)}")
    text = (
        "@_nb.njit(inline='always', cache=True, error_model='numpy')\n"
        "def pair(i, j, dx, dy, cs, sn, sensed, F, I, params):\n"
    )
    rest = "".join(", " + a for a in part.args)
    calls = [f"sensed[i] |= _part_pair(i, j, dx, dy{rest})", f"sensed[j] |= _part_pair(j, i, -dx, -dy{rest})"]
    return text + _indent("\n".join(head + calls), 4) + "\n"
