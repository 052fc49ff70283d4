"""The oracle's core: the paper's mathematics, exactly.

* :mod:`.world` -- the world model of Section 2 (joint states, ``next_state``, background rewards, goals,
  termination) and its validation; :mod:`.worlds` -- the ring, grid and random builders;
* :mod:`.rewards` -- terminal and extended rewards (Definitions 1-2), the penalty bound;
* :mod:`.reachability` -- the readings of ``G_R(s, a)``; :mod:`.diameter` -- the readings of ``D``;
* :mod:`.solve` (the plain reference) and :mod:`.fastsolve` (the layered compiled solver) -- exact ``Q*``,
  ``V*`` and the world value function (Definition 3), returned as :mod:`.solution` tables;
* :mod:`.symmetry` -- agent permutations and the conditions under which Theorem 7 may be used;
* :mod:`.policies` -- greedy policies and rollouts;
* :mod:`.arithmetic` -- the float and exact arithmetics; :mod:`.errors` -- every named error.

Nothing here imports from another folder of the package.
"""
