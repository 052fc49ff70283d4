"""Learned GOL and its baselines, judged by the exact oracle (Section 4; Appendix A.2-A.3).

Beside the chain worlds -> exact solutions -> claims -> reports, this layer
learns from the same tables the oracle solves and is judged by its exact
solutions:

* :mod:`.simulator` -- the world's and task's tables the learners step through;
* :mod:`.storage` -- where a learned WVF stores its values (Theorems 6 and 7);
* :mod:`.kernels` -- the compiled hot loops (numba when installed);
* :mod:`.learners` -- GOL (Algorithm 1), CQL and IQL, with every decision the paper leaves open;
* :mod:`.evaluation` -- greedy policies judged by exact returns; steps until optimal convergence;
* :mod:`.validation` -- entry-wise errors by kind, zero-shot inference (Theorem 5) and its failures;
* :mod:`.sweep` -- resumable, parallel and distributed runs of an experiment;
* :mod:`.experiments` / :mod:`.analysis` -- Figures 3(a), 3(b) and 4 as data, and their reports.
"""

from .evaluation import GOL_CRITERIA, LearningCurve, Oracle, evaluation_starts, greedy_optimal, learn_until_optimal
from .learners import (
    ALGORITHMS,
    LearningConfig,
    LearningConfigError,
    init_cql,
    init_gol,
    init_iql,
    train,
)
from .simulator import Simulator
from .storage import predicted_value_count, storage_plan
from .validation import validate, zero_shot_q, zero_shot_report

__all__ = [
    "ALGORITHMS",
    "GOL_CRITERIA",
    "LearningConfig",
    "LearningConfigError",
    "LearningCurve",
    "Oracle",
    "Simulator",
    "evaluation_starts",
    "greedy_optimal",
    "init_cql",
    "init_gol",
    "init_iql",
    "learn_until_optimal",
    "predicted_value_count",
    "storage_plan",
    "train",
    "validate",
    "zero_shot_q",
    "zero_shot_report",
]
