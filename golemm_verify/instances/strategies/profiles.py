"""The Hypothesis settings profiles of golemm-verify's own runs (dev, CI, thorough)."""

from __future__ import annotations

from hypothesis import HealthCheck, settings


def register_profiles() -> None:
    """Register the Hypothesis settings profiles ``"golemm-dev"``, ``"golemm-ci"`` and ``"golemm-thorough"``.

    Nothing is loaded, and the active settings do not change: ``tests/conftest.py``
    loads ``"golemm-ci"`` unless the environment variable ``HYPOTHESIS_PROFILE``
    names another profile.  The names carry a ``golemm-`` prefix because
    Hypothesis has built-in ``"default"`` and ``"ci"`` profiles and loads its
    ``"ci"`` profile itself when it detects a CI service (the ``CI`` environment
    variable); re-registering the active profile would change the settings of
    whoever calls this.

    ``"golemm-dev"``
        ``max_examples=30``: quick local runs; the default deadline stays on so
        that a slow strategy or check is noticed.
    ``"golemm-ci"``
        ``max_examples=60``, ``deadline=None``, ``derandomize=True``,
        ``database=None``, ``print_blob=True``.  CI must not flake: a run of
        ``.ci/run`` is all-or-nothing, so every CI run explores the same
        examples (derandomized), a failure reproduces locally under the same
        profile, and exact solves whose time varies with the machine never
        trip a deadline.  CI starts from a fresh clone, so an example database
        would be useless; ``print_blob`` prints the reproduction blob.  Fresh
        exploration is the job of ``"golemm-thorough"``.
    ``"golemm-thorough"``
        ``max_examples=1000``, ``deadline=None``: random, for hunting
        counterexamples by hand or in a scheduled sweep.

    >>> from hypothesis import settings
    >>> before = repr(settings())
    >>> register_profiles()
    >>> settings.get_profile("golemm-ci").max_examples, repr(settings()) == before
    (60, True)
    """
    settings.register_profile("golemm-dev", max_examples=30)
    settings.register_profile(
        "golemm-ci",
        max_examples=60,
        deadline=None,
        derandomize=True,
        database=None,
        print_blob=True,
        suppress_health_check=[HealthCheck.too_slow],
    )
    settings.register_profile("golemm-thorough", max_examples=1000, deadline=None)
