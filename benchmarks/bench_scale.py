"""Exact world value functions at scale: the layered solver against what a user would pick instead.

On the same instances (Section 4's grid world, all goals desirable, the default
penalty) and side by side in one run, each method solves the world value
function ``V-bar*(s, g)`` of every joint goal:

* ``layered``   ours, exact (``fastsolve.solve_wvf_layered``: layers, Theorems 6-7, label setting, numba);
* ``layered-f`` ours in float64;
* ``plain``     our reference solver (``solve_wvf(method="plain")``, exact, full Q-bar);
* ``numpy-vi``  plain numpy value iteration in float64 over the ``(S, G, A)`` reward table (twenty lines below);
* ``storm-exact`` Storm's exact engine (stormpy, rationals), one MDP per joint goal;
* ``storm-float`` Storm's faster float min-max method on this instance (topological and value iteration
  are timed, the best kept);
* ``mdptoolbox`` mdptoolbox-hiive's ``ValueIteration`` (gamma = 1, its stopping rule), one MDP per joint goal.

Storm minimises a non-negative expected cost, and with mixed-sign costs it
returns wrong values without an error; the rewards here mix signs (step costs
< 0, terminal rewards > 0), so the script passes the *potential-shifted* cost
``c(s, a) = -R-bar(s, g, a) + M * (number of agents terminating on (s, a))``
with ``M`` the largest terminal reward, which is >= 0 on these worlds and gives
``V-bar*(s, g) = M * (live agents in s) - C*(s, g)`` exactly (potential shaping).
Building Storm's and mdptoolbox's models (from our tables) is not timed; for
large instances they solve a sample of joint goals and the time is scaled to
all of them (marked ``*``).

Every method runs in its own subprocess (so that its peak resident memory is
its own); times are in-process wall clock of the solve only (world building
reported separately).  Each peer's values are compared with ours: exact
methods must agree exactly, float ones within a relative 1e-6.  Each round
runs all methods once, interleaved; the median of ``--repeat`` rounds is
reported (the machine is shared).

Usage::

    python benchmarks/bench_scale.py                 # --quick: two small instances, 1 round
    python benchmarks/bench_scale.py --full --repeat 3 --markdown benchmarks/RESULTS.md [--overwrite]
    python benchmarks/bench_scale.py --scaling --markdown benchmarks/RESULTS.md --overwrite  # its section only
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
#: name -> (n agents, width, height, goals)
INSTANCES = {
    "2x5x5/4": (2, 5, 5, 4),
    "2x7x7/8": (2, 7, 7, 8),
    "2x10x10/8": (2, 10, 10, 8),
    "3x4x4/4": (3, 4, 4, 4),
    "3x5x5/4": (3, 5, 5, 4),
    "4x3x3/4": (4, 3, 3, 4),
}
#: run only when named (--instances) or by --scaling: the world's own tables need several GiB
LARGE = {"4x4x3/4": (4, 4, 3, 4)}
#: the --scaling sweep: |S| grows with the grid, |G| with the goals, n from 2 to 4 (layered solver only)
SCALING = {
    "2x7x7/4": (2, 7, 7, 4), "2x7x7/6": (2, 7, 7, 6), "3x6x6/4": (3, 6, 6, 4), "3x5x5/5": (3, 5, 5, 5),
    "3x7x7/4": (3, 7, 7, 4), "3x9x9/4": (3, 9, 9, 4), "4x4x4/4": (4, 4, 4, 4),
    # the largest measured within 8 GiB (issue 13): run only when named
    "3x10x10/4": (3, 10, 10, 4), "3x11x11/4": (3, 11, 11, 4), "4x5x4/4": (4, 5, 4, 4), "4x5x5/4": (4, 5, 5, 4),
    # the largest predicted within 16 GiB: run only when named
    "4x6x5/4": (4, 6, 5, 4), "3x12x12/4": (3, 12, 12, 4), "3x13x12/4": (3, 13, 12, 4),
}
SCALING_NAMES = ("2x5x5/4", "2x7x7/4", "2x7x7/6", "2x7x7/8", "2x10x10/8", "3x4x4/4", "3x5x5/4", "3x5x5/5",
                 "3x6x6/4", "3x7x7/4", "3x9x9/4", "4x3x3/4", "4x4x3/4", "4x4x4/4")
#: the memory budgets the scaling section reports the largest instance for (measured below the cap, else
#: extrapolated and marked so)
TARGET_GIB = (8, 16, 24)
#: solve budget (GiB) of the instances measured against more than the solver's default 8 GiB budget
MEMORY_BUDGET_GIB = {"4x6x5/4": 16, "3x12x12/4": 16, "3x13x12/4": 16}
#: joint-state limit of the instances with more than the grid builder's default of 2,000,000 joint states
MAX_JOINT_STATES = {"3x12x12/4": 5_000_000, "3x13x12/4": 5_000_000}
INSTANCES.update(LARGE)
INSTANCES.update(SCALING)
#: goal-drawing seed per instance (0 unless the seed-0 goals leave some joint state unable to terminate)
SEEDS = {"4x3x3/4": 1}
QUICK = ("2x5x5/4", "2x7x7/8")
METHODS = ("layered", "layered-f", "plain", "numpy-vi", "storm-exact", "storm-float", "mdptoolbox")
EXACT = {"layered", "plain", "storm-exact"}
#: largest |S| * |G| * |A| a full-table method is run on (beyond it the cell says "skipped")
FULL_TABLE_LIMIT = 400_000_000
#: joint goals the per-goal peers (Storm, mdptoolbox) solve at most; more are extrapolated
PEER_GOALS = 8
SEED = 0


def _import_package():
    try:
        import golemm_verify  # noqa: F401
    except ImportError:
        sys.path.insert(0, str(REPO))


def _rss_mib() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def build(name: str):
    from golemm_verify.core.diameter import default_penalty
    from golemm_verify.core.worlds import grid_task, grid_world

    n, width, height, goals = INSTANCES[name]
    world = grid_world(width=width, height=height, goals=goals, n_agents=n, seed=SEEDS.get(name, SEED),
                       **({"max_joint_states": MAX_JOINT_STATES[name]} if name in MAX_JOINT_STATES else {}))
    task = grid_task(world, (1 << goals) - 1)
    return world, task, default_penalty(world, task)


# ====================================================================== peers
def numpy_vi(reward, next_state, done):
    """Plain value iteration in numpy, float64, from -inf until nothing changes (the naive reference)."""
    import numpy as np

    v = np.full(reward.shape[:2], -np.inf)
    v[done] = 0.0
    while True:
        q = reward + v[next_state].transpose(0, 2, 1)  # (S, G, A)
        new = q.max(axis=2)
        new[done] = 0.0
        if np.array_equal(new, v):
            return v
        v = new


def _peer_goals(world) -> list[int]:
    import numpy as np

    k = min(PEER_GOALS, world.n_joint_goals)
    return sorted(set(np.linspace(0, world.n_joint_goals - 1, k).round().astype(int).tolist()))


def _goal_tables(world, task, penalty, g):
    """(reward numerators (S, A), denominator, terminating agents (S, A)) of joint goal ``g``, from our tables."""
    import numpy as np

    from golemm_verify.core.fastsolve.solver import scaled_rewards

    rw = scaled_rewards(world, task, penalty)
    digits = world.joint_goals[g]
    bg = np.asarray(world.reward_numerator, dtype=np.int64) * rw.scale
    term_at = world.terminates_at
    live = ~world.terminated
    reward = np.zeros((world.n_states, world.n_actions), dtype=np.int64)
    for i in range(world.n_agents):
        k = term_at[:, :, i]
        part = np.where(k >= 0, np.where(k == digits[i], rw.goal_reward[i, np.maximum(k, 0)], rw.penalty), bg[:, :, i])
        reward += np.where(live[:, i][:, None], part, 0)
    return reward, rw.denominator, (term_at >= 0).sum(axis=2)


def storm_solve(world, task, penalty, goals, exact: bool):
    """Storm on the potential-shifted non-negative cost, one DRN model per joint goal; returns (V, seconds, method)."""
    import numpy as np
    import stormpy
    import stormpy.environments as envs

    from golemm_verify.core.fastsolve.solver import scaled_rewards

    rw = scaled_rewards(world, task, penalty)
    shift = int(max(0, rw.goal_reward.max()))  # M, as a numerator over rw.denominator
    live = (~world.terminated).sum(axis=1)
    done = world.all_terminated
    methods = [None] if exact else ["TOPOLOGICAL", "VALUE_ITERATION"]  # with policy iteration and optimistic
    # value iteration added, the float worker on 2x7x7/8 had not finished after 7 minutes
    best = None
    for method in methods:
        values = np.empty((world.n_states, len(goals)), dtype=np.int64 if exact else np.float64)
        total = 0.0
        for j, g in enumerate(goals):
            reward, den, n_term = _goal_tables(world, task, penalty, g)
            cost = -reward + shift * n_term
            if (cost[~done] < 0).any():
                raise RuntimeError("the shifted cost is negative: Storm's minimisation would be wrong")
            path = _write_drn(world, cost, den, exact)
            model = stormpy.build_model_from_drn[stormpy.Rational if exact else float](path)
            os.unlink(path)
            prop = stormpy.parse_properties('R{"cost"}min=? [F "done"]')[0]
            if exact:
                env = envs.exact()
            else:
                env = envs.Environment()
                env.solver().min_max().method = getattr(envs.MinMaxMethod, method)
                env.solver().min_max().precision = stormpy.Rational("1/10000000000")
            t0 = time.perf_counter()
            result = stormpy.model_checking(model, prop, environment=env)
            total += time.perf_counter() - t0
            if exact:
                values[:, j] = _exact_numerators(result, world, shift, live, den)
            else:
                c = np.array([float(result.get_value(s)) for s in range(world.n_states)])
                values[:, j] = shift * live / den - c
        if best is None or total < best[1]:
            best = (values, total, method or "exact")
    return best


def _exact_numerators(result, world, shift, live, den):
    """Numerators over ``den`` of ``M * live - C*`` from Storm's rationals (exact; refused if not integral)."""
    from fractions import Fraction

    import numpy as np

    out = np.empty(world.n_states, dtype=np.int64)
    for s in range(world.n_states):
        v = (Fraction(int(shift * live[s]), den) - Fraction(str(result.get_value(s)))) * den
        if v.denominator != 1:
            raise RuntimeError(f"Storm's exact value at state {s} is not a multiple of 1/{den}: {v / den}")
        out[s] = int(v)
    return out


def _write_drn(world, cost, den, exact: bool) -> str:
    """A DRN file (Storm's explicit format) of the deterministic MDP with action costs ``cost / den``."""
    done = world.all_terminated
    lines = ["@type: MDP", "@parameters", "", "@reward_models", "cost", "@nr_states", str(world.n_states),
             "@nr_choices", str(int(world.n_actions * (~done).sum() + done.sum())), "@model"]
    nxt = world.next_state
    for s in range(world.n_states):
        lines.append(f"state {s} [0]" + (" done" if done[s] else ""))
        if done[s]:
            lines.append("\taction 0 [0]")
            lines.append(f"\t\t{s} : 1")
            continue
        for a in range(world.n_actions):
            c = int(cost[s, a])
            value = (f"{c}/{den}" if den != 1 else str(c)) if exact else repr(c / den)
            lines.append(f"\taction {a} [{value}]")
            lines.append(f"\t\t{int(nxt[s, a])} : 1")
    fd, path = tempfile.mkstemp(suffix=".drn")
    with os.fdopen(fd, "w") as f:
        f.write("\n".join(lines) + "\n")
    return path


def mdptoolbox_solve(world, task, penalty, goals):
    """mdptoolbox-hiive value iteration (gamma = 1, its span stopping rule with epsilon 1e-12), per joint goal.

    Started from 0 at the all-terminated states and -10**6 elsewhere (from 0 everywhere it stops at wrong
    values: the span of V - V_prev can vanish before the values do), at most |S| + 2 iterations.
    """
    import warnings

    import numpy as np
    import scipy.sparse as sp
    from hiive.mdptoolbox.mdp import ValueIteration

    n_s = world.n_states
    rows = np.arange(n_s)
    transitions = [sp.csr_matrix((np.ones(n_s), (rows, world.next_state[:, a])), shape=(n_s, n_s))
                   for a in range(world.n_actions)]
    values, total = np.empty((n_s, len(goals))), 0.0
    start = np.where(world.all_terminated, 0.0, -1e6)
    for j, g in enumerate(goals):
        reward, den, _ = _goal_tables(world, task, penalty, g)
        r = reward / den
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            vi = ValueIteration(transitions, r, 1.0, epsilon=1e-12, max_iter=n_s + 2, initial_value=start.tolist(),
                                skip_check=True)
            vi.run()
        total += time.perf_counter() - t0
        values[:, j] = np.asarray(vi.V)
    return values, total


# ====================================================================== worker
def worker(name: str, method: str, dump: str, start: str = "warm") -> dict:
    """One method on one instance in this (fresh) process.  ``start="cold"``: no warm-up solve, so the solve
    time includes loading numba's cache and the process time is the end-to-end cost (build + exact solve)."""
    import numpy as np

    _import_package()
    from golemm_verify.core.fastsolve import layered_memory_estimate, solve_wvf_layered
    from golemm_verify.core.rewards import extended_team_reward
    from golemm_verify.core.solve import solve_wvf

    rss_start = _rss_mib()
    t0 = time.perf_counter()
    world, task, penalty = build(name)
    build_s = time.perf_counter() - t0
    size = world.n_states * world.n_joint_goals * world.n_actions
    info = {"build_s": build_s, "n_states": world.n_states, "n_goals": world.n_joint_goals,
            "n_actions": world.n_actions, "n_agents": world.n_agents, "start_mib": rss_start,
            "build_peak_mib": _rss_mib(), "estimate_mib": layered_memory_estimate(world, symmetry=True) / 2**20}
    goals = list(range(world.n_joint_goals))
    budget = MEMORY_BUDGET_GIB.get(name, 8) * 2**30
    note, den = "", 1
    if method in ("plain", "numpy-vi") and size > FULL_TABLE_LIMIT:
        return {**info, "skipped": f"|S||G||A| = {size:,} > {FULL_TABLE_LIMIT:,}"}
    if method in ("storm-exact", "storm-float", "mdptoolbox") and world.n_states * world.n_actions > 1_000_000:
        return {**info, "skipped": "model too large for the per-goal text export"}
    if method.startswith("layered") and start == "warm":
        arithmetic = "exact" if method == "layered" else "float"
        solve_wvf_layered(world, task, penalty, arithmetic=arithmetic, memory_budget=budget)  # load numba's cache
    rss0 = _rss_mib()
    if method in ("layered", "layered-f"):
        t0 = time.perf_counter()
        sol = solve_wvf_layered(world, task, penalty, arithmetic="exact" if method == "layered" else "float",
                                memory_budget=budget)
        seconds = time.perf_counter() - t0
        values, den = sol.v_raw(), sol.denominator
        note = f"{sol.solved_columns} columns" + (", Thm 7" if sol.symmetry else "")
    elif method == "plain":
        t0 = time.perf_counter()
        sol = solve_wvf(world, task, penalty, arithmetic="exact")
        seconds = time.perf_counter() - t0
        values, den = sol.v_raw, sol.denominator
    elif method == "numpy-vi":
        reward, reward_den = extended_team_reward(world, task, penalty)
        reward = np.asarray(reward, dtype=np.float64) / reward_den
        rss0 = _rss_mib()
        t0 = time.perf_counter()
        values = numpy_vi(reward, world.next_state, world.all_terminated)
        seconds = time.perf_counter() - t0
    else:
        goals = goals if world.n_joint_goals <= PEER_GOALS else _peer_goals(world)
        if method == "mdptoolbox":
            values, seconds = mdptoolbox_solve(world, task, penalty, goals)
        else:
            values, seconds, chosen = storm_solve(world, task, penalty, goals, exact=method == "storm-exact")
            note = chosen
        if len(goals) < world.n_joint_goals:
            seconds *= world.n_joint_goals / len(goals)
            note = (note + ", " if note else "") + f"*{len(goals)} of {world.n_joint_goals} goals"
    peak = _rss_mib()
    info["cpu_s"] = time.process_time()
    np.save(dump, values)
    if method == "storm-exact":
        from golemm_verify.core.fastsolve.solver import scaled_rewards

        den = scaled_rewards(world, task, penalty).denominator
    info["den"] = den
    return {**info, "seconds": seconds, "peak_mib": peak, "delta_mib": peak - rss0, "goals": goals, "note": note}


def _run(name: str, method: str, python: str | None = None, start: str = "warm") -> tuple[dict, object]:
    """One worker process (``python``: another interpreter, e.g. main's venv for the "before" columns)."""
    import numpy as np

    with tempfile.TemporaryDirectory() as tmp:
        dump = os.path.join(tmp, "v.npy")
        t0 = time.perf_counter()
        proc = subprocess.run([python or sys.executable, __file__, "--worker", name, method, dump, start],
                              capture_output=True, text=True, cwd=REPO)
        if proc.returncode != 0:
            last = proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else f"exit status {proc.returncode}"
            return {"error": "MemoryError (over the address-space cap)" if "MemoryError" in last else last}, None
        out = json.loads(proc.stdout.strip().splitlines()[-1])
        out["process_s"] = time.perf_counter() - t0
        values = np.load(dump) if os.path.exists(dump) else None
    return out, values


def _agreement(method: str, out: dict, values, ours) -> str:
    """Exact methods: equal numerators over a common denominator; float ones: largest relative difference."""
    import numpy as np

    if values is None or ours is None:
        return "-"
    ours_values, ours_den = ours
    ref = ours_values[:, out["goals"]]
    if method in EXACT:
        same = np.array_equal(values.astype(object) * ours_den, ref.astype(object) * out["den"])
        return "exact" if same else "DIFFERS"
    ref = ref / ours_den
    err = float(np.max(np.abs(values / out["den"] - ref) / np.maximum(1.0, np.abs(ref))))
    return f"{err:.0e}" if err <= 1e-6 else f"DIFFERS ({err:.1e})"


def machine() -> str:
    def sh(cmd):
        try:
            return subprocess.run(cmd, shell=True, capture_output=True, text=True).stdout.strip()
        except OSError:
            return "?"

    mem = sh("free -g | awk '/Mem:/ {print $2}'")
    return (f"`nproc` = {sh('nproc')}, RAM {mem} GiB, Python {platform.python_version()}\n\n"
            f"```\n{sh('lscpu | head -n 15')}\n```")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--worker", nargs=4, help=argparse.SUPPRESS)
    parser.add_argument("--full", action="store_true", help="every instance (default: --quick, two small ones)")
    parser.add_argument("--quick", action="store_true", help="two small instances (the default)")
    parser.add_argument("--instances", nargs="+", choices=sorted(INSTANCES))
    parser.add_argument("--methods", nargs="+", choices=METHODS, default=list(METHODS))
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--scaling", action="store_true",
                        help="the layered solver alone on the scaling sweep (|S|, |G|, n = 2..4), build and solve "
                        f"times, peak memory and bytes per (s, a), and the largest grid within {TARGET_GIB} GiB")
    parser.add_argument("--before", metavar="PYTHON",
                        help="with --scaling: also run every instance with this interpreter (e.g. main's "
                        "/work/main/.venv/bin/python, its golemm_verify) and show it side by side as 'before'")
    parser.add_argument("--cold", action="store_true",
                        help="with --scaling: no warm-up solve, so that solve includes loading numba's cache and "
                        "'process s' is the end-to-end cost of a fresh process (imports, build, exact solve)")
    parser.add_argument("--markdown", help="write the tables to this file (refused if it exists, see --overwrite)")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace an existing --markdown file atomically (with --scaling: only its "
                        "'## Scaling' section, the rest is kept)")
    args = parser.parse_args(argv)
    if args.worker:
        print(json.dumps(worker(*args.worker)))
        return 0
    if args.markdown and os.path.exists(args.markdown) and not args.overwrite:
        print(f"error: {args.markdown} exists; pass --overwrite to replace it", file=sys.stderr)
        return 2
    if args.scaling:
        return scaling(args.instances or list(SCALING_NAMES), args.markdown, argv, args.before,
                       "cold" if args.cold else "warm")
    names = args.instances or ([n for n in INSTANCES if n not in LARGE and n not in SCALING] if args.full
                               else list(QUICK))
    methods = ["layered"] + [m for m in args.methods if m != "layered"]
    runs: dict = {(n, m): [] for n in names for m in methods}
    info: dict = {}
    for r in range(args.repeat):
        for name in names:
            ours = None
            for method in methods:
                out, values = _run(name, method)
                if method == "layered" and values is not None:
                    ours = (values, out["den"])
                if "error" not in out and "skipped" not in out:
                    out["agree"] = _agreement(method, out, values, ours) if method != "layered" else "-"
                runs[(name, method)].append(out)
                info.setdefault(name, out)
                status = out.get("agree", out.get("error", out.get("skipped", "")))
                print(f"round {r + 1} {name:10s} {method:12s} {out.get('seconds', float('nan')):9.3f} s  {status}",
                      file=sys.stderr, flush=True)
    text = render(names, methods, runs, args.repeat)
    print(text)
    if args.markdown:
        keep = ""
        if os.path.exists(args.markdown):  # --overwrite: the scaling section of the old file is kept
            old = Path(args.markdown).read_text()
            keep = old[old.index(SCALING_HEADING):] if SCALING_HEADING in old else ""
        _write_atomically(args.markdown, f"# bench_scale results\n\nMachine: {machine()}\n\nCommand: "
                          f"`python benchmarks/bench_scale.py {' '.join(argv or sys.argv[1:])}`\n\n{text}\n"
                          + (f"\n{keep}" if keep else ""))
    return 0


SCALING_HEADING = "## Scaling"


def _write_atomically(path: str, text: str) -> None:
    """Write ``text`` to a new file beside ``path`` and rename it over ``path`` (never a half-written file)."""
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(path)), suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would make the results private
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def scaling(names, markdown, argv, before: str | None = None, start: str = "warm") -> int:
    """One layered (exact) solve per instance, each in its own process (and with ``before``'s interpreter);
    the table, then the largest grids within each of TARGET_GIB."""
    rows = []
    for name in names:
        outs = {}
        for label, python in (("before", before), ("after", None)) if before else (("after", None),):
            out, _ = _run(name, "layered", python, start)
            print(f"scaling {label:6s} {name:10s} {out.get('build_s', float('nan')):8.2f} s build  "
                  f"{out.get('seconds', float('nan')):8.3f} s solve  {out.get('peak_mib', float('nan')):8.0f} MiB "
                  f"{out.get('error', '')}", file=sys.stderr, flush=True)
            outs[label] = out
        rows.append((name, outs))
    text = render_scaling(rows)
    print(text)
    if markdown:
        old = Path(markdown).read_text() if os.path.exists(markdown) else "# bench_scale results\n"
        head = old[:old.index(SCALING_HEADING)].rstrip("\n") if SCALING_HEADING in old else old.rstrip("\n")
        rest = old[old.index(SCALING_HEADING) + len(SCALING_HEADING):] if SCALING_HEADING in old else ""
        tail = rest[rest.index("\n## ") + 1:] if "\n## " in rest else ""  # later sections are kept
        _write_atomically(markdown, f"{head}\n\n{SCALING_HEADING}\n\nCommand: `python benchmarks/bench_scale.py "
                          f"{' '.join(argv or sys.argv[1:])}` (same machine)\n\n{text}\n"
                          + (f"\n{tail}" if tail else ""))
    return 0


def _cells(out: dict | None) -> str:
    """build s | solve s | peak MiB | bytes per (s, a) of one worker, or its error across the four cells."""
    if out is None:
        return " | | | "
    if "seconds" not in out:
        return f"{out.get('error') or out.get('skipped')} | | | "
    per_sa = out["peak_mib"] * 2**20 / (out["n_states"] * out["n_actions"])
    return f"{out['build_s']:.2f} | {out['seconds']:.3f} | {out['peak_mib']:.0f} | {per_sa:.0f}"


def render_scaling(rows) -> str:
    """The measured table (before/after when both ran), then the largest grids within each of TARGET_GIB."""
    from golemm_verify.core.fastsolve import exclusive_memory_estimate
    from golemm_verify.core.worlds.grid import grid_joint_state_count

    both = any("before" in outs for _, outs in rows)
    lines = ["Measured, one round, layered exact solver (Theorem 7 on), each instance in a fresh process: build = "
             "world construction and validation (s); solve = layered solve of V-bar* for every joint goal (s, after "
             "one untimed warm-up solve that loads numba's cache, unless --cold); process = the worker's wall clock, "
             "imports and warm-up included (with --cold: the end-to-end cost of a fresh process); cpu = its CPU "
             "time (user + system, what the load does not inflate); peak = peak RSS of the process (MiB, the "
             "interpreter and numba included); "
             "B/(s,a) = peak bytes per joint state-action; store = the solver's own estimate (V-bar store, one "
             "layer's edges, permutation maps).", ""]
    head = "| instance | n | \\|S\\| | \\|G\\| | \\|A\\| | (s, a) |"
    cols = ("build s", "solve s", "peak MiB", "B/(s,a)")
    if both:
        cols = tuple(f"{c} before" for c in cols) + tuple(f"{c} after" for c in cols)
    cols += ("process s", "cpu s", "store MiB")
    lines += [head + "".join(f" {c} |" for c in cols), "|" + "---|" * (6 + len(cols))]
    measured = {}
    for name, outs in rows:
        after = outs["after"]
        info = after if "n_states" in after else outs.get("before", {})
        if "n_states" not in info:
            lines.append(f"| {name} | | | | | | {_cells(after)} |")
            continue
        if "seconds" in after:
            measured[name] = after
        lead = (f"| {name} | {info['n_agents']} | {info['n_states']:,} | {info['n_goals']:,} | {info['n_actions']:,} "
                f"| {info['n_states'] * info['n_actions'] / 1e6:.1f} M |")
        tail = (f" {after.get('process_s', float('nan')):.1f} | {after.get('cpu_s', float('nan')):.1f} "
                f"| {after.get('estimate_mib', float('nan')):.0f} |")
        lines.append(lead + (f" {_cells(outs.get('before'))} |" if both else "") + f" {_cells(after)} |" + tail)
    lines += ["", "Largest square-ish grid with 4 goals whose build + layered solve fits a budget: **measured** when "
              "an instance at least that large ran under this run's address-space cap; otherwise *extrapolated*: the "
              "peak modelled as base + c * |S||A| (the world's tables and the solver's edge tables grow with "
              "|S||A|) + the V-bar store estimate, base and c fitted to the two largest measured instances of each "
              "n (joint-state counts exact, closed form).", ""]
    for n in (3, 4):
        pts = sorted(((o["n_states"] * o["n_actions"], o["peak_mib"] - o["estimate_mib"], name)
                      for name, o in measured.items() if o["n_agents"] == n and o["n_goals"] == 4**n),
                     key=lambda p: p[0])
        if len(pts) < 2:
            lines.append(f"* {n} agents: fewer than two measured instances, no extrapolation.")
            continue
        (x0, y0, _), (x1, y1, _) = pts[-2], pts[-1]
        c = (y1 - y0) / (x1 - x0)
        base = y1 - c * x1
        for budget in TARGET_GIB:
            fitting = [name for name, o in measured.items() if o["n_agents"] == n and o["n_goals"] == 4**n
                       and o["peak_mib"] <= budget * 1024]
            best = None
            for side in range(3, 40):
                for w, h in ((side, side), (side + 1, side)):
                    s_count = grid_joint_state_count(w, h, 4, n)
                    peak = base + c * s_count * 5**n + exclusive_memory_estimate(w * h, 4, n, 5**n,
                                                                                 symmetry=True) / 2**20
                    if peak <= budget * 1024:
                        best = (w, h, s_count, peak)
            if best is None:
                continue
            w, h, s_count, peak = best
            largest = max(fitting, key=lambda k: measured[k]["n_states"], default=None)
            if largest is not None and measured[largest]["n_states"] >= s_count:
                o = measured[largest]
                lines.append(f"* {n} agents, {budget} GiB: **measured** {largest} ({o['n_states']:,} joint states, "
                             f"peak {o['peak_mib'] / 1024:.2f} GiB).")
            else:
                seen = f"; largest measured {largest}" if largest else ""
                lines.append(f"* {n} agents, {budget} GiB: *extrapolated* up to about a {w}x{h} grid "
                             f"({s_count:,} joint states, predicted peak {peak / 1024:.1f} GiB; fit c = "
                             f"{c * 2**20:.0f} bytes per (s, a), base {base:.0f} MiB{seen}).")
    return "\n".join(lines)


def render(names, methods, runs, repeat) -> str:
    lines = [f"Median of {repeat} round(s); time = solve only (s); peak = peak RSS of the worker (MiB); "
             "ratio = method time / layered (exact) time; agree = exact equality (exact methods) or largest "
             "relative difference (float methods) against ours.", ""]
    lines.append("| instance | n | S | G | A | build s | method | time s | ratio | peak MiB | agree | note |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name in names:
        base = _median(runs[(name, "layered")], "seconds")
        for method in methods:
            rs = runs[(name, method)]
            first = rs[0]
            if "error" in first or "skipped" in first:
                why = first.get("error") or first["skipped"]
                lines.append(f"| {name} | | | | | | {method} | - | - | - | - | {why} |")
                continue
            t = _median(rs, "seconds")
            lines.append(
                f"| {name} | {first['n_agents']} | {first['n_states']:,} | {first['n_goals']} | {first['n_actions']} "
                f"| {_median(rs, 'build_s'):.2f} | {method} | {t:.3f} | {t / base:.1f} | {_median(rs, 'peak_mib'):.0f} "
                f"| {first.get('agree', '-')} | {first.get('note', '')} |"
            )
    return "\n".join(lines)


def _median(rs, key) -> float:
    vals = [r[key] for r in rs if key in r]
    return statistics.median(vals) if vals else float("nan")


if __name__ == "__main__":
    sys.exit(main())
