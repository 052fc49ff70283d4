"""``golemm-verify reproduce CASE``: re-run the check of a counterexample that ``check`` saved beside a report
(``reports/<claim>.case.json``: the claim of Section 3 / Appendix A.1, the world file and the run's settings),
and exit 1 when its verdict is not the one recorded in the case file."""

from __future__ import annotations

from pathlib import Path

from ..claims.base import Context
from ..claims.registry import get_claim
from ..core.errors import GolemmError, WorldFileError


def add_parser(subparsers) -> None:
    r = subparsers.add_parser("reproduce", help="re-run the check of a counterexample saved beside a report")
    r.add_argument("case", help="a reports/<claim>.case.json file")
    r.set_defaults(func=run)


CASE_FORMAT = "golemm-verify/case"
#: Keys of a version-1 case file, and the optional ones.
CASE_KEYS = ("format", "version", "claim", "world_file", "d_reading", "bounds_from", "penalty_override",
             "arithmetic", "expected_verdict")
CASE_OPTIONAL_KEYS = ("policy", "d_override")
#: Largest case file read (bytes).
MAX_CASE_FILE_BYTES = 64 * 2**20


def _case_error(path, message: str) -> WorldFileError:
    return WorldFileError(f"{path}: {message}", witness=str(path))


def _choice(doc, key: str, allowed, path):
    value = doc[key]
    if not isinstance(value, str) or value not in allowed:
        raise _case_error(path, f"key {key!r} must be one of {', '.join(map(repr, allowed))}, got {value!r}")
    return value


def _case_policy(value, world, path):
    """The joint world policy ``pi[s, g]`` of a case file: a |S| x |G| table of action indices."""
    import numpy as np

    shape = (world.n_states, world.n_joint_goals)
    ok = (isinstance(value, list) and len(value) == shape[0]
          and all(isinstance(row, list) and len(row) == shape[1] for row in value))
    if not ok:
        raise _case_error(path, f"key 'policy' must be a {shape[0]} x {shape[1]} (|S| x |G|) table of joint "
                                "action indices (rows of equal length)")
    flat = [x for row in value for x in row]
    bad = next((x for x in flat if type(x) is not int or not 0 <= x < world.n_actions), None)
    if bad is not None or any(type(x) is not int for x in flat):
        raise _case_error(path, f"key 'policy' must hold joint action indices 0..{world.n_actions - 1} "
                                f"(integers, not booleans or floats), got {bad!r}")
    return np.array(value, dtype=np.int64).reshape(shape)


def load_case(path) -> tuple[str, Context, str]:
    """``(claim id, context, expected verdict)`` from a ``.case.json`` file.

    Every key is checked: unknown keys, a non-string ``world_file`` (which must
    name a file beside the case file), an unknown ``bounds_from``, ``d_reading``
    or ``arithmetic``, a ragged or non-integer ``policy`` and a malformed
    ``d_override`` are refused with :class:`WorldFileError`, never guessed.
    """
    from ..claims.base import HOLDS, VIOLATED
    from ..core.arithmetic import ARITHMETICS, as_fraction
    from ..core.diameter import D_READINGS, OPTIMAL_EPISODE
    from ..files.world_file import load_world, read_bounded, strict_json

    path = Path(path)
    doc = strict_json(read_bounded(path, MAX_CASE_FILE_BYTES, "case file"), path, "JSON case file")
    if not isinstance(doc, dict) or doc.get("format") != CASE_FORMAT or doc.get("version") != 1 \
            or type(doc.get("version")) is not int:
        raise _case_error(path, f"not a {CASE_FORMAT} version 1 file")
    missing = [k for k in CASE_KEYS if k not in doc]
    if missing:
        raise _case_error(path, f"missing key {missing[0]!r}")
    unknown = sorted(k for k in doc if k not in CASE_KEYS + CASE_OPTIONAL_KEYS)
    if unknown:
        raise _case_error(path, f"unknown key(s) {', '.join(map(repr, unknown))}: a case file has only "
                                f"{', '.join(map(repr, CASE_KEYS + CASE_OPTIONAL_KEYS))}")
    name = doc["world_file"]
    if not isinstance(name, str) or not name or Path(name).name != name:
        raise _case_error(path, f"key 'world_file' must be the name of a world file beside the case file, "
                                f"got {name!r}")
    claim_id = doc["claim"]
    if not isinstance(claim_id, str):
        raise _case_error(path, f"key 'claim' must be a claim id (a string), got {claim_id!r}")
    get_claim(claim_id)
    d_reading = _choice(doc, "d_reading", (*D_READINGS, OPTIMAL_EPISODE), path)
    bounds_from = _choice(doc, "bounds_from", ("both", "task"), path)
    arithmetic = _choice(doc, "arithmetic", ARITHMETICS, path)
    expected = _choice(doc, "expected_verdict", (HOLDS, VIOLATED), path)
    penalty = doc["penalty_override"]
    if penalty is not None and (not isinstance(penalty, str)):
        raise _case_error(path, f"key 'penalty_override' must be null or a rational string, got {penalty!r}")
    try:
        penalty = None if penalty is None else as_fraction(penalty)
    except GolemmError as exc:
        raise _case_error(path, f"key 'penalty_override': {exc}") from None
    world, tasks = load_world(path.parent / name)
    if len(tasks) != 2:
        raise _case_error(path, "the world file must hold the two tasks M1 and M2")
    ctx = Context(world, tasks[0], tasks[1], d_reading=d_reading, bounds_from=bounds_from,
                  penalty_override=penalty, arithmetic=arithmetic)
    if "policy" in doc:
        ctx = ctx.with_override(policy=_case_policy(doc["policy"], world, path))
    if "d_override" in doc:
        value = doc["d_override"]
        if not (isinstance(value, list) and len(value) == 2 and type(value[0]) is int and value[0] >= 0
                and value[1] in (*D_READINGS, OPTIMAL_EPISODE)):
            raise _case_error(path, f"key 'd_override' must be [D, reading] with an integer D >= 0 and a reading "
                                    f"of D, got {value!r}")
        ctx = ctx.with_override(d_and_reading=(value[0], value[1]))
    return claim_id, ctx, expected


def run(args) -> int:
    claim_id, ctx, expected = load_case(args.case)
    claim = get_claim(claim_id)
    verdict = claim.check(ctx)
    label = "holds" if verdict.holds else "violated"
    print(f"{claim_id}: {label} on {ctx.world.name} ({verdict.checked} comparisons, {ctx.arithmetic} arithmetic)")
    for key, value in ctx.run_parameters().items():
        print(f"  {key}: {value}")
    if verdict.witness is not None:
        w = verdict.witness
        for key, value in w.location.items():
            print(f"  {key} = {value}")
        print(f"  {w.left_name} = {w.left}")
        print(f"  {w.right_name} = {w.right}")
        if w.detail:
            print(f"  {w.detail}")
    print(f"recorded in the case file: {expected}")
    return 0 if label == expected else 1

