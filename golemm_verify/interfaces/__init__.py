"""Interfaces for other implementations: answers judged against the oracle, world export, environments.

* :mod:`.answers` reads another implementation's answer (a task's ``Q[s, a]``, a
  world value function ``Q-bar[s, g, a]``, ``V`` tables or a deterministic
  policy) from ``.npy``, ``.npz``, CSV or JSON, lined up with our state,
  joint-goal and joint-action order by an index map or by labels.
* :mod:`.compare` judges an answer against the exact solution (``golemm-verify compare``):
  :func:`.compare.judge` returns a ``Judgement`` and never raises for a wrong answer (the
  non-raising API); per task it holds the verdicts ``values``, ``policy`` and ``zero-shot policy``.
* :mod:`.testing` is the test kit: the same judgement as assertions (``raise_on_failure=False``
  returns it; a failure carries it as ``.judgement``), with Hypothesis strategies, and
  :mod:`.pytest_plugin` its fixtures.
* :mod:`.export` writes built-in and named claim-instance worlds as world files
  (``golemm-verify export``).
* :mod:`.gym_env` and :mod:`.pettingzoo_env` (optional extra ``adapters``) run
  other code on exactly our worlds.

Nothing in the chain world -> solve -> claims -> reports imports this package.
"""
