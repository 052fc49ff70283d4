"""World construction with the compiled conflict rule builds the same worlds as the numpy reference.

``resolve_moves`` runs the rule of :mod:`golemm_verify.core.worlds._moves` row by row
in a numba kernel; ``resolve_moves_numpy`` is the vectorised version it replaced
(kept as the reference, and used when numba is missing).  Every table of every
cell world built both ways must be identical, array for array.
"""

from __future__ import annotations

import numpy as np
import pytest

import golemm_verify.core.worlds._tables as tables_module
from golemm_verify.core.worlds import grid_world, ring_world
from golemm_verify.core.worlds._moves import resolve_moves, resolve_moves_numpy
from golemm_verify.instances.named import NAMED, NAMED_THREE_AGENT

FIELDS = ("joint_states", "next_state", "reward_numerator", "terminated", "joint_actions", "joint_goals")


def _tables(world) -> dict:
    out = {f: np.asarray(getattr(world, f)) for f in FIELDS}
    out["reward_denominator"] = world.reward_denominator
    out["names"] = (world.name, world.local_states, world.actions, world.goals, world.homogeneous)
    return out


def _same(a: dict, b: dict) -> bool:
    return all(
        (np.array_equal(a[k], b[k]) and a[k].dtype == b[k].dtype) if isinstance(a[k], np.ndarray) else a[k] == b[k]
        for k in a
    )


BUILDS = [
    *[(inst.name, lambda inst=inst: inst.build()[0]) for inst in NAMED + NAMED_THREE_AGENT],
    ("grid-5x5-2", lambda: grid_world(width=5, height=5, goals=4, n_agents=2)),
    ("grid-4x3-3", lambda: grid_world(width=4, height=3, goals=4, n_agents=3)),
    ("grid-3x2-4", lambda: grid_world(width=3, height=2, goals=[(0, 0), (2, 0), (0, 1), (2, 1)], n_agents=4)),
    pytest.param("grid-4x2-4", lambda: grid_world(width=4, height=2, goals=[(0, 0), (1, 0), (2, 0), (3, 0)],
                                                  n_agents=4), marks=pytest.mark.slow),
    ("ring-shared-2x6", lambda: ring_world(n_agents=2, ring_size=6, goals=((0, 3),) * 2, shared_ring=True)),
]


@pytest.mark.parametrize("name,build", BUILDS, ids=[b.values[0] if hasattr(b, "values") else b[0] for b in BUILDS])
def test_worlds_identical_with_compiled_and_numpy_conflict_rule(name, build, monkeypatch):
    import golemm_verify.core.worlds._moves as moves

    monkeypatch.setattr(tables_module, "HAVE_NUMBA", False)  # the chunked path, which calls resolve_moves
    monkeypatch.setattr(moves, "SMALL", 0)  # the compiled kernel even on small worlds
    fast = _tables(build())
    monkeypatch.setattr(tables_module, "resolve_moves", resolve_moves_numpy)
    assert _same(fast, _tables(build())), name


@pytest.mark.parametrize("lookup", ["dense", "search"])
@pytest.mark.parametrize("name,build", BUILDS, ids=[b.values[0] if hasattr(b, "values") else b[0] for b in BUILDS])
def test_fused_successor_kernel_and_compiled_checks_equal_the_numpy_reference(name, build, lookup, monkeypatch):
    """The default build (``_cell_successors``: conflict rule and state lookup fused, by a dense code table or
    a binary search of the codes; compiled validity checks and ``terminates_at``) gives the tables, dtypes and
    derived tables of the numpy reference path."""
    import golemm_verify.core.world as world_module

    def unused(*args):
        raise AssertionError("the fused kernel handed over to the reference path")

    with monkeypatch.context() as patch:
        patch.setattr(tables_module, "_next_local", unused)
        if lookup == "search":
            patch.setattr(tables_module, "_code_lookup", lambda codes, n: np.zeros(0, dtype=np.int32))
        fast = build()
    monkeypatch.setattr(tables_module, "HAVE_NUMBA", False)
    monkeypatch.setattr(tables_module, "resolve_moves", resolve_moves_numpy)
    monkeypatch.setattr(world_module, "HAVE_NUMBA", False)
    reference = build()
    assert _same(_tables(fast), _tables(reference)), name
    assert fast.terminates_at.dtype == reference.terminates_at.dtype
    assert np.array_equal(fast.terminates_at, reference.terminates_at)
    assert world_module.RewardBounds.of(fast) == world_module.RewardBounds.of(reference)
    assert np.array_equal(world_module.can_terminate(fast), world_module.can_terminate(reference))


def test_comparison_fails_with_a_wrong_conflict_rule(monkeypatch):
    """A rule that lets agents swap cells changes the grid's tables, and the comparison says so."""
    build = lambda: grid_world(width=3, height=2, goals=[(0, 0), (2, 1)], n_agents=2)  # noqa: E731
    reference = _tables(build())

    def swaps_allowed(cells, targets):
        cells, targets = np.broadcast_arrays(np.asarray(cells), np.asarray(targets))
        out = resolve_moves_numpy(cells, targets)
        swap = (targets[..., 0] == cells[..., 1]) & (targets[..., 1] == cells[..., 0])
        out[swap] = targets[swap]
        return out

    monkeypatch.setattr(tables_module, "HAVE_NUMBA", False)
    monkeypatch.setattr(tables_module, "resolve_moves", swaps_allowed)
    assert not _same(reference, _tables(build()))


def test_compiled_rule_equals_numpy_rule_on_many_random_rows(monkeypatch):
    import golemm_verify.core.worlds._moves as moves

    monkeypatch.setattr(moves, "SMALL", 0)  # the compiled kernel even on small inputs
    rng = np.random.default_rng(11)
    for n in range(1, 6):
        cells = np.argsort(rng.random((4000, 9)), axis=1)[:, :n]  # distinct cells per row
        targets = np.where(rng.random((4000, n)) < 0.3, cells, rng.integers(9, size=(4000, n)))
        assert np.array_equal(resolve_moves(cells, targets), resolve_moves_numpy(cells, targets)), n
    # broadcasting (S, 1, n) against (S, A, n), as cell_world calls it
    cells = np.argsort(rng.random((50, 9)), axis=1)[:, None, :3]
    targets = rng.integers(9, size=(50, 7, 3))
    assert np.array_equal(resolve_moves(cells, targets), resolve_moves_numpy(cells, targets))


# ====================================================================== chunked build and validation
@pytest.mark.parametrize("name,build", BUILDS[:6] + BUILDS[-3:-2],
                         ids=[b.values[0] if hasattr(b, "values") else b[0] for b in BUILDS[:6] + BUILDS[-3:-2]])
def test_chunked_build_and_checks_give_the_same_world(name, build, monkeypatch):
    """One joint state per chunk (build and validity checks) gives the tables of the default chunking."""
    import golemm_verify.core.world as world_module

    reference = build()
    monkeypatch.setattr(tables_module, "BUILD_CHUNK", 1)
    monkeypatch.setattr(world_module, "CHECK_CHUNK", 1)
    again = build()
    assert _same(_tables(reference), _tables(again)), name
    assert np.array_equal(reference.terminates_at, again.terminates_at)
    assert world_module.RewardBounds.of(reference) == world_module.RewardBounds.of(again)


@pytest.mark.parametrize("chunk,compiled", [(1, False), (2**22, False), (2**22, True)])
def test_chunked_checks_name_the_first_violation(chunk, compiled, monkeypatch):
    """The first offending (s, a, i) in row-major order, whatever the chunking and compiled or not: a goal that
    moves at s = 2 and at s = 3 is reported at s = 2, a terminated agent paid at s = 2 and 3 likewise; a
    non-negative cycle edge found past the first chunk is still found."""
    import golemm_verify.core.world as world_module
    from golemm_verify.core.errors import GoalNotAbsorbingError, NonNegativeCycleError
    from golemm_verify.core.world import World

    monkeypatch.setattr(world_module, "CHECK_CHUNK", chunk)
    monkeypatch.setattr(world_module, "HAVE_NUMBA", world_module.HAVE_NUMBA and compiled)
    tables = dict(name="w", local_states=[[0, 1, 2, 3]], actions=[["x", "y"]], goals=[[2, 3]],
                  joint_states=[[0], [1], [2], [3]], background_reward=np.full((4, 2, 1), -1))
    rewards = np.full((4, 2, 1), -1)
    rewards[2:] = 0
    with pytest.raises(GoalNotAbsorbingError, match=r"\(2,\) but action \('y',\) moves it to 3"):
        World.from_tables(**{**tables, "background_reward": rewards}, next_state=[[2, 1], [2, 0], [2, 3], [2, 3]])
    paid = rewards.copy()
    paid[2, 1, 0] = paid[3, 0, 0] = -1  # terminated agents earning: the first is (2, 1)
    with pytest.raises(GoalNotAbsorbingError, match=r"\(2,\) but earns -1 under action \('y',\)"):
        World.from_tables(**{**tables, "background_reward": paid}, next_state=[[2, 1], [2, 0], [2, 2], [3, 3]])
    with pytest.raises(NonNegativeCycleError, match=r"team reward >= 0"):
        cycle = rewards.copy()
        cycle[1, 1, 0] = 5  # 0 -> 1 -> 0 pays -1 + 5 > 0
        World.from_tables(**{**tables, "background_reward": cycle}, next_state=[[2, 1], [2, 0], [2, 2], [3, 3]])
