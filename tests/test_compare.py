"""``golemm-verify compare`` / ``export``: answers in every format, judgements against hand-solved worlds, errors.

Expected numbers are derived by hand in the comments (never copied from our own output).
"""

from __future__ import annotations

import csv
import hashlib
import json
import pickle
from fractions import Fraction

import numpy as np
import pytest

from golemm_verify import Task
from golemm_verify.cli import main
from golemm_verify.core.errors import GolemmError
from golemm_verify.core.solve import solve_task, solve_wvf
from golemm_verify.core.worlds import random_world, ring_world
from golemm_verify.files.answers import AnswerFileError, answer_from_array, load_answer, load_index_map
from golemm_verify.files.world_file import load_world, save_solution, world_to_dict
from golemm_verify.interfaces.compare import Tolerance, evaluate_task_policy, judge, judgement_to_dict
from golemm_verify.interfaces.export import named_world, world_from_spec

# ---------------------------------------------------------------------- hand-solved worlds
# One agent on a 3-cell ring, goal cell 0 (terminate by WAIT, +5), step -1.  States in index order:
# (0,F), (1,F), (2,F), (0,T); actions LEFT (c-1), RIGHT (c+1), WAIT.  V = 5, 4, 4, 0, so
#   Q(0,F) = [-1+V(2,F), -1+V(1,F), 5] = [3, 3, 5];   Q(1,F) = [-1+5, -1+4, -1+4] = [4, 3, 3]
#   Q(2,F) = [-1+4, -1+5, -1+4] = [3, 4, 3];          Q(0,T) = 0.
HAND_Q = [[3, 3, 5], [4, 3, 3], [3, 4, 3], [0, 0, 0]]
HAND_V = [5, 4, 4, 0]


def ring1():
    world = ring_world(n_agents=1, ring_size=3, goals=((0,),))
    return world, Task.from_rewards(world, [[5]], name="reach-0")


def fractions(rows):
    out = np.empty(np.shape(rows), dtype=object)
    out[...] = np.vectorize(Fraction, otypes=[object])(np.asarray(rows))
    return out


# The line of named instance 'line-two-goals': cells 0..3, goals 0 and 3 entered by moving onto them, step -1,
# M1 = (0, 0), M2 = (4, -4).  With penalty P = -20 (g0 = cell 0, g1 = cell 3; actions LEFT, RIGHT):
#   g0: V(1) = 0 (LEFT), V(2) = max(-1 + V(1), P) = -1:  Q(1, g0) = [0, -2],  Q(2, g0) = [-1, P]
#   g1 (mirror):                                          Q(1, g1) = [P, -1], Q(2, g1) = [-2, 0]
# With the too-weak penalty 0 the same recursion gives Q(1, g0) = [0, -1], Q(2, g0) = [-1, 0],
# Q(1, g1) = [0, -1], Q(2, g1) = [-1, 0].  M2: V(1) = 4, V(2) = 3, Q*_M2(1) = [4, 2], Q*_M2(2) = [3, -4].
PENALTY = -20
HAND_WVF = [[[0, 0], [0, 0]], [[0, -2], [PENALTY, -1]], [[-1, PENALTY], [-2, 0]], [[0, 0], [0, 0]]]
WEAK_WVF = [[[0, 0], [0, 0]], [[0, -1], [0, -1]], [[-1, 0], [-1, 0]], [[0, 0], [0, 0]]]


@pytest.fixture(scope="module")
def line():
    return named_world("line-two-goals")


# ---------------------------------------------------------------------- judgements
def test_hand_q_passes_exactly_and_a_perturbed_entry_is_found_at_its_place():
    world, task = ring1()
    ok = judge(world, task, answer_from_array(world, fractions(HAND_Q)), tolerance=Tolerance(exact=True))
    assert ok.ok and ok.values.max_error == 0 and ok.policies[0].return_lost == []
    bad = np.array(HAND_Q, dtype=float)
    s = world.state_index([(1, False)])
    bad[s, world.action_index(["RIGHT"])] += 2  # 3 -> 5: RIGHT now looks better than LEFT (4)
    j = judge(world, task, answer_from_array(world, bad))
    assert not j.ok
    assert j.values.beyond == 1 and j.values.max_error == 2
    assert j.values.worst["s"] == [[1, False]] and j.values.worst["a"] == ["RIGHT"]
    assert (j.values.worst["theirs"], j.values.worst["exact"]) == (5.0, 3)
    # Greedy: RIGHT at (1,F) -> (2,F), RIGHT -> (0,F), WAIT: -1 - 1 + 5 = 3 instead of 4; one-step loss 4 - 3.
    (entry,) = j.policies[0].not_optimal
    assert entry["s"] == [[1, False]] and entry["one_step_loss"] == 1 and entry["optimal_actions"] == [["LEFT"]]
    (lost,) = j.policies[0].return_lost
    assert (lost["v_star"], lost["v_pi"], lost["lost"]) == (4, 3, 1)


def test_an_off_by_one_step_shifts_values_but_not_the_policy():
    world, task = ring1()
    shifted = np.array(HAND_Q, dtype=float)
    shifted[:3] -= 1  # every live entry one step cost too low: argmax unchanged
    j = judge(world, task, answer_from_array(world, shifted))
    assert not j.ok and j.values.beyond == 9 and j.values.mean_error == 9 / 12
    assert j.policies[0].ok and j.policies[0].not_optimal == []


def test_tolerance_decides_the_verdict():
    world, task = ring1()
    noisy = np.array(HAND_Q, dtype=float) * (1 + 1e-7)  # relative noise: exact zeros stay zero
    assert not judge(world, task, answer_from_array(world, noisy)).ok  # default 1e-9
    assert judge(world, task, answer_from_array(world, noisy), tolerance=Tolerance(atol=1e-6)).ok
    assert judge(world, task, answer_from_array(world, noisy), tolerance=Tolerance(atol=0, rtol=1e-6)).ok
    exact_floats = np.array(HAND_Q, dtype=float)
    assert judge(world, task, answer_from_array(world, exact_floats), tolerance=Tolerance(exact=True)).ok
    with pytest.raises(GolemmError, match="atol must be a finite number >= 0"):
        Tolerance(atol=-1)


def test_policy_answers_are_judged_by_exact_policy_evaluation():
    world, task = ring1()
    # WAIT at (1,F) forever never terminates: V^pi(1,F) = -inf; the others follow the optimal actions.
    policy = np.array([2, 2, 1, 0])
    v = evaluate_task_policy(world, task, policy)
    assert list(v) == [5, float("-inf"), 4, 0]
    j = judge(world, task, answer_from_array(world, policy, kind="policy"))
    assert [e["s"] for e in j.policies[0].return_lost] == [[[1, False]]]
    assert j.policies[0].return_lost[0]["lost"] == "inf"
    assert judge(world, task, answer_from_array(world, np.array([2, 0, 1, 0]), kind="policy")).ok


def test_v_answers_are_compared_with_v_star():
    world, task = ring1()
    assert judge(world, task, answer_from_array(world, fractions(HAND_V), kind="v")).ok
    wrong = judge(world, task, answer_from_array(world, np.array([5.0, 4, 3, 0]), kind="v"))
    assert wrong.values.worst["s"] == [[2, False]] and wrong.values.max_error == 1


def test_wvf_answer_with_a_too_weak_penalty_fails_zero_shot_where_derived(line):
    world, (m1, m2) = line.world, line.tasks
    good = judge(world, m1, answer_from_array(world, fractions(HAND_WVF), kind="wvf"), penalty=PENALTY,
                 other_tasks=[m2], tolerance=Tolerance(exact=True))
    assert good.ok and good.zero_shot[0].values.max_error == 0
    weak = judge(world, m1, answer_from_array(world, np.array(WEAK_WVF, dtype=float), kind="wvf"), penalty=PENALTY,
                 other_tasks=[m2])
    assert not weak.ok
    # Largest error 20 first at (s=1, g=cell 3, LEFT): 0 instead of P.
    assert weak.values.worst["s"] == [1] and weak.values.worst["g"] == [3] and weak.values.worst["a"] == ["LEFT"]
    (z,) = weak.zero_shot
    # Q~_M2(2, RIGHT) = max(Q(2, g0, R) + 4, Q(2, g1, R) - 4) = 4 > Q~_M2(2, LEFT) = 3: RIGHT pays -4, V*_M2(2) = 3.
    assert z.task == m2.name and not z.ok
    (lost,) = z.policy.return_lost
    assert lost["s"] == [2] and (lost["v_star"], lost["v_pi"], lost["lost"]) == (3, -4, 7)
    assert z.policy.not_optimal[0]["one_step_loss"] == 7


def test_wvf_policy_answers_use_exact_world_policy_evaluation(line):
    world, (m1, _) = line.world, line.tasks
    # pi-bar(s, g): toward g's cell (LEFT for g0, RIGHT for g1) is optimal; swapping both is not.
    right = np.array([[0, 1], [0, 1], [0, 1], [0, 1]])
    assert judge(world, m1, answer_from_array(world, right, kind="wvf_policy"), penalty=PENALTY).ok
    wrong = judge(world, m1, answer_from_array(world, right[:, ::-1].copy(), kind="wvf_policy"), penalty=PENALTY)
    # From (1, g0): RIGHT, then RIGHT into cell 3 (wrong goal): -1 + P = -21 instead of 0.
    lost = {(tuple(e["s"]), tuple(e["g"])): e["lost"] for e in wrong.policies[0].return_lost}
    assert lost[((1,), (0,))] == 21


def test_report_json_and_text_name_the_worst_entry():
    from golemm_verify.interfaces.compare import render_text

    world, task = ring1()
    bad = np.array(HAND_Q, dtype=float)
    bad[0, 2] = 4.5
    j = judge(world, task, answer_from_array(world, bad))
    doc = json.loads(json.dumps(judgement_to_dict(j)))
    assert doc["verdict"] == "fail" and doc["values"]["worst"]["indices"] == [0, 2]
    text = render_text(j)
    assert 's=[[0, false]], a=["WAIT"] (theirs 4.5, exact 5)' in text and text.endswith("verdict: FAIL\n")


# ---------------------------------------------------------------------- formats and round trips
def _write_csv(path, header, rows):
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    return path


def test_every_format_reads_the_same_table(tmp_path):
    world, _ = ring1()
    exact = fractions(HAND_Q)
    np.save(tmp_path / "q.npy", np.array(HAND_Q, dtype=float))
    np.savez(tmp_path / "q.npz", q=np.array(HAND_Q, dtype=np.int64))
    _write_csv(tmp_path / "dense.csv", [], [])
    (tmp_path / "dense.csv").write_text("\n".join(",".join(str(x) for x in row) for row in HAND_Q) + "\n")
    labels = [json.dumps([list(world.state_label(s)[0])]) for s in range(4)]
    acts = [json.dumps(list(world.action_label(a))) for a in range(3)]
    long_rows = [[labels[s], acts[a], f"{HAND_Q[s][a]}/1"] for s in range(4) for a in range(3)]
    _write_csv(tmp_path / "long.csv", ["s", "a", "value"], long_rows[::-1])
    _write_csv(tmp_path / "index.csv", ["s", "a", "value"], [[s, a, HAND_Q[s][a]] for s in range(4) for a in range(3)])
    (tmp_path / "dense.json").write_text(json.dumps({"format": "golemm-verify/answer", "version": 1, "kind": "q",
                                                     "values": [[str(x) for x in r] for r in HAND_Q]}))
    entries = [{"s": [list(world.state_label(s)[0])], "a": list(world.action_label(a)), "value": HAND_Q[s][a]}
               for s in range(4) for a in range(3)]
    (tmp_path / "entries.json").write_text(json.dumps({"kind": "q", "entries": entries}))
    for name in ("q.npy", "q.npz", "dense.csv", "long.csv", "index.csv", "dense.json", "entries.json"):
        answer = load_answer(tmp_path / name, world, kind="q" if name == "dense.csv" else None)
        assert answer.kind == "q" and (answer.values == exact).all(), name
    assert load_answer(tmp_path / "long.csv", world).exact and not load_answer(tmp_path / "q.npy", world).exact


def test_policy_csv_with_labels(tmp_path):
    world, task = ring1()
    rows = [[json.dumps([list(world.state_label(s)[0])]), json.dumps([name])]
            for s, name in enumerate(["WAIT", "LEFT", "RIGHT", "WAIT"])]
    answer = load_answer(_write_csv(tmp_path / "pi.csv", ["s", "action"], rows), world)
    assert answer.kind == "policy" and answer.values.tolist() == [2, 0, 1, 2] and judge(world, task, answer).ok
    rows[1][1] = json.dumps(["WAIT"])  # (1,F) waits forever
    bad = judge(world, task, load_answer(_write_csv(tmp_path / "bad.csv", ["s", "action"], rows), world))
    assert [e["index"] for e in bad.policies[0].return_lost] == [1]


def test_an_index_map_lines_up_their_order(tmp_path):
    world, task = ring1()
    order = [3, 1, 0, 2]  # their state k is our state order[k]
    actions = [2, 0, 1]  # their action k is our action actions[k]
    theirs = np.array(HAND_Q, dtype=float)[np.ix_(order, actions)]
    np.save(tmp_path / "q.npy", theirs)
    (tmp_path / "map.json").write_text(json.dumps({
        "format": "golemm-verify/index-map", "version": 1,
        "states": [[list(world.state_label(s)[0])] for s in order],
        "actions": [list(world.action_label(a)) for a in actions]}))
    index_map = load_index_map(tmp_path / "map.json", world)
    answer = load_answer(tmp_path / "q.npy", world, index_map=index_map)
    assert (answer.values == fractions(HAND_Q)).all()
    optimal = np.array([2, 0, 1, 0])  # WAIT, LEFT, RIGHT, any: in our order
    np.save(tmp_path / "pi.npy", np.array([actions.index(a) for a in optimal[order]]))  # in their order
    answer = load_answer(tmp_path / "pi.npy", world, kind="policy", index_map=index_map)
    assert (answer.values == optimal).all() and judge(world, task, answer).ok


def test_world_file_and_solution_round_trips_through_export_and_compare(tmp_path, capsys):
    for spec in ("named:grid-3x2", "named:self-loop-2x3"):
        out = tmp_path / (spec[6:] + ".json")
        assert main(["export", spec, "--out", str(out)]) == 0
        built = named_world(spec[6:])
        world, tasks = load_world(out)
        assert world_to_dict(world, tasks) == world_to_dict(built.world, built.tasks)
    assert main(["export", "ring", "--agents", "2", "--ring-size", "4", "--goals", "0,2;1",
                 "--task-rewards", "1,3;2", "--task-rewards", "5,-5;2", "--out", str(tmp_path / "ring.json")]) == 0
    assert main(["export", "random", "--agents", "2", "--local-states", "3", "--goals-per-agent", "2", "--seed", "1",
                 "--uncoupled", "--out", str(tmp_path / "random.json")]) == 0
    expected = random_world(n_agents=2, n_local_states=3, goals_per_agent=2, seed=1, coupled=False)
    assert world_to_dict(load_world(tmp_path / "random.json")[0]) == world_to_dict(expected)
    world, tasks = load_world(tmp_path / "ring.json")
    ref = ring_world(n_agents=2, ring_size=4, goals=((0, 2), (1,)))
    assert world_to_dict(world) == world_to_dict(ref) and [t.goal_reward[0] for t in tasks] == [(1, 3), (5, -5)]
    spec = world_from_spec(str(tmp_path / "ring.json"))
    wvf = solve_wvf(world, tasks[0], spec.penalty())
    save_solution(tmp_path / "sol.npz", wvf)
    assert (load_answer(tmp_path / "sol.npz", world).values == wvf.q).all()
    capsys.readouterr()
    assert main(["compare", str(tmp_path / "ring.json"), str(tmp_path / "sol.npz"), "--exact"]) == 0
    assert "verdict: PASS" in capsys.readouterr().out


def test_compare_cli_exit_status_and_json(tmp_path, capsys):
    world, task = ring1()
    assert main(["export", "ring", "--agents", "1", "--ring-size", "3", "--goals", "0", "--task-rewards", "5",
                 "--out", str(tmp_path / "w.json")]) == 0
    np.save(tmp_path / "good.npy", np.array(HAND_Q, dtype=float))
    bad = np.array(HAND_Q, dtype=float)
    bad[1, 1] = 3.5
    np.save(tmp_path / "bad.npy", bad)
    digest = hashlib.sha256((tmp_path / "bad.npy").read_bytes()).hexdigest()
    capsys.readouterr()
    assert main(["compare", str(tmp_path / "w.json"), str(tmp_path / "good.npy")]) == 0
    assert main(["compare", str(tmp_path / "w.json"), str(tmp_path / "bad.npy"), "--format", "json"]) == 1
    doc = json.loads(capsys.readouterr().out.split("verdict: PASS\n", 1)[1])
    assert doc["values"]["worst"]["indices"] == [1, 1] and doc["verdict"] == "fail"
    assert main(["compare", str(tmp_path / "w.json"), str(tmp_path / "bad.npy"), "--atol", "0.6"]) == 0
    assert main(["compare", "ring", str(tmp_path / "bad.npy"), "--agents", "1", "--ring-size", "3", "--goals", "0",
                 "--task-rewards", "5", "--atol", "0.4"]) == 1
    assert main(["compare", str(tmp_path / "w.json"), str(tmp_path / "bad.npy"), "--out", str(tmp_path / "r.txt")]) == 1
    assert hashlib.sha256((tmp_path / "bad.npy").read_bytes()).hexdigest() == digest  # theirs never modified
    capsys.readouterr()
    assert main(["compare", str(tmp_path / "w.json"), str(tmp_path / "bad.npy"), "--out", str(tmp_path / "r.txt")]) == 2
    assert "already exists; refusing to overwrite" in capsys.readouterr().err
    assert main(["export", "named:grid-3x2", "--out", str(tmp_path / "w.json")]) == 2
    assert "already exists with different contents" in capsys.readouterr().err


# ---------------------------------------------------------------------- bad input: every documented error
def _save(path, array, **kw):
    np.save(path, array, **kw)
    return path


BAD_CASES = [
    ("shape.npy", lambda p: _save(p, np.zeros((4, 2))), {"kind": "q"},
     r"shape\.npy: array: has shape \(4, 2\), a 'q' answer has shape \(4, 3\)"),
    ("ambiguous.npy", lambda p: _save(p, np.zeros(4)), {}, r"ambiguous\.npy: array: a table of shape \(4,\) does not "
     r"say what it is: it fits .v. and .policy. \(S=4, G=1, A=3\); give --kind"),
    ("bool.npy", lambda p: _save(p, np.zeros((4, 3), dtype=bool)), {}, r"bool\.npy: array: has dtype bool"),
    ("complex.npy", lambda p: _save(p, np.zeros((4, 3), dtype=complex)), {}, r"complex\.npy: array: has dtype "
     r"complex128; values must be numbers"),
    ("text.npy", lambda p: _save(p, np.full((4, 3), "x")), {}, r"text\.npy: array: has dtype <U1"),
    ("nan.npy", lambda p: _save(p, np.where(np.eye(4, 3) > 0, np.nan, 0.0)), {},
     r"nan\.npy: array: the entry s=\[\[0, false\]\], a=\[\"LEFT\"\] \(their index \(0, 0\)\) is NaN"),
    ("inf.npz", lambda p: np.savez(p, q=np.full((4, 3), -np.inf)), {},
     r"inf\.npz: array 'q': the entry .* is infinite"),
    ("object.npy", lambda p: _save(p, np.array([[Fraction(1)] * 3] * 4, dtype=object), allow_pickle=True), {},
     r"object\.npy: holds an object array, which needs pickle; golemm-verify never unpickles"),
    ("pickle.npy", lambda p: p.write_bytes(pickle.dumps(np.zeros((4, 3)))), {},
     r"pickle\.npy: is a Python pickle; golemm-verify never unpickles"),
    ("zip.npy", lambda p: np.savez(p.with_suffix(".tmp.npz"), q=np.zeros((4, 3))) or
     p.write_bytes(p.with_suffix(".tmp.npz").read_bytes()), {}, r"zip\.npy: has the extension \.npy but is a \.npz"),
    ("single.npz", lambda p: p.write_bytes(_save(p.with_suffix(".x.npy"), np.zeros((4, 3))).read_bytes()), {},
     r"single\.npz: has the extension \.npz but is a single \.npy array"),
    ("names.npz", lambda p: np.savez(p, Q=np.zeros((4, 3))), {}, r"names\.npz: unknown array name\(s\) \['Q'\]"),
    ("two.npz", lambda p: np.savez(p, q=np.zeros((4, 3)), v=np.zeros(4)), {}, r"two\.npz: holds 2 answer arrays"),
    ("binary.csv", lambda p: _save(p.with_suffix(".x.npy"), np.zeros(3)).rename(p), {},
     r"binary\.csv: has the extension \.csv but is a NumPy binary file"),
    ("missing.csv", lambda p: _write_csv(p, ["s", "a", "value"], [[0, 0, 1]]), {},
     r"missing\.csv: has 1 of the 9 entries of a 'q' answer; missing for example s=\[\[0, false\]\], a=\[\"RIGHT\"\]"),
    ("repeat.csv", lambda p: _write_csv(p, ["s", "a", "value"], [[0, 0, 1], ["[[0, false]]", '["LEFT"]', 2]]), {},
     r"repeat\.csv: line 3: repeats the entry s=\[\[0, false\]\], a=\[\"LEFT\"\] of line 2"),
    ("label.csv", lambda p: _write_csv(p, ["s", "a", "value"], [["[[7, false]]", 0, 1]]), {},
     r"label\.csv: line 2 s: \[\[7, false\]\] is not a label of the world's joint states"),
    ("value.csv", lambda p: _write_csv(p, ["s", "a", "value"], [[0, 0, "abc"]]), {},
     r"value\.csv: line 2 value: 'abc' is not a number"),
    ("nan.csv", lambda p: _write_csv(p, ["s", "a", "value"], [[0, 0, "nan"]]), {},
     r"nan\.csv: line 2: the entry s=\[\[0, false\]\], a=\[\"LEFT\"\] is NaN"),
    ("header.csv", lambda p: _write_csv(p, ["state", "action", "q"], [[0, 0, 1]]), {},
     r"header\.csv: header: 'state,action,q' is not a known layout"),
    ("bad.json", lambda p: p.write_text("{not json"), {}, r"bad\.json: is not a JSON file"),
    ("key.json", lambda p: p.write_text(json.dumps({"kind": "q", "values": HAND_Q, "discount": 1})), {},
     r"key\.json: unknown key\(s\) \['discount'\]"),
    ("kind.json", lambda p: p.write_text(json.dumps({"kind": "Q", "values": HAND_Q})), {},
     r"kind\.json: kind: 'Q' is not one of q, v, policy, wvf, wvf_v, wvf_policy"),
    ("ragged.json", lambda p: p.write_text(json.dumps({"kind": "q", "values": [[1, 2, 3], [1]]})), {},
     r"ragged\.json: values: is not a rectangular table"),
    ("version.json", lambda p: p.write_text(json.dumps({"version": 2, "kind": "q", "values": HAND_Q})), {},
     r"version\.json: version: unknown version 2 of golemm-verify/answer"),
    ("policy.npy", lambda p: _save(p, np.array([0.0, 1, 2, 0])), {"kind": "policy"},
     r"policy\.npy: array: has dtype float64; a policy holds integer joint-action indices"),
    ("range.npy", lambda p: _save(p, np.array([0, 1, 3, 0])), {"kind": "policy"},
     r"range\.npy: array: joint action 3 at their index \(2,\) is outside 0\.\.2"),
    ("answer.txt", lambda p: p.write_text("1"), {}, r"answer\.txt: unknown extension '\.txt'"),
    ("none.npy", lambda p: None, {}, r"none\.npy: cannot read: No such file"),
]


@pytest.mark.parametrize("name, make, options, message", BAD_CASES, ids=[c[0] for c in BAD_CASES])
def test_bad_answers_are_named_errors(tmp_path, name, make, options, message):
    world, _ = ring1()
    path = tmp_path / name
    make(path)
    with pytest.raises(AnswerFileError, match=message):
        load_answer(path, world, **options)


MAP_CASES = [
    ({"states": [0, 1, 3]}, r"map\.json: states: names 3 of the world's 4 joint states; missing for example "
     r"\[\[2, false\]\] \(index 2\); a map must name all live joint states"),  # all-terminated ones may go
    ({"states": [0, 1, 2, 2]}, r"map\.json: states: entries 2 and 3 both name \[\[2, false\]\] \(index 2\)"),
    ({"states": [0, 1, 2, [[0, False]]]}, r"map\.json: states: entries 0 and 3 both name"),
    ({"actions": [0, 1, 5]}, r"map\.json: actions\[2\]: index 5 is outside 0\.\.2"),
    ({"format": "other"}, r"map\.json: format: is 'other', expected 'golemm-verify/index-map'"),
    ({"state": [0, 1, 2, 3]}, r"map\.json: unknown key\(s\) \['state'\]"),
]


@pytest.mark.parametrize("doc, message", MAP_CASES)
def test_bad_index_maps_are_named_errors(tmp_path, doc, message):
    world, _ = ring1()
    full = {"format": "golemm-verify/index-map", "version": 1, **doc}
    (tmp_path / "map.json").write_text(json.dumps(full))
    with pytest.raises(AnswerFileError, match=message):
        load_index_map(tmp_path / "map.json", world)


def test_bad_input_exits_2_naming_the_file(tmp_path, capsys):
    assert main(["export", "ring", "--agents", "1", "--ring-size", "3", "--goals", "0", "--task-rewards", "5",
                 "--out", str(tmp_path / "w.json")]) == 0
    (tmp_path / "p.npy").write_bytes(pickle.dumps([1, 2]))
    capsys.readouterr()
    assert main(["compare", str(tmp_path / "w.json"), str(tmp_path / "p.npy")]) == 2
    assert "p.npy: is a Python pickle" in capsys.readouterr().err
    assert main(["compare", str(tmp_path / "w.json"), str(tmp_path / "p.npy"), "--width", "3"]) == 2
    assert "--width does not apply" in capsys.readouterr().err
    assert main(["compare", str(tmp_path / "w.json"), str(tmp_path / "p.npy"), "--task", "nope"]) == 2
    assert "has no task named 'nope'" in capsys.readouterr().err
    assert main(["export", "named:nope", "--out", str(tmp_path / "x.json")]) == 2
    assert "no named instance 'nope'" in capsys.readouterr().err


def test_the_oracle_itself_passes_on_every_named_instance():
    """Our own float solver judged through compare (values, retrieval and zero-shot) on each named instance."""
    from golemm_verify.instances.named import NAMED

    for inst in NAMED:
        spec = named_world(inst.name)
        if spec.world.n_states * spec.world.n_joint_goals * spec.world.n_actions > 20_000:
            continue
        m1, m2 = spec.tasks
        float_q = solve_task(spec.world, m1, arithmetic="float").q
        assert judge(spec.world, m1, answer_from_array(spec.world, float_q, kind="q")).ok, inst.name
        wvf = solve_wvf(spec.world, m1, spec.penalty(), arithmetic="float").q
        j = judge(spec.world, m1, answer_from_array(spec.world, wvf, kind="wvf"), penalty=spec.penalty(),
                  other_tasks=[m2])
        assert j.ok, inst.name


# ====================================================================== zero-shot values on integers
@pytest.mark.parametrize("name", ["ring-2x3", "grid-3x2", "random-2x3-seed0", "separation-individual-3x3"])
def test_zero_shot_values_equal_the_claims_fraction_form(name):
    """compare's integer-numerator Theorem 5 equals the claims' Fraction form (``inferred_wvf``), exactly for
    Fractions and bit for bit for floats (a perturbed float table keeps it honest)."""
    from types import SimpleNamespace

    from golemm_verify.claims.base import Context
    from golemm_verify.claims.generalisation import inferred_wvf
    from golemm_verify.core.diameter import default_penalty
    from golemm_verify.instances.named import _built
    from golemm_verify.interfaces.compare import zero_shot_values

    world, task, other = _built(name)
    penalty = default_penalty(world, task, other)
    exact = solve_wvf(world, task, penalty).q
    noisy = solve_wvf(world, task, penalty, arithmetic="float").q
    noisy = noisy + np.random.default_rng(0).normal(size=noisy.shape) * 1e-3
    for values in (exact, noisy):
        ctx = Context(world, task, other).with_override(wvf=SimpleNamespace(q=values))
        expected = inferred_wvf(ctx, sign=+1, at="s", live=True).max(axis=1)
        got = zero_shot_values(world, task, other, values)
        if values.dtype == object:
            assert got.dtype == object and all(isinstance(x, Fraction) for x in got.ravel())
            assert (got == expected).all()
        else:
            assert np.array_equal(got, expected.astype(np.float64))
