"""The claim registry: every formal claim of the paper, one record per printed version and reading.

Ids follow the paper (``thm-5``, ``lem-1``) with a suffix per printed version
(``-main``, ``-appendix``, ``-proof``) or reading (``-individual``, ``-at-next``).
``expected`` is the verdict recorded for the claim after investigation; a run
that gives a different verdict makes ``golemm-verify check`` exit non-zero.
"""

from __future__ import annotations

from ..core.diameter import DIAMETER, LONGEST_PROPER_PATH, LONGEST_SIMPLE_PATH, STATE_COUNT
from ..core.reachability import INDIVIDUAL, JOINT, JOINT_AT_NEXT
from . import wording as W
from .base import HOLDS, VIOLATED, Claim
from .generalisation import (
    flip_goal_rewards,
    make_decomposition,
    make_lemma1,
    make_separation,
    make_zero_shot,
    perturb_reachable_entry,
)
from .lemmas import (
    break_agent_rewards,
    inflate_agent_rewards,
    make_bound_suffices,
    make_lemma5,
    make_lemma6,
    make_lemmas_2_to_4,
    naive_penalty_rule,
    pay_goal_entry_twice,
    sink_reachable_values,
)
from .symmetry import (
    change_terminated_goal_value,
    check_homogeneity_assumption,
    check_joint_goal_count,
    check_joint_goal_count_corrected,
    check_thm6,
    check_thm7_any_policy,
    check_thm7_optimal,
    make_base_count,
    make_retrieval,
    scramble_wvf_asymmetrically,
    use_printed_count,
)
from .world_value import (
    check_mastery_every,
    check_mastery_exists,
    check_thm1_policy,
    check_thm1_q,
    check_thm1_reward,
    check_thm1_v,
    drop_optimal_action,
    penalise_assigned_goal,
    perturb_swvf,
    perturb_wvf,
    weaken_penalty,
)

BOUND = "R~_min <= n((R_min - R_max) D + R_min) with R_min < 0 <= R_max bounding every reward of both tasks"
VALID_WORLD = "deterministic CM-MDP with agent-level termination; every state can terminate all agents; " \
              "every live cycle has negative team reward (Section 2)"
HOMOGENEOUS = "homogeneous agents: equal state, action and goal sets; permutation-equivariant dynamics " \
              "and rewards; a task giving every agent the same terminal rewards (Section 3.3.2)"


def _reading_verdict(reading: str, at: str) -> dict:
    """Recorded verdicts of the Theorem 3/4 readings (see the claims' findings)."""
    if reading == JOINT and at == "s":
        return {}
    problems = []
    if reading == INDIVIDUAL:
        problems.append(
            "with 'individually reachable' goals, a joint goal that no single action sequence reaches "
            "(e.g. two agents assigned the same cell) is in G_R, and there one agent must take the penalty, "
            "so the reward shift no longer matches")
    if at == "next":
        problems.append(
            "with the indicator at s' = P(s, a), an agent that terminates at its assigned goal on the step "
            "(s, a) itself is dropped from the sum, although it does collect R_hat(g^i) on that step")
    return {"expected": VIOLATED,
            "finding": "This reading is refuted, not the paper's statement: " + "; ".join(problems) + "."}


def _separation_verdict(reading: str, *, theorem5: bool = False) -> dict:
    if reading == JOINT and theorem5:
        return {"expected": VIOLATED, "finding": (
            "Error in the proof (harmless for the theorem): the strict '<' fails with one agent, where the bound "
            "(m - ln) D R_max + (ln(D + 1) - l) R_min equals m D R_min (n = m = l = 1; see reports/proof-algebra.md, "
            "step thm5-strict). The minimal counterexample has a tie between a reachable and an unreachable goal. "
            "Theorem 5 only needs '<=' (thm-5-proof-separation-weak holds), and thm-5-proof holds.")}
    if reading == JOINT:
        return {}
    return {"expected": VIOLATED, "finding": (
        "This reading is refuted, not the paper's proof: read as 'individually reachable', G_R contains joint "
        "goals that no single action sequence reaches, whose values already carry a penalty, so they need not "
        "beat the unreachable ones (the pinned counterexample has a tie between a goal with one penalty inside "
        "G_R and one outside). With joint reachability the separation holds.")}


def _claims() -> list[Claim]:
    c: list[Claim] = []
    add = c.append

    # ------------------------------------------------------------ Theorem 1 and its retrievals
    add(Claim(
        "thm-1-i", "Theorem 1 (i): team reward from the extended reward", "Section 3.1, Theorem 1 (i); Appendix A.1.1",
        W.THM1, "for all (s, a) with s' = P(s, a): R_M(s, a, s') = max_{g in G} R-bar_M(s, g, a, s')",
        (VALID_WORLD, BOUND), "s' ranges over P(s, a): rewards are defined on realised transitions only",
        check_thm1_reward, penalise_assigned_goal, family="Theorem 1",
    ))
    add(Claim(
        "thm-1-ii", "Theorem 1 (ii): optimal Q from the optimal WVF", "Section 3.1, Theorem 1 (ii); Appendix A.1.1",
        W.THM1, "for all (s, a): Q*_M(s, a) = max_{g in G} Q-bar*_M(s, g, a)",
        (VALID_WORLD, BOUND), "G = G^1 x ... x G^n (the full product)",
        check_thm1_q, perturb_wvf, family="Theorem 1",
    ))
    add(Claim(
        "thm-1-v", "Retrieval of V* from the optimal SWVF", "Section 3.1, after Theorem 1",
        W.RETRIEVAL, "for all s: V*_M(s) = max_{g in G} V-bar*_M(s, g)",
        (VALID_WORLD, BOUND), "G = the full product",
        check_thm1_v, perturb_swvf, family="Theorem 1",
    ))
    add(Claim(
        "thm-1-policy", "Retrieval of the optimal joint policy from the WVF", "Section 3.1, after Theorem 1",
        W.RETRIEVAL, "for all s: argmax_a max_g Q-bar*_M(s, g, a) = argmax_a Q*_M(s, a) (as sets)",
        (VALID_WORLD, BOUND), "every retrieved action is optimal and every optimal action is retrieved",
        check_thm1_policy, drop_optimal_action, family="Theorem 1",
    ))

    # ------------------------------------------------------------ Definition 4 / Theorem 2
    add(Claim(
        "thm-2", "Definition 4 / Theorem 2: the optimal WVF has mastery", "Section 3.1, Definition 4 and Theorem 2",
        W.DEF4 + "\n\n" + W.THM2,
        "for all (s, g): some joint world policy greedy w.r.t. Q-bar*_M maximises the number of agents i "
        "with s^i_{T^i+1} = g^i (over all joint world policies)",
        (VALID_WORLD, BOUND), "deterministic policies: each probability is 0 or 1; 'there exists' as printed",
        check_mastery_exists, weaken_penalty, family="Theorem 2",
    ))
    add(Claim(
        "thm-2-every", "Mastery for every optimal JWP (as the proofs use it)",
        "Appendix A.1.2, proofs of Lemma 7 and Theorem 3 ('by mastery ... P = 1 for all i')",
        W.DEF4 + "\n\n" + W.THM2,
        "for all (s, g): every joint world policy greedy w.r.t. Q-bar*_M maximises the number of agents "
        "reaching their assigned goals",
        (VALID_WORLD, BOUND), "'the' optimal policy of the proofs read as any optimal policy",
        check_mastery_every, weaken_penalty, family="Theorem 2",
    ))

    # ------------------------------------------------------------ Lemma 1 / Lemma 7
    for reading in (JOINT, INDIVIDUAL, JOINT_AT_NEXT):
        suffix = "" if reading == JOINT else f"-{reading.replace('joint-', '')}"
        for lemma, text, where in (("lem-1", W.LEM1, "Section 3.2, Lemma 1"),
                                   ("lem-7", W.LEM7, "Appendix A.1.2, Lemma 7")):
            add(Claim(
                f"{lemma}{suffix}", f"{where.split(', ')[1]}: Q* from reachable joint goals ({reading})", where,
                text, f"for all (s, a): Q*_M(s, a) = max_{{g in G_R(s, a)}} Q-bar*_M(s, g, a), G_R read as {reading!r}",
                (VALID_WORLD, BOUND), f"reachability: {reading}",
                make_lemma1(f"{lemma}{suffix}", reading), perturb_reachable_entry, family="Lemma 1",
            ))
    for reading in (JOINT, INDIVIDUAL):
        suffix = "" if reading == JOINT else "-individual"
        add(Claim(
            f"lem-7-proof-separation{suffix}", f"Proof of Lemma 7: reachable goals beat unreachable ones ({reading})",
            "Appendix A.1.2, proof of Lemma 7", W.LEM7_PROOF_SEP,
            "for all live s, all a, all g_r in G_R(s, a), g_u not in G_R(s, a): "
            "Q-bar*_M(s, g_r, a) > Q-bar*_M(s, g_u, a)",
            (VALID_WORLD, BOUND), f"reachability: {reading}",
            make_separation(f"lem-7-proof-separation{suffix}", reading, shifted=False), weaken_penalty,
            family="Lemma 1", **_separation_verdict(reading),
        ))

    # ------------------------------------------------------------ Theorems 3 and 4
    for reading in (JOINT, INDIVIDUAL):
        for at in ("s", "next"):
            suffix = ("" if reading == JOINT else "-individual") + ("" if at == "s" else "-at-next")
            add(Claim(
                f"thm-3{suffix}", f"Theorem 3: WVF = background WVF + goal rewards ({reading}, indicator at {at})",
                "Section 3.2, Theorem 3; Appendix A.1.2", W.THM3,
                "for all (s, a), g in G_R(s, a): Q-bar*_M(s, g, a) = Q-bar*_MB(s, g, a) + "
                f"sum_i R_hat_M^i(g^i) 1[{'s' if at == 's' else 'P(s, a)'}^i not in G^i]",
                (VALID_WORLD, BOUND), f"reachability: {reading}; indicator evaluated at {at}",
                make_decomposition(f"thm-3{suffix}", reading, at="s" if at == "s" else "next",
                                   relative_to="background"),
                flip_goal_rewards, family="Theorem 3", **_reading_verdict(reading, at),
            ))
            add(Claim(
                f"thm-4{suffix}", f"Theorem 4: WVF of task M2 from WVF of M1 ({reading}, indicator at {at})",
                "Section 3.2, Theorem 4; Appendix A.1.2", W.THM4,
                "for all (s, a), g in G_R(s, a): Q-bar*_M2(s, g, a) = Q-bar*_M1(s, g, a) + "
                f"sum_i (R_hat_M2^i - R_hat_M1^i)(g^i) 1[{'s' if at == 's' else 'P(s, a)'}^i not in G^i]",
                (VALID_WORLD, BOUND), f"reachability: {reading}; indicator evaluated at {at}",
                make_decomposition(f"thm-4{suffix}", reading, at="s" if at == "s" else "next", relative_to="task"),
                flip_goal_rewards, family="Theorem 4", **_reading_verdict(reading, at),
            ))
    add(Claim(
        "thm-4-all-goals", "Theorem 4 without the reachability restriction", "Section 3.2, after Theorem 4",
        W.COMBINED, "for all (s, g, a) in S x G x A (not only g in G_R): the Theorem 4 identity",
        (VALID_WORLD, BOUND), "the paper says Theorem 4 does not hold on G minus G_R; this checks that it indeed fails",
        make_decomposition("thm-4-all-goals", None, at="s", relative_to="task"), flip_goal_rewards,
        family="Theorem 4", expected=VIOLATED,
        finding="Fails, as the paper itself says ('Theorem 4 does not hold for G minus G_R'): recorded to show "
                "that the reachability restriction is needed.",
    ))

    # ------------------------------------------------------------ Theorem 5, every printed version
    add(Claim(
        "sec-3.2-combined", "Theorem 4 + Lemma 1 combined, as printed", "Section 3.2, paragraph after Theorem 4",
        W.COMBINED,
        "Q*_M2(s, a) = max_{g in G_R(s, a)} {Q-bar*_M1(s, g, a) + sum_i (R_hat_M1^i - R_hat_M2^i)(g^i) 1[s^i in G^i]}",
        (VALID_WORLD, BOUND), "as printed: coefficient R_hat_M1 - R_hat_M2, indicator s^i in G^i; reachability joint",
        make_zero_shot("sec-3.2-combined", sign=-1, live=False, reading=JOINT,
                       printed="max_{G_R} {Q-bar*_M1 + sum_i (R_hat_M1 - R_hat_M2) 1[s^i in G^i]}"),
        perturb_wvf, family="Theorem 5", expected=VIOLATED,
    ))
    add(Claim(
        "sec-3.2-combined-corrected", "Theorem 4 + Lemma 1 combined, corrected", "Section 3.2, paragraph after Theorem 4",
        W.COMBINED,
        "Q*_M2(s, a) = max_{g in G_R(s, a)} {Q-bar*_M1(s, g, a) + sum_i (R_hat_M2^i - R_hat_M1^i)(g^i) 1[s^i not in G^i]}",
        (VALID_WORLD, BOUND), "the signs and indicator of Theorem 4; reachability joint",
        make_zero_shot("sec-3.2-combined-corrected", sign=+1, live=True, reading=JOINT,
                       printed="max_{G_R} {Q-bar*_M1 + sum_i (R_hat_M2 - R_hat_M1) 1[s^i not in G^i]}"),
        perturb_wvf, family="Theorem 5",
    ))
    add(Claim(
        "thm-5-main", "Theorem 5 as printed in the main text", "Section 3.2, Theorem 5", W.THM5_MAIN,
        "Q*_M2(s, a) = max_{g in G} {Q-bar*_M1(s, g, a) + sum_i (R_hat_M1^i - R_hat_M2^i)(g^i) 1[s^i in G^i]}",
        (VALID_WORLD, BOUND), "as printed", make_zero_shot(
            "thm-5-main", sign=-1, live=False, reading=None,
            printed="max_G {Q-bar*_M1 + sum_i (R_hat_M1 - R_hat_M2) 1[s^i in G^i]}"),
        perturb_wvf, family="Theorem 5", expected=VIOLATED,
    ))
    add(Claim(
        "thm-5-appendix", "Theorem 5 as printed in the appendix", "Appendix A.1.2, Theorem 5", W.THM5_APPENDIX,
        "Q*_M2(s, a) = max_{g in G} {Q-bar*_M1(s, g, a) + sum_i (R_hat_M2^i - R_hat_M1^i)(g^i) 1[s^i in G^i]}",
        (VALID_WORLD, BOUND), "as printed", make_zero_shot(
            "thm-5-appendix", sign=+1, live=False, reading=None,
            printed="max_G {Q-bar*_M1 + sum_i (R_hat_M2 - R_hat_M1) 1[s^i in G^i]}"),
        perturb_wvf, family="Theorem 5", expected=VIOLATED,
    ))
    add(Claim(
        "thm-5-proof", "Theorem 5 in the form its proof uses", "Appendix A.1.2, proof of Theorem 5 (definition of Q~)",
        W.THM5_PROOF,
        "Q*_M2(s, a) = max_{g in G} {Q-bar*_M1(s, g, a) + sum_i (R_hat_M2^i - R_hat_M1^i)(g^i) 1[s^i not in G^i]}",
        (VALID_WORLD, BOUND), "the proof's Q~ maximised over all joint goals", make_zero_shot(
            "thm-5-proof", sign=+1, live=True, reading=None,
            printed="max_G {Q-bar*_M1 + sum_i (R_hat_M2 - R_hat_M1) 1[s^i not in G^i]}"),
        perturb_wvf, family="Theorem 5",
    ))
    add(Claim(
        "thm-5-proof-penalty-from-m1", "Theorem 5 (proof form) with the penalty set from M1's rewards only",
        "Appendix A.1.2, Theorem 5; Section 2 (R_min, R_max bound every reward)", W.THM5_PROOF,
        "as thm-5-proof, but R_min, R_max and so the penalty computed from the world and task M1 alone "
        "(what a learner that has only seen M1 can compute)",
        (VALID_WORLD, "R~_min at the bound computed from M1's reward range only"),
        "bounds_from = task M1; checked on task pairs whose second task leaves M1's reward range",
        make_zero_shot("thm-5-proof-penalty-from-m1", sign=+1, live=True, reading=None,
                       printed="max_G {Q-bar*_M1 + sum_i (R_hat_M2 - R_hat_M1) 1[s^i not in G^i]}"),
        perturb_wvf, family="Theorem 5", instance_kind="different-ranges", expected=VIOLATED,
    ))
    add(Claim(
        "thm-5-proof-separation-weak", "Proof of Theorem 5, non-strict: inferred values of unreachable goals never exceed",
        "Appendix A.1.2, proof of Theorem 5", W.THM5_PROOF_SEP,
        "for all live s, all a, g_r in G_R(s, a), g_u not in G_R(s, a): Q~_M2(s, g_u, a) <= Q~_M2(s, g_r, a)",
        (VALID_WORLD, BOUND), "reachability: joint; '<=' (what max over G = max over G_R needs)",
        make_separation("thm-5-proof-separation-weak", JOINT, shifted=True, strict=False), weaken_penalty,
        family="Theorem 5",
    ))
    for reading in (JOINT, INDIVIDUAL):
        suffix = "" if reading == JOINT else "-individual"
        add(Claim(
            f"thm-5-proof-separation{suffix}", f"Proof of Theorem 5: inferred values separate reachable goals ({reading})",
            "Appendix A.1.2, proof of Theorem 5", W.THM5_PROOF_SEP,
            "for all live s, all a, g_r in G_R(s, a), g_u not in G_R(s, a): Q~_M2(s, g_u, a) < Q~_M2(s, g_r, a)",
            (VALID_WORLD, BOUND), f"reachability: {reading}",
            make_separation(f"thm-5-proof-separation{suffix}", reading, shifted=True), weaken_penalty,
            family="Theorem 5", **_separation_verdict(reading, theorem5=True),
        ))

    # ------------------------------------------------------------ supporting lemmas
    lemma_formal = {
        ("2", "i"): "V-bar^pi(s, g) = sum_(i in I) V-bar^(i,pi)(s, g)",
        ("2", "ii"): "Q-bar^pi(s, g, a) = sum_(i in I) Q-bar^(i,pi)(s, g, a), "
                     "Q-bar^(i,pi)(s, g, a) = R-bar^i(s, g^i, a, s') + V-bar^(i,pi)(s', g)",
        ("3", "i"): "V-bar^(i,pi)(s, g) = 0 for agents terminated in s, so V-bar^pi(s, g) = sum_(i in I~) V-bar^(i,pi)(s, g)",
        ("3", "ii"): "Q-bar^(i,pi)(s, g, a) = 0 for agents terminated in s, so Q-bar^pi(s, g, a) = "
                     "sum_(i in I~) Q-bar^(i,pi)(s, g, a)",
        ("4", "i"): "V-bar^pi(s, g) = sum_(i in I~) {sum_(t<T^i) R-bar^i + P(s^i_(T^i+1) = g^i) R_hat(g^i) "
                    "+ P(s^i_(T^i+1) != g^i) R~_min}",
        ("4", "ii"): "Q-bar^pi(s, g, a) = sum_(i in I~) {R-bar^i(s, g^i, a, s') 1[s'^i not in G^i] + sum_(t<T^i) R-bar^i "
                     "+ P(... = g^i | s, g, a) R_hat(g^i) + P(... != g^i | s, g, a) R~_min}",
    }
    lemma_reading = ("for every joint world policy checked: pi-bar* (greedy, lowest-index tie-break), a proper "
                     "non-optimal policy (optimal with agent 0's costs x3) and, on generated instances, a drawn "
                     "deterministic policy; entries where pi does not terminate every agent are skipped (their "
                     "value is -inf); the sum over t < T^i starts at s' in part (ii)")
    for lemma, text in (("2", W.LEM2), ("3", W.LEM3), ("4", W.LEM4)):
        for part in ("i", "ii"):
            add(Claim(
                f"lem-{lemma}-{part}", f"Lemma {lemma} ({part}): per-agent decomposition of "
                + ("V-bar^pi" if part == "i" else "Q-bar^pi"),
                f"Appendix A.1.2, Lemma {lemma} ({part})", text, lemma_formal[lemma, part],
                (VALID_WORLD, BOUND), lemma_reading,
                make_lemmas_2_to_4(f"lem-{lemma}-{part}", lemma, part),
                pay_goal_entry_twice if lemma == "4" else break_agent_rewards,
                family="Supporting lemmas", instance_kind="policy",
            ))
    add(Claim(
        "lem-4-ii-proof-combination", "Proof of Lemma 4 (ii), the line combining its two cases",
        "Appendix A.1.2, proof of Lemma 4 (ii) ('Combining CASE 1 and CASE 2')", W.LEM4_COMBINATION,
        lemma_formal["4", "ii"].replace("1[s'^i not in G^i]", "1[s^i not in G^i]")
        + " (the cases are split by 1[s^i not in G^i] and 1[s^i in G^i] as printed)",
        (VALID_WORLD, BOUND), lemma_reading,
        make_lemmas_2_to_4("lem-4-ii-proof-combination", "4", "ii", indicator_at="s"), pay_goal_entry_twice,
        family="Supporting lemmas", instance_kind="policy", expected=VIOLATED,
    ))
    lemma56_finding = (
        "Fails as printed under the faithful reading of D (the longest hitting time of a deterministic "
        "stationary proper policy): the first action a is arbitrary, so the trajectory 'a, then the optimal "
        "policy' need not be one a stationary proper policy follows; a first action that loops back (a "
        "self-loop) adds a step that D does not count. The proofs of Lemma 7 and Theorem 5 apply the bound to "
        "Q-bar*(s, g, a) for every a. The bound holds for optimal first actions, and for every a with one more "
        "step (see the -optimal-action and -corrected variants). No consequence for Lemma 1 or Theorem 5 was "
        "found: their separations keep a wide margin (see def-1-bound-*).")
    for steps, first, tag, expected in ((0, "any", "", VIOLATED), (0, "optimal", "-optimal-action", HOLDS),
                                        (1, "any", "-corrected", HOLDS)):
        add(Claim(
            f"lem-5{tag}", "Lemma 5: bounds on Q-bar* at reachable joint goals"
            + {"": "", "-optimal-action": " (optimal first action)", "-corrected": " with D + 1"}[tag],
            "Appendix A.1.2, Lemma 5", W.LEM5,
            f"for all (s, a{' optimal' if first == 'optimal' else ''}), g in G_R(s, a): "
            f"m R_min (D{steps:+d}) <= Q-bar*_M(s, g, a) <= m R_max (D{steps:+d}), m = |I~(s)|".replace("(D+0)", "D"),
            (VALID_WORLD, BOUND), "D read as in the run parameters; reachability joint"
            + ("; a restricted to optimal actions" if first == "optimal" else ""),
            make_lemma5(f"lem-5{tag}", steps=steps, first_action=first), sink_reachable_values,
            family="Supporting lemmas",
            expected=expected, finding=lemma56_finding if expected == VIOLATED else "",
        ))
    for steps, first, tag, expected in ((-1, "any", "", VIOLATED), (-1, "optimal", "-optimal-action", HOLDS),
                                        (0, "any", "-corrected", HOLDS)):
        add(Claim(
            f"lem-6{tag}", "Lemma 6: bounds on the pre-termination return"
            + {"": "", "-optimal-action": " (optimal first action)", "-corrected": " with D"}[tag],
            "Appendix A.1.2, Lemma 6", W.LEM6,
            f"for all i, (s, g, a{' optimal' if first == 'optimal' else ''}): R_min (D{steps:+d}) <= "
            f"sum_(t=0)^(T^i - 1) R-bar^i(s_t, g^i, a_t, s_(t+1)) <= R_max (D{steps:+d}), s_0 = s, a_0 = a, "
            "then every optimal joint world policy".replace("(D+0)", "D"),
            (VALID_WORLD, BOUND), "D read as in the run parameters; min and max over optimal tie-breaks"
            + ("; a restricted to optimal actions" if first == "optimal" else ""),
            make_lemma6(f"lem-6{tag}", steps=steps, first_action=first), inflate_agent_rewards,
            family="Supporting lemmas",
            expected=expected, finding=lemma56_finding if expected == VIOLATED else "",
        ))

    # ------------------------------------------------------------ the role of D and the penalty bound
    penalty_checks = (check_mastery_every, make_separation("lem-7-proof-separation", JOINT, shifted=False),
                      make_zero_shot("thm-5-proof", sign=+1, live=True, reading=None, printed="thm-5-proof"))
    for reading in (STATE_COUNT, LONGEST_PROPER_PATH, LONGEST_SIMPLE_PATH, DIAMETER, "optimal-episode"):
        add(Claim(
            f"def-1-bound-{reading}", f"Definition 1: the penalty bound suffices with D read as {reading}",
            "Section 3.1, Definition 1; used in the proofs of Theorem 2, Lemma 7, Theorem 5", W.DEF1,
            "with R~_min = n((R_min - R_max) D + R_min) and D read as " + reading + ": mastery for every optimal "
            "JWP (thm-2-every), Lemma 7's separation and Theorem 5 (proof form) all hold",
            (VALID_WORLD,), f"D: {reading} (see golemm_verify.diameter)",
            make_bound_suffices(f"def-1-bound-{reading}", reading, penalty_checks), naive_penalty_rule,
            family="Definition 1 penalty",
        ))

    # ------------------------------------------------------------ Section 3.3: symmetry
    add(Claim(
        "thm-6", "Theorem 6: terminated agents' goals are interchangeable",
        "Section 3.3.1, Theorem 6; Appendix A.1.3", W.THM6_MAIN + "\n\n" + W.THM6_APPENDIX,
        "for all i, all s with s^i in G^i, all g, all g^{i,T} in G^i, all a: "
        "Q-bar*(s, <g^-i, g^{i,T}>, a) = Q-bar*(s, <g^-i, g^i>, a)",
        (VALID_WORLD, BOUND), "s ranges over valid joint states (S may be a strict subset of the product)",
        check_thm6, change_terminated_goal_value, family="Symmetry",
    ))
    add(Claim(
        "thm-7", "Theorem 7 (appendix): the optimal WVF is permutation invariant", "Appendix A.1.3, Theorem 7",
        W.THM7_APPENDIX, "for all permutations sigma, all (s, g, a): Q-bar*(s, g, a) = Q-bar*(sigma s, sigma g, sigma a)",
        (VALID_WORLD, BOUND, HOMOGENEOUS), "homogeneity read as permutation equivariance",
        check_thm7_optimal, scramble_wvf_asymmetrically, family="Symmetry", instance_kind="homogeneous",
    ))
    add(Claim(
        "thm-7-any-policy", "Theorem 7 (main text): every JWP's WVF is permutation invariant", "Section 3.3.2, Theorem 7",
        W.THM7_MAIN,
        "for every joint world policy pi, all sigma, all (s, g, a): Q-bar^pi(s, g, a) = Q-bar^pi(sigma s, sigma g, sigma a)",
        (VALID_WORLD, HOMOGENEOUS), "pi drawn by the strategy (or a lowest-index greedy policy)",
        check_thm7_any_policy, scramble_wvf_asymmetrically, family="Symmetry", instance_kind="homogeneous-policy",
        expected=VIOLATED,
    ))
    add(Claim(
        "sec-3.3.2-homogeneity", "Section 3.3.2's homogeneity assumption on a homogeneous world",
        "Section 3.3.2, first paragraph", W.HOMOG,
        "for all i, j, sigma, (s, a): R^i(sigma s, sigma a, sigma s') = R^i(s, a, s') and R^i(s, a, s') = R^j(s, a, s')",
        (VALID_WORLD, HOMOGENEOUS), "R^i are the task rewards of Section 2 (terminal rewards included)",
        check_homogeneity_assumption, scramble_wvf_asymmetrically, family="Symmetry",
        instance_kind="homogeneous", expected=VIOLATED, needs_penalty=False,
    ))
    add(Claim(
        "sec-3.3.2-goal-count", "Joint-goal count as printed", "Section 3.3.2", W.SEC332,
        "|G| = prod_i |G^i| = |G^j|", (HOMOGENEOUS,), "as printed (both equalities)",
        check_joint_goal_count, scramble_wvf_asymmetrically, family="Counts", instance_kind="homogeneous",
        expected=VIOLATED, needs_penalty=False,
    ))
    add(Claim(
        "sec-3.3.2-goal-count-corrected", "Joint-goal count corrected", "Section 3.3.2", W.SEC332,
        "|G| = |G^j|^n", (HOMOGENEOUS,), "exponent restored",
        check_joint_goal_count_corrected, use_printed_count, family="Counts", instance_kind="homogeneous",
        needs_penalty=False,
    ))
    for rel, tag, expected in (("==", "", VIOLATED), ("<=", "-upper-bound", VIOLATED)):
        add(Claim(
            f"sec-3.3.2-base-count{tag}", f"Base joint-goal count as printed ({'equality' if rel == '==' else 'upper bound'})",
            "Section 3.3.2", W.SEC332, f"|G_b| {rel} |G^j| P n = |G^j|! / (|G^j| - n)!", (HOMOGENEOUS,),
            "G_b = one joint goal per permutation class of G; P = permutations (falling factorial)",
            make_base_count(f"sec-3.3.2-base-count{tag}", formula="printed", relation=rel),
            scramble_wvf_asymmetrically, family="Counts", instance_kind="homogeneous", expected=expected,
            needs_penalty=False,
        ))
    add(Claim(
        "sec-3.3.2-base-count-corrected", "Base joint-goal count corrected", "Section 3.3.2", W.SEC332,
        "|G_b| = C(|G^j| + n - 1, n) (multisets of size n)", (HOMOGENEOUS,), "permutation classes of the product",
        make_base_count("sec-3.3.2-base-count-corrected", formula="corrected", relation="=="),
        use_printed_count, family="Counts", instance_kind="homogeneous", needs_penalty=False,
    ))
    add(Claim(
        "sec-3.3.2-retrieval", "Retrieval from base joint goals as printed", "Section 3.3.2", W.SEC332,
        "Q-bar(Perm(s), Perm(g), Perm(a)) = Q-bar(s, g_b, a) with Perm the permutation converting g_b to g",
        (VALID_WORLD, BOUND, HOMOGENEOUS), "as printed: Perm applied to g", make_retrieval("sec-3.3.2-retrieval", printed=True),
        scramble_wvf_asymmetrically, family="Symmetry", instance_kind="homogeneous", expected=VIOLATED,
    ))
    add(Claim(
        "sec-3.3.2-retrieval-corrected", "Retrieval from base joint goals corrected", "Section 3.3.2", W.SEC332,
        "Q-bar(Perm(s), g, Perm(a)) = Q-bar(s, g_b, a) with Perm(g_b) = g",
        (VALID_WORLD, BOUND, HOMOGENEOUS), "Perm applied to g_b", make_retrieval("sec-3.3.2-retrieval-corrected", printed=False),
        scramble_wvf_asymmetrically, family="Symmetry", instance_kind="homogeneous",
    ))
    return c


FINDINGS = {
    "lem-4-ii-proof-combination": (
        "Typo in the proof, harmless for the lemma: the two cases are split on s'^i = P(s, a)^i (CASE 1 "
        "s'^i not in G^i, CASE 2 s'^i in G^i), but the line combining them weights them by 1[s^i not in G^i] "
        "and 1[s^i in G^i]. For a live agent (i in I~) these are 1 and 0, so the line keeps CASE 1's formula "
        "everywhere and counts the terminal reward twice (once as R-bar^i(s, g^i, a, s'), once as P R_hat(g^i) "
        "or P R~_min) whenever agent i terminates on (s, a). The next line and the statement of Lemma 4 (ii) "
        "have 1[s'^i not in G^i], and lem-4-ii holds."),
    "sec-3.2-combined": (
        "Error in the paper (as printed). The reward difference has the wrong sign (R_hat_M1 - R_hat_M2) and "
        "the indicator is 1[s^i in G^i] instead of 1[s^i not in G^i]. With 'in', the correction vanishes for "
        "every live agent, so the right-hand side is the maximum of Q-bar*_M1 alone, i.e. Q*_M1 rather than "
        "Q*_M2. The version with Theorem 4's coefficients (sec-3.2-combined-corrected) holds."),
    "thm-5-main": (
        "Error in the paper (as printed): same sign and indicator as the paragraph after Theorem 4, so the "
        "right-hand side reduces to Q*_M1 whenever no agent has terminated. The form the proof actually "
        "uses (thm-5-proof: R_hat_M2 - R_hat_M1 and 1[s^i not in G^i]) holds."),
    "thm-5-appendix": (
        "Error in the paper (as printed): the appendix fixes the sign but keeps 1[s^i in G^i]; the correction "
        "again vanishes for live agents. The proof's own Q~ uses 1[s^i not in G^i] (thm-5-proof holds)."),
    "thm-5-proof-penalty-from-m1": (
        "Not a contradiction of the paper's hypotheses but a trap when applying them: R_min and R_max, and so "
        "the penalty, must bound the rewards of every task one will infer (Section 2 bounds all rewards of the "
        "world). A penalty set from the learnt task's rewards alone lets a wrong-goal value of M1, shifted by "
        "M2's much larger goal rewards, exceed every reachable one, and Theorem 5 fails."),
    "thm-7-any-policy": (
        "Error in the main-text statement: permutation invariance holds for the optimal WVF (the appendix "
        "states Theorem 7 for Q-bar*; thm-7 holds), not for the WVF of an arbitrary joint world policy. A "
        "policy that treats the agents differently has a WVF that is not invariant; the counterexample gives one."),
    "sec-3.3.2-homogeneity": (
        "The assumption as printed cannot hold in the paper's own experimental domain: 'R^i(Perm(s), Perm(a), "
        "Perm(s')) = R^i(s, a, s')' and 'R^i = R^j' both fail on any step where one agent terminates (goal "
        "reward) while another does not (step reward). The evidently intended assumption is equivariance, "
        "R^{sigma(i)}(sigma s, sigma a, sigma s') = R^i(s, a, s'), under which Theorem 7 holds (thm-7)."),
    "sec-3.3.2-goal-count": "Typo in the paper: the exponent is missing; |G| = prod_i |G^i| = |G^j|^n.",
    "sec-3.3.2-base-count": (
        "Error in the paper: a permutation class of joint goals is a multiset of n goals out of |G^j|, so "
        "|G_b| = C(|G^j| + n - 1, n) (sec-3.3.2-base-count-corrected holds). |G^j| P n counts ordered "
        "selections without repetition: it is not equal to |G_b| and not even an upper bound (2 agents, 2 goals: "
        "3 classes against 2P2 = 2; and kPn = 0 when n > k)."),
    "sec-3.3.2-base-count-upper-bound": (
        "Error in the paper: read as the 'upper bound' the text calls it, |G^j| P n is still below the number "
        "of permutation classes C(|G^j| + n - 1, n) for small goal sets (2 agents and 2 goals: 3 > 2)."),
    "sec-3.3.2-retrieval": (
        "Error in the paper (notation): Perm_{g_b,g} is applied to g instead of g_b. For two agents every "
        "permutation is an involution, so Perm(g) = g_b and the printed formula compares Q-bar(Perm(s), g_b, "
        "Perm(a)) with Q-bar(s, g_b, a), which is false in general. Q-bar(Perm(s), g, Perm(a)) = Q-bar(s, g_b, a) "
        "holds (sec-3.3.2-retrieval-corrected)."),
    "def-1-bound-longest-proper-path": (
        "Definition 1 is read with deterministic stationary policies. Read literally with the paper's "
        "policies pi: S -> Pr(A), sup E[T(s' | pi, s)] over proper policies is infinite as soon as a live "
        "joint state has a self-loop or lies on a cycle (stay with probability 1 - eps: still proper, "
        "expected time 1/eps), and the penalty bound would be minus infinity."),
    "def-1-bound-diameter": (
        "Even the weakest reading, the usual MDP diameter (a min over policies, not the printed max), gave a "
        "penalty strong enough for mastery, Lemma 7's separation and Theorem 5 on every example tried: the "
        "bound's factor n and its D terms leave a wide margin (see the penalty study in the reports)."),
}


def _with_findings(claims: list[Claim]) -> list[Claim]:
    import dataclasses

    return [dataclasses.replace(c, finding=FINDINGS[c.id]) if c.id in FINDINGS else c for c in claims]


REGISTRY: tuple[Claim, ...] = tuple(_with_findings(_claims()))
_BY_ID = {claim.id: claim for claim in REGISTRY}
if len(_BY_ID) != len(REGISTRY):  # pragma: no cover - guards the registry's own construction
    raise RuntimeError("duplicate claim id in the registry")


def get_claim(claim_id: str) -> Claim:
    """The claim with id ``claim_id``; unknown ids raise with the list of known ones."""
    from ..core.errors import GolemmError

    if claim_id not in _BY_ID:
        raise GolemmError(f"unknown claim {claim_id!r}; known claims: {', '.join(_BY_ID)}")
    return _BY_ID[claim_id]


def claim_ids() -> tuple[str, ...]:
    return tuple(_BY_ID)


__all__ = ["REGISTRY", "get_claim", "claim_ids", "HOLDS", "VIOLATED"]
