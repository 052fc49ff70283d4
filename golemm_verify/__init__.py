"""golemm-verify: exact oracle and machine-checked claims for the GOLeMM paper.

The package is layered; each folder imports only from the folders above it in this list
(``tests/test_layers.py`` fails on an import that breaks the order or closes a circle):

* :mod:`.core` -- the oracle: worlds and their builders, rewards (Definitions 1-2), reachability,
  the diameter readings, the exact and layered solvers, policies, zero-shot inference, agent permutations;
* :mod:`.files` -- the file formats: worlds, solutions, other implementations' answers, sweep stores
  (and the resumable runner that fills them);
* :mod:`.instances` -- the worlds the checks run on: the named catalogue and the Hypothesis strategies;
* :mod:`.claims`, :mod:`.learning`, :mod:`.interfaces` -- side by side, none importing another: the
  paper's claims and their reports; learned GOL and its baselines; the oracle for other code
  (compare, test kit, environments, Storm);
* :mod:`.cli` -- the ``golemm-verify`` command, one module per verb.

Modules that lived at the top level before keep their import paths (:mod:`._moved`).
"""

from . import _moved

_moved.install()

from .core.errors import *  # noqa: E402,F401,F403
from .core.world import RewardBounds, Task, World, build_world  # noqa: E402,F401

__version__ = "0.1.0"
