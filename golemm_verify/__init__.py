"""golemm-verify: exact oracle and machine-checked claims for the GOLeMM paper."""

from .errors import *  # noqa: F401,F403
from .world import RewardBounds, Task, World, build_world  # noqa: F401

__version__ = "0.1.0"
