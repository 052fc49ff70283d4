"""Issue 24: verdicts that say exactly what is wrong (golemm_verify.interfaces.compare and .testing).

One vocabulary in compare's text report, its JSON report and the kit; the kit's non-raising API; diagnoses that
test their cause; messages in the index map's terms; one label notation.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from golemm_verify import Task
from golemm_verify.core.diameter import default_penalty
from golemm_verify.core.solve import solve_task, solve_wvf
from golemm_verify.core.worlds import ring_world
from golemm_verify.files.answers import answer_from_array
from golemm_verify.interfaces.compare import Judgement, judge, judgement_to_dict, render_text
from golemm_verify.interfaces.testing import assert_matches_oracle, assert_policy_optimal, assert_zero_shot_optimal


def readme_ring():
    """The README's ring: two agents, agent 0's goals at cells 0 and 2, agent 1's at cell 1; M1 and six others."""
    world = ring_world(n_agents=2, ring_size=4, goals=((0, 2), (1,)))
    m1 = Task.from_rewards(world, [[0, 0], [0]], name="M1")
    others = [Task.from_rewards(world, r, name=f"M{k}") for k, r in enumerate(
        [[[4, -4], [0]], [[2, 2], [0]], [[0, 0], [3]], [[-4, 4], [0]], [[1, 1], [1]], [[0, 1], [0]]], start=2)]
    return world, m1, others


def values_off_for_one_goal(world, m1, penalty):
    """The exact WVF with every live entry of joint goal 0 (cell 0, cell 1) one lower.

    Every inferred Q~ is then off somewhere (values FAIL for all seven tasks), but the greedy policies stay
    optimal except for M7 = (0 at cell 0, 1 at cell 2): there the lowered goal's values decide a tie-free max
    the wrong way from some starts.
    """
    theirs = solve_wvf(world, m1, penalty, arithmetic="float").q
    theirs[~world.all_terminated, 0, :] -= 1
    return theirs


# ---------------------------------------------------------------------- point 1: one vocabulary
def test_a_value_failure_never_reads_as_a_policy_failure_and_every_report_counts_alike():
    world, m1, others = readme_ring()
    penalty = default_penalty(world, m1, *others)
    theirs = values_off_for_one_goal(world, m1, penalty)
    j = judge(world, m1, answer_from_array(world, theirs), penalty=penalty, other_tasks=others)
    text = render_text(j)
    assert "NOT optimal" not in text
    # Per task: its own values verdict and its own zero-shot policy verdict, each with its count.
    for z in j.zero_shot:
        assert not z.values.ok
        policy = "ok (0 of 28" if z.task != "M7" else "FAIL ("
        assert re.search(rf"task '{z.task}': values FAIL \(\d+ of 270 entries beyond the tolerance\); "
                         rf"zero-shot policy {re.escape(policy)}", text), z.task
    tally = "zero-shot policy FAIL for 1 of 6 tasks ('M7')"
    assert "verdicts   values FAIL for 7 of 7 tasks" in text and tally in text
    assert "policy ok for 1 of 1 task" in text
    # The JSON report: the same verdicts, the same counts, the same words.
    report = judgement_to_dict(j)
    assert report["tally"]["zero-shot policy"]["text"] == tally
    assert report["tally"]["zero-shot policy"]["failed"] == ["M7"] and report["tally"]["values"]["tasks"] == 7
    for verdict in report["verdicts"]:
        words = f"{verdict['part']} {'ok' if verdict['ok'] else 'FAIL'} ({verdict['failed']} of {verdict['of']}"
        assert words in text, words
    # The kit counts the same tasks under the same words.
    with pytest.raises(AssertionError, match=re.escape(tally)):
        assert_zero_shot_optimal(world, theirs, task=m1, other_tasks=others, penalty=penalty, atol=1e-9)
    with pytest.raises(AssertionError, match=re.escape("values FAIL (")):
        assert_matches_oracle(world, theirs, task=m1, penalty=penalty, atol=1e-9)


# ---------------------------------------------------------------------- point 2: the non-raising API
def test_every_kit_assertion_returns_its_failing_judgement_on_request_and_attaches_it_when_it_raises():
    world, m1, others = readme_ring()
    penalty = default_penalty(world, m1, *others)
    theirs = values_off_for_one_goal(world, m1, penalty)
    q = solve_task(world, m1, arithmetic="float").q
    bad_policy = np.argmin(q, axis=1)
    calls = [
        lambda **kw: assert_matches_oracle(world, theirs, task=m1, penalty=penalty, atol=1e-9, **kw),
        lambda **kw: assert_zero_shot_optimal(world, theirs, task=m1, other_tasks=others, penalty=penalty,
                                              atol=1e-9, **kw),
        lambda **kw: assert_policy_optimal(world, bad_policy, task=m1, **kw),
    ]
    for call in calls:
        returned = call(raise_on_failure=False)
        assert isinstance(returned, Judgement) and not returned.ok
        with pytest.raises(AssertionError) as failure:
            call()
        attached = failure.value.judgement
        assert isinstance(attached, Judgement) and not attached.ok
        assert judgement_to_dict(attached) == judgement_to_dict(returned)
    passing = assert_policy_optimal(world, np.argmax(q, axis=1), task=m1, atol=1e-9, raise_on_failure=False)
    assert passing.ok


def test_the_worst_start_named_is_the_start_explained():
    """The zero-shot assertion's "worst from s=..." is the start whose origin it then gives, even when it is not
    among the first starts listed (two agents on a 5-ring, goals 0, 2 and 1, 3; their WVF learnt with penalty 0;
    M2 pays -4 at agent 0's cell 0 and agent 1's cell 3: 29 starts lose return, the worst is the 12th)."""
    world = ring_world(n_agents=2, ring_size=5, goals=((0, 2), (1, 3)))
    m1 = Task.from_rewards(world, [[0, 0], [0, 0]], name="M1")
    m2 = Task.from_rewards(world, [[-4, 0], [0, -4]], name="M2")
    weak = solve_wvf(world, m1, 0, arithmetic="float").q
    j = assert_zero_shot_optimal(world, weak, task=m1, other_tasks=[m2], atol=1e-9, raise_on_failure=False)
    (z,) = j.zero_shot
    worst = z.worst_start
    assert len(z.policy.return_lost) == 29 and z.policy.return_lost.index(worst) == 11
    assert worst["s"] in [o["start"] for o in z.origins]
    with pytest.raises(AssertionError) as failure:
        assert_zero_shot_optimal(world, weak, task=m1, other_tasks=[m2], atol=1e-9)
    message = str(failure.value)
    start = re.search(r"worst from s=(.*?): return", message).group(1)
    assert f"start s={start}:" in message, message
