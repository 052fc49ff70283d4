"""Issue 24: verdicts that say exactly what is wrong (golemm_verify.interfaces.compare and .testing).

One vocabulary in compare's text report, its JSON report and the kit; the kit's non-raising API; diagnoses that
test their cause; messages in the index map's terms; one label notation.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from golemm_verify import Task
from golemm_verify.core.diameter import default_penalty
from golemm_verify.core.reachability import REACHABILITY_READINGS, entry_kinds
from golemm_verify.core.solve import solve_task, solve_wvf
from golemm_verify.core.worlds import grid_world, ring_world
from golemm_verify.files.answers import AnswerFileError, answer_from_array, load_answer, load_index_map, show_label
from golemm_verify.interfaces.compare import PENALTY_KIND, Judgement, judge, judgement_to_dict, render_text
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


# ---------------------------------------------------------------------- point 3: diagnoses that test their cause
def two_agent_grid():
    """3x2 grid, two agents, goal cells (0, 0) and (2, 1), step -1 per live agent; M1 pays 0 at every goal."""
    world = grid_world(width=3, height=2, goals=[(0, 0), (2, 1)], n_agents=2, step_reward=-1)
    m1 = Task.from_rewards(world, [[0, 0], [0, 0]], name="M1")
    return world, m1, default_penalty(world, m1)


def paying_entries(world):
    return dict(entry_kinds(world, ("s", "g", "a"), readings=REACHABILITY_READINGS))[PENALTY_KIND]


def situations():
    """Tables of M1's WVF on the two-agent grid, each wrong for one cause, by name."""
    world, m1, penalty = two_agent_grid()
    exact = solve_wvf(world, m1, penalty, arithmetic="float").q
    paying = paying_entries(world)
    live = np.broadcast_to(~world.all_terminated[:, None, None], exact.shape)
    out = {"another-penalty": solve_wvf(world, m1, penalty - 1000, arithmetic="float").q}
    # A learner with the very penalty it is judged with, zero-initialised, whose penalty entries have not
    # converged: -0.6 and the like where the exact value is about -100 (the joint GOL client).
    slow = exact.copy()
    slow[paying] = exact[paying] * 0.006
    out["not-converged"] = slow
    # A composition whose penalty entries are shifted by +-2.1, alternately (the four-rooms NOT client).
    shifted = exact.copy()
    shifted[paying] += 2.1 * np.where(np.arange(int(paying.sum())) % 2, 1.0, -1.0)
    out["constant-shift"] = shifted
    out["one-step"] = np.where(live, exact - 1, 0.0)  # every return one step reward lower
    # One step lower on half the live entries only (one joint goal's): a constant shift, not a convention.
    out["constant-shift (one goal)"] = np.where(live & (np.arange(4)[None, :, None] < 2), exact - 1, exact)
    noisy = exact + np.where(live, np.random.default_rng(0).normal(0, 0.3, exact.shape), 0.0)
    out[None] = noisy  # noise: no cause fits
    return world, m1, penalty, out


@pytest.mark.parametrize("situation", ["another-penalty", "not-converged", "constant-shift", "one-step",
                                       "constant-shift (one goal)", None])
def test_each_diagnosis_appears_for_its_cause_and_stays_silent_for_the_others(situation):
    world, m1, penalty, tables = situations()
    cause = situation if situation is None else situation.split(" (")[0]
    j = judge(world, m1, answer_from_array(world, tables[situation]), penalty=penalty)
    assert not j.values.ok and j.values.cause == cause, (situation, j.values.note)
    note = j.values.note or ""
    assert ("computed with another penalty" in note) == (cause == "another-penalty")
    assert ("not converged" in note) == (cause == "not-converged")
    assert ("constant shift" in note) == (cause == "constant-shift")
    assert ("goal_convention" in note) == (cause == "one-step")
    if cause == "another-penalty":
        assert f"R~_min = {penalty - 1000}" in note  # which penalty fits, not just "another"
    if situation == "constant-shift":
        assert "+2.1 on 1299 and -2.1 on 1299" in note


def test_penalty_entries_that_fit_no_other_penalty_are_stated_as_a_fact_without_blaming_the_penalty():
    """The joint GOL client's case judged before: only penalty entries off, but not from the initial values either
    (here lower than exact, with no initial value below them given): no cause is claimed."""
    world, m1, penalty = two_agent_grid()
    exact = solve_wvf(world, m1, penalty, arithmetic="float").q
    paying = paying_entries(world)
    theirs = exact.copy()
    theirs[paying] -= np.linspace(1, 50, int(paying.sum()))
    j = judge(world, m1, answer_from_array(world, theirs), penalty=penalty)
    assert j.values.cause == "penalty-entries" and "no other penalty fits" in j.values.note
    assert "likely cause" not in j.values.note
    # A pessimistic learner (initial value -1000, below every optimum) approaching from below: not converged.
    j = judge(world, m1, answer_from_array(world, theirs), penalty=penalty, initial=-1000)
    assert j.values.cause == "not-converged" and "the initial value -1000" in j.values.note


def test_a_composition_of_wvfs_each_with_its_own_penalty_is_read_as_the_penalty_shift_it_is():
    """NOT M = SUP + INF - M from WVFs each computed with Definition 1's bound over its own task: the penalty
    entries of the composition carry P_sup + P_inf - P_m, one constant, which the note names."""
    world = grid_world(width=3, height=2, goals=[(0, 0), (2, 1)], n_agents=1, step_reward=-1)
    task = lambda a, b: Task.from_rewards(world, [[a, b]])  # noqa: E731
    sup, inf, m, not_m = task(2, 2), task(-2, -2), task(2, -2), task(-2, 2)
    pen = {t: default_penalty(world, t) for t in (sup, inf, m, not_m)}
    wvf = {t: solve_wvf(world, t, pen[t], arithmetic="float").q for t in (sup, inf, m)}
    theirs = wvf[sup] + wvf[inf] - wvf[m]
    j = judge(world, not_m, answer_from_array(world, theirs), penalty=pen[not_m])
    effective = pen[sup] + pen[inf] - pen[m]
    assert effective != pen[not_m] and j.values.cause == "another-penalty"
    assert f"R~_min = {effective}" in j.values.note and "composition" in j.values.note


def test_an_answer_in_the_other_goal_convention_is_named_one_step_off():
    """The four-rooms client: a WVF of the stay-then-step grid judged on the stay grid (3x3, one agent, goals
    (0, 0) and (2, 2), step -1): every live entry one step reward lower, 90 of 110 entries beyond."""
    stay = grid_world(width=3, height=3, goals=[(0, 0), (2, 2)], n_agents=1, step_reward=-1)
    sts = grid_world(width=3, height=3, goals=[(0, 0), (2, 2)], n_agents=1, step_reward=-1,
                     goal_convention="stay-then-step")
    t_stay, t_sts = (Task.from_rewards(w, [[1, 2]], name="M1") for w in (stay, sts))
    penalty = default_penalty(sts, t_sts)
    theirs = solve_wvf(sts, t_sts, penalty, arithmetic="float").q
    rows = [sts.state_index([stay.state_label(s)[0]]) for s in range(stay.n_states)]
    j = judge(stay, t_stay, answer_from_array(stay, theirs[rows]), penalty=penalty)
    assert (j.values.beyond, j.values.compared) == (90, 110) and j.values.cause == "one-step"
    assert "goal_convention='stay'" in j.values.note and "'stay-then-step'" in j.values.note
    assert "every judged live entry (90 of them) is one step reward lower" in j.values.note
    assert "one step reward lower" in j.values.note
    # The same table judged in its own convention passes.
    assert judge(sts, t_sts, answer_from_array(sts, theirs), penalty=penalty).ok
    # The kit's message carries the note.
    with pytest.raises(AssertionError, match="goal_convention"):
        assert_matches_oracle(stay, theirs[rows], task=t_stay, penalty=penalty, atol=1e-9)


# ---------------------------------------------------------------------- point 4: the map's terms
def write_map(path, world, *, states=None, goals=None):
    doc = {"format": "golemm-verify/index-map", "version": 1}
    if states is not None:
        doc["states"] = [int(s) for s in states]
    if goals is not None:
        doc["goals"] = [int(g) for g in goals]
    path.write_text(json.dumps(doc))
    return load_index_map(path, world)


def test_shape_errors_are_stated_in_the_index_maps_terms(tmp_path):
    world, m1, penalty = two_agent_grid()  # S = 52 (2 all-terminated), G = 4, A = 25
    live = np.flatnonzero(~world.all_terminated)
    kept = [g for g in range(world.n_joint_goals) if len(set(world.joint_goals[g])) == 2]
    index_map = write_map(tmp_path / "map.json", world, states=live, goals=kept)
    np.save(tmp_path / "theirs.npy", np.zeros((world.n_states, 2, world.n_actions)))  # every state, not the map's
    with pytest.raises(AnswerFileError) as failure:
        load_answer(tmp_path / "theirs.npy", world, index_map=index_map)
    message = str(failure.value)
    assert "a table of shape (52, 2, 25) does not say what it is" in message
    assert "S=50 (the index map " in message and "2 all-terminated of the world's 52 left out" in message
    assert "G=2 (the index map " in message and "goal subset: 2 of the world's 4 joint goals" in message
    assert "'wvf' (50, 2, 25)" in message
    # One agent: the world's own (S, G, A) with a live-only map is named as such.
    one = grid_world(width=3, height=2, goals=[(0, 0), (2, 1)], n_agents=1, step_reward=-1)
    one_map = write_map(tmp_path / "one.json", one, states=np.flatnonzero(~one.all_terminated))
    np.save(tmp_path / "one.npy", np.zeros((one.n_states, one.n_joint_goals, one.n_actions)))
    with pytest.raises(AnswerFileError, match=r"\(8, 2, 5\) is the world's own 'wvf' shape without the map"):
        load_answer(tmp_path / "one.npy", one, index_map=one_map)
    with pytest.raises(AnswerFileError, match=r"has shape \(8, 2, 5\), a 'wvf' answer has shape \(6, 2, 5\) \(S=6 "
                                              r"\(the index map .*2 all-terminated of the world's 8 left out\)"):
        load_answer(tmp_path / "one.npy", one, kind="wvf", index_map=one_map)


def test_counts_are_of_what_was_sent_and_say_what_was_left_out(tmp_path):
    """A live-only answer is judged on its own entries; the all-terminated ones it leaves out are named, not
    counted; the breakdown's row "all" counts what the header counts."""
    world, m1, penalty = two_agent_grid()
    live = np.flatnonzero(~world.all_terminated)
    exact = solve_wvf(world, m1, penalty, arithmetic="float").q
    index_map = write_map(tmp_path / "map.json", world, states=live)
    theirs = exact[live].copy()
    theirs[0, 0, 0] += 1
    np.save(tmp_path / "theirs.npy", theirs)
    answer = load_answer(tmp_path / "theirs.npy", world, index_map=index_map)
    j = judge(world, m1, answer, penalty=penalty)
    sent = theirs.size  # 50 x 4 x 25 = 5000, not the world's 5200
    assert j.values.compared == sent == 5000 and j.values.beyond == 1
    text = render_text(j)
    assert f"values FAIL (1 of {sent} entries beyond the tolerance)" in text
    assert ("not judged: 200 entries of 2 all-terminated joint state(s) the answer leaves out (value 0 by "
            "definition)") in text
    rows = {r["kind"]: r for r in j.values.breakdown}
    assert rows["all"]["count"] == sent and rows["all-terminated state (value 0)"]["count"] == 0
    assert re.search(rf"\n    all\s+{sent}\s+1\s", text)
    assert judgement_to_dict(j)["values"]["left_out"][0]["entries"] == 200
    # A full table: the header and "all" count the all-terminated entries too, listed in their own row.
    full = judge(world, m1, answer_from_array(world, np.where(np.arange(exact.size).reshape(exact.shape) == 0,
                                                              exact + 1, exact)), penalty=penalty)
    rows = {r["kind"]: r for r in full.values.breakdown}
    assert rows["all"]["count"] == full.values.compared == 5200
    assert rows["live joint state"]["count"] + rows["all-terminated state (value 0)"]["count"] == 5200


def test_a_long_answer_leaving_out_all_terminated_states_is_counted_on_its_entries(tmp_path):
    world, task = ring1()
    exact = solve_task(world, task).q  # (0,T) is all-terminated: 3 of its entries may be left out
    rows = ["s,a,value"] + [f"{s},{a},{exact[s, a] + (s == 1 and a == 0)}" for s in range(3) for a in range(3)]
    (tmp_path / "q.csv").write_text("\n".join(rows) + "\n")
    j = judge(world, task, load_answer(tmp_path / "q.csv", world))
    assert (j.values.compared, j.values.beyond) == (9, 1)
    assert "not judged: 3 entries of 1 all-terminated joint state(s)" in render_text(j)


def ring1():
    world = ring_world(n_agents=1, ring_size=3, goals=((0,),))
    return world, Task.from_rewards(world, [[5]], name="reach-0")


# ---------------------------------------------------------------------- point 5: one notation, aligned, abbreviated
def test_every_message_writes_labels_in_the_documented_json_form(tmp_path):
    world, m1, others = readme_ring()
    weak = solve_wvf(world, m1, 0, arithmetic="float").q
    j = judge(world, m1, answer_from_array(world, weak), penalty=default_penalty(world, m1, *others),
              other_tasks=others[:1])
    text = render_text(j)
    body = text.split("\n", 3)[3]  # past the world's name, which is not a label
    assert not re.search(r"False|True|\(\(|\('(LEFT|RIGHT|WAIT)", body)
    assert re.findall(r"\bs=(.)", body) and set(re.findall(r"\bs=(.)", body)) == {"["}
    assert 's=[[0, false], [0, false]], g=[[2, true], [1, true]], a=["WAIT", "LEFT"]' in text
    # The kit's messages, and the unknown-label error with its suggestion, in the same notation.
    for call in (lambda: assert_zero_shot_optimal(world, weak, task=m1, other_tasks=others[:1], atol=1e-9),
                 lambda: assert_matches_oracle(world, weak, task=m1, atol=1e-9),
                 lambda: assert_policy_optimal(world, np.zeros(world.n_states, dtype=int), task=m1)):
        with pytest.raises(AssertionError) as failure:
            call()
        assert not re.search(r"False|True|\(\(|\('(LEFT|RIGHT|WAIT)", str(failure.value)), str(failure.value)
    one, task = ring1()
    (tmp_path / "q.csv").write_text('s,a,value\n"[[7, false]]",0,1\n')
    with pytest.raises(AnswerFileError, match=re.escape('[[7, false]] is not a label of the world\'s joint states '
                                                        '(a label looks like [[0, false]])')):
        load_answer(tmp_path / "q.csv", one)


def test_the_breakdown_table_is_aligned_on_every_row():
    world, m1, penalty, tables = situations()
    text = render_text(judge(world, m1, answer_from_array(world, tables["constant-shift"]), penalty=penalty))
    lines = text.split("\n")
    top = next(k for k, line in enumerate(lines) if "kind of entry" in line)
    rows = [lines[top]] + [line for line in lines[top + 1:top + 14]]
    assert any("(joint-at-next reading)" in r for r in rows) and all(re.search(r"\d$", r) for r in rows[1:])
    ends = {tuple(m.end() for m in re.finditer(r"\S+(?= |$)", r))[-4:] for r in rows[1:]}
    assert len(ends) == 1, rows  # every number column ends at one place ...
    (count, beyond, largest, mean), header = ends.pop(), rows[0]
    assert header.index("count") + 5 == count and header.index("beyond") + 6 == beyond  # ... the header's
    assert header.index("max |error|") + 11 == largest and len(header) == mean


def test_a_long_world_name_is_abbreviated_in_the_text_and_whole_in_the_json():
    walls = [(x, y) for x in range(1, 16, 2) for y in range(1, 16, 2)] + [(16, 1)]
    world = grid_world(width=17, height=17, goals=[(0, 0), (16, 16)], n_agents=1, walls=walls, step_reward=-1)
    task = Task.from_rewards(world, [[1, 1]], name="M1")
    assert len(walls) == 65 and len(world.name) > 600
    j = judge(world, task, answer_from_array(world, solve_task(world, task, arithmetic="float").q))
    line = next(x for x in render_text(j).split("\n") if x.startswith("world "))
    assert len(line) < 160 and "walls=[65 items]" in line and "goals=[(0, 0), (16, 16)]" in line
    assert "--format json has the world's full name" in line
    assert judgement_to_dict(j)["world"] == world.name


def test_a_label_csv_missing_whole_joint_goals_without_a_map_hints_at_a_goals_map(tmp_path):
    """The authors' learner keeps only the joint goals whose cells differ; written as a long CSV by labels with no
    map, the error says which goals are missing and that a 'goals' map declares a subset; with the map it loads."""
    world, m1, penalty = two_agent_grid()
    kept = [g for g in range(world.n_joint_goals) if len(set(world.joint_goals[g])) == 2]
    exact = solve_wvf(world, m1, penalty, arithmetic="float").q
    rows = ["s,g,a,value"]
    for s in np.flatnonzero(~world.all_terminated):
        for g in kept:
            for a in range(world.n_actions):
                label = lambda axis, i: show_label({"s": world.state_label, "g": world.joint_goal_label,  # noqa: E731
                                                    "a": world.action_label}[axis](int(i))).replace('"', '""')
                rows.append(f'"{label("s", s)}","{label("g", g)}","{label("a", a)}",{float(exact[s, g, a])!r}')
    (tmp_path / "theirs.csv").write_text("\n".join(rows) + "\n")
    with pytest.raises(AnswerFileError) as failure:
        load_answer(tmp_path / "theirs.csv", world)
    message = str(failure.value)
    assert "no entry names 2 of the world's 4 joint goals (e.g. [[0, 0, true], [0, 0, true]])" in message
    assert "declare it with an index map whose 'goals' lists them" in message
    index_map = write_map(tmp_path / "map.json", world, goals=kept)
    answer = load_answer(tmp_path / "theirs.csv", world, index_map=index_map)
    assert judge(world, m1, answer, penalty=penalty).ok


def test_compare_takes_the_learners_initial_value_and_reports_the_cause_in_both_formats(tmp_path, capsys):
    from golemm_verify.cli import main
    from golemm_verify.files.world_file import save_world

    world, m1, penalty = two_agent_grid()
    exact = solve_wvf(world, m1, penalty, arithmetic="float").q
    theirs = exact.copy()
    paying = paying_entries(world)
    theirs[paying] -= np.linspace(1, 50, int(paying.sum()))  # below exact, above a pessimistic start of -1000
    save_world(tmp_path / "world.json", world, [m1])
    np.save(tmp_path / "theirs.npy", theirs)
    args = ["compare", str(tmp_path / "world.json"), str(tmp_path / "theirs.npy"), "--penalty", str(penalty),
            "--no-progress"]
    assert main(args) == 1
    assert "not converged" not in capsys.readouterr().out
    assert main([*args, "--initial", "-1000", "--format", "json"]) == 1
    values = json.loads(capsys.readouterr().out)["values"]
    assert values["cause"] == "not-converged" and "the initial value -1000" in values["note"]
    assert main([*args, "--initial", "-1000"]) == 1
    assert "note: every entry beyond the tolerance lies between the initial value -1000" in capsys.readouterr().out
