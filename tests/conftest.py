"""Test configuration: Hypothesis settings profiles.

Loads the ``"golemm-ci"`` profile (60 derandomized examples, no deadline) unless
the environment variable ``HYPOTHESIS_PROFILE`` names another profile registered
by :func:`golemm_verify.instances.strategies.register_profiles` (``"golemm-dev"``,
``"golemm-thorough"``) or by Hypothesis itself.
"""

from __future__ import annotations

import os

from hypothesis import settings

from golemm_verify.instances.strategies import register_profiles

register_profiles()
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "golemm-ci"))
