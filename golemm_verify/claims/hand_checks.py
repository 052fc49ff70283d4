"""Counterexamples checked by hand, keyed by claim id; written into the claim's report.

Each entry names a pinned named instance (:mod:`golemm_verify.instances.named`)
and re-derives, without the solver, the two sides of the statement at the
witness the check reports on it.  Pinned instances do not depend on the
Hypothesis version, so the derivation always matches the tables printed
beside it; ``tests/test_claims.py`` checks that it quotes the witness values.
"""

HAND_CHECKS: dict[str, tuple[str, str]] = {
    "lem-4-ii-proof-combination": ("tie-1x3",
        "One agent, local states {0, 1, 2}, goals G^0 = {1, 2}, one action 'home' that moves 0 -> 1; "
        "R_hat_M1(1) = 0, R_hat_M1(2) = -1, penalty R~_min = -2. Take s = 0, g = (2), a = home: the agent enters "
        "goal 1, which is not its assigned goal 2, so R-bar^0(0, 2, home, 1) = R~_min = -2 and it is terminated "
        "afterwards: Q-bar(0, g, home) = -2. The combination line weights CASE 1 by 1[s^0 not in G^0] = 1 (s = 0 "
        "is live): R-bar^0 = -2, plus the pre-termination sum from s' = 1, which is 0 (T^0 = 0), plus "
        "P(ends at 2) R_hat(2) + P(not) R~_min = 0 * (-1) + 1 * (-2) = -2; total -4. The statement's indicator "
        "1[s'^0 not in G^0] = 0 drops the first term and gives -2, as lem-4-ii finds."
    ),
    "thm-5-main": ("one-step",
        "One agent, state 0 --home--> goal 1, the only action. In M2 the step into goal 1 pays R_hat_M2(1) = 1, "
        "so Q*_M2(0, home) = 1. There is one joint goal g = (1). In M1 the same step pays R_hat_M1(1) = 0, so "
        "Q-bar*_M1(0, g, home) = 0 (the agent reaches its assigned goal; no penalty). The printed correction is "
        "(R_hat_M1(1) - R_hat_M2(1)) 1[s^0 in G^0] = (0 - 1) * 0 = 0 because the agent is not terminated in "
        "s = 0. Right-hand side: 0 + 0 = 0, left-hand side 1. With the proof's correction "
        "(R_hat_M2 - R_hat_M1) 1[s^0 not in G^0] = 1 the right-hand side is 1, as thm-5-proof finds."
    ),
    "thm-4-at-next": ("one-step",
        "Same two-state world as thm-5-main. Q-bar*_M2(0, g, home) = R_hat_M2(1) = 1 and Q-bar*_M1(0, g, home) = "
        "R_hat_M1(1) = 0. The indicator evaluated at s' = P(0, home) = 1 is 1[1 not in G^0] = 0, so the "
        "at-next reading predicts 0 + 0 = 0; the true value is 1. The agent terminates on the step (s, a) itself "
        "and collects the goal reward there, which is why the paper's indicator is evaluated at s."
    ),
    "sec-3.3.2-retrieval": ("one-action-2x3",
        "Two homogeneous agents, local states {0, 1, 2}, goals {1, 2}, one action 'home' that moves a live "
        "agent from 0 to 1 (step reward -1, replaced by the goal reward 0 on entering). s = (0, 1): agent 1 has "
        "terminated at goal 1. g = (2, 1), its base g_b = (1, 2), Perm = swap. Printed left side: "
        "Q-bar(Perm(s), Perm(g), Perm(a)) = Q-bar((1, 0), (1, 2), home): agent 1 moves 0 -> 1 but is assigned 2, "
        "so it earns the penalty -4; agent 0 is terminated and earns 0: -4. Right side: Q-bar((0, 1), (1, 2), "
        "home): agent 0 moves 0 -> 1, its assigned goal, reward 0; agent 1 earns 0: 0. So -4 != 0. The corrected "
        "Q-bar(Perm(s), g, Perm(a)) = Q-bar((1, 0), (2, 1), home) has agent 1 entering its assigned goal 1: 0 = 0."
    ),
    "lem-6": ("self-loop-2x3",
        "The pinned 'self-loop' world: two agents, local states {0, 1, 2}, goals {1, 2}; from (0, 0) the joint "
        "action (alt1, alt1) stays at (0, 0) and every other joint action terminates both agents at once; every "
        "live agent earns -1 a step. Every move of a stationary proper policy between distinct joint states takes "
        "one step, so D = 1 (longest-proper-path) and R_min (D - 1) = 0. At s = (0, 0), a = (alt1, alt1), g = "
        "(1, 1): the first step is the loop (agent 0 earns -1, T^0 >= 1), then the optimal policy terminates "
        "agent 0 at once (T^0 = 1). The pre-termination sum is -1 < 0."
    ),
    "lem-5": ("self-loop-2x3",
        "Same self-loop world with R_hat_M1 = (0, 0) for agent 0 and (0, -1) for agent 1. At s = (0, 0), "
        "a = (alt1, alt1), g = (1, 2): the loop costs -1 - 1 = -2; then (alt1, home) moves to (1, 2), agent 0 "
        "entering goal 1 (reward 0) and agent 1 goal 2 (reward -1), both assigned: Q-bar*(s, g, a) = -2 - 1 = -3. "
        "g is jointly reachable from s' = (0, 0), m = 2, D = 1: m R_min D = -2 > -3."
    ),
    "thm-5-proof-penalty-from-m1": ("self-loop-2x3",
        "Self-loop world; M1 gives agent 1's goal 2 the reward -1 and every other goal 0, M2 gives agent 1's "
        "goal 2 the reward 1000. From M1 alone R_min = -1, R_max = 0, D = 1, so the penalty is "
        "2((-1 - 0) 1 - 1) = -4. At s = (0, 0), a = (home, alt1) the agents move to (2, 1): agent 0 ends at 2, "
        "agent 1 at 1, both with M2 reward 0: Q*_M2(s, a) = 0 (both terminate on this step). For g = (2, 2): "
        "Q-bar*_M1(s, g, a) = 0 (agent 0 at its goal) - 4 (agent 1 at goal 1, not its assigned 2) = -4, and "
        "the correction adds R_hat_M2(2) - R_hat_M1(2) = 1000 - (-1) = 1001 for agent 1: 997 > 0. With bounds "
        "covering M2 (R_max = 1000) the penalty is below -2000 and thm-5-proof holds."
    ),
    "thm-7-any-policy": ("thm-7-any-policy",
        "Two homogeneous agents on {0, 1, 2}, goal {2}. The joint world policy pi plays (home, home) everywhere "
        "except at (2, 1), where it plays (home, alt1). At s = (0, 1), a = (home, alt1): agent 0 moves 0 -> 2 "
        "and terminates, agent 1 stays on 1, reaching (2, 1); there pi keeps agent 1 on 1 for ever, so "
        "Q-bar^pi(s, g, a) = -inf. Swapping the agents: Perm(s) = (1, 0), Perm(a) = (alt1, home) lead to (1, 2); "
        "there pi plays (home, home) and agent 0 terminates: Q-bar^pi(Perm(s), g, Perm(a)) = -1 + 0 = -1."
    ),
    "sec-3.3.2-homogeneity": ("two-states-2x2",
        "Two homogeneous agents on {0, 1}, goal {1}, terminal rewards 0. At s = (0, 0), a = (home, alt1): agent 0 "
        "enters its goal (R^0 = R_hat(1) = 0) while agent 1 stays (R^1 = step reward -1). The printed assumption "
        "R^0(s, a, s') = R^1(s, a, s') reads 0 = -1."
    ),
    "thm-3-individual": ("shared-goal-2x3",
        "Two agents on {0, 1, 2}, goals {1, 2}, goal 1 holds one agent at a time; R_hat_M(1) = 1, R_hat_M(2) = 0 "
        "for both; penalty -6. g = (1, 1) is individually but not jointly reachable. At s = (0, 0), a = (alt1, "
        "alt1) (a self-loop, -2): in the background task the best continuation ends one agent on 1 and the other "
        "on 2 with the penalty, V-bar*_MB = -6, so Q-bar*_MB = -8 and the decomposition predicts -8 + 1 + 1 = -6. "
        "In M only one agent can collect R_hat(1) = 1: V-bar*_M = -6 + 1 = -5, Q-bar*_M = -2 - 5 = -7 != -6."
    ),
    "thm-5-proof-separation": ("tie-1x3",
        "One agent, state 0 --home--> goal 1 (goal 2 is never entered), step reward -1. M1: R_hat(1) = 0, "
        "R_hat(2) = -1; M2: R_hat(1) = -1, R_hat(2) = 0. Over both tasks R_min = -1, R_max = 0, D = 1, so the "
        "penalty is 1((-1 - 0) 1 - 1) = -2. From s' = 1 the agent sits on goal 1: g_r = (1) is reachable, "
        "g_u = (2) is not. Q~(s, g_r, home) = Q-bar*_M1 (= R_hat_M1(1) = 0) + (R_hat_M2(1) - R_hat_M1(1)) = "
        "0 - 1 = -1. Q~(s, g_u, home) = -2 (wrong goal) + (R_hat_M2(2) - R_hat_M1(2)) = -2 + 1 = -1. The two are "
        "equal, so the strict '<' fails; the maximum over all goals is still -1 = Q*_M2(0, home)."
    ),
}
