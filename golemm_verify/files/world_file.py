"""Versioned files for worlds, tasks and solutions (format described in ``docs/file-format.md``).

This is the documented path of the file formats: it re-exports the names of the modules that implement
them, :mod:`.world_format` (world files), :mod:`.solution_file` (solution files), :mod:`.atomic` (atomic
writes, bounded reads of regular files) and :mod:`._json` (strict, bounded JSON).

World files
-----------
A world file is UTF-8 JSON with the format id ``"golemm-verify/world"`` and
``"version": 1``.  It stores the background CM-MDP ``M_B`` of Section 2
exactly: every agent's local-state labels (tuples become JSON lists and are
restored as tuples), action names, goal sets ``G^i`` (as labels), the joint
states (rows of local-state indices), the transition table ``P(s, a)`` and the
background rewards ``R_B^i(s, a, P(s, a))`` as exact rational strings such as
``"-1/100"``.  Optionally it carries tasks (per-agent terminal rewards
``R_hat^i``, Section 2) and reward bounds ``[r_min, r_max]``.

* :func:`save_world` writes a file atomically (temporary file in the same
  directory, then :func:`os.replace`) and never silently overwrites a file
  with different contents.
* :func:`load_world` returns ``(World, [Task, ...])``; :func:`read_world_file`
  also returns the stored reward bounds.  A malformed file raises
  :class:`~golemm_verify.core.errors.WorldFileError` naming the path, the key and
  the bad value; a well-formed file describing a world that breaks the paper's
  assumptions raises the :class:`~golemm_verify.core.errors.InvalidWorldError`
  subclass that :class:`~golemm_verify.core.world.World` raises, its message
  prefixed with the path.
* Reading is bounded and strict: a file of more than :data:`MAX_WORLD_FILE_BYTES`
  bytes, more joint states than ``max_joint_states``, an integer of more than
  :data:`MAX_JSON_INT_DIGITS` digits, labels nested deeper than
  :data:`MAX_LABEL_DEPTH`, a duplicate key, ``NaN``, ``true`` where an index is
  expected, and labels that JSON keeps apart but Python equates (``0`` and
  ``false``, ``1`` and ``1.0``) are all refused, never guessed.

Solution files
--------------
A solution file is a NumPy ``.npz`` archive (format id
``"golemm-verify/solution"``, version 1) holding the raw arrays of a
:class:`~golemm_verify.core.solve.TaskSolution` (``Q*``, ``V*``) or a
:class:`~golemm_verify.core.solve.WVFSolution` (``Q-bar*``, ``V-bar*`` of
Definition 3), their denominator, the arithmetic, the penalty ``R~_min``, the
joint-goal table and an embedded copy of the world file's JSON.  Exact
numerators that do not fit ``int64`` are stored as decimal strings, so the
archive never needs pickle.  See :func:`save_solution` and :func:`load_solution`.

>>> import tempfile, pathlib
>>> from golemm_verify.core.world import Task
>>> from golemm_verify.core.worlds import ring_world
>>> w = ring_world(n_agents=2, ring_size=3, goals=((0,), (1,)))
>>> t = Task.from_rewards(w, [[1], [1]], name="both")
>>> with tempfile.TemporaryDirectory() as d:
...     path = save_world(pathlib.Path(d) / "ring.json", w, [t])
...     w2, tasks = load_world(path)
>>> (w2.n_states, w2.local_states[1][3], tasks[0].goal_reward)
(16, (1, True), ((Fraction(1, 1),), (Fraction(1, 1),)))
"""

# re-exported: ``golemm_verify.files.world_file`` (and the old ``golemm_verify.world_file``) is the documented path
from ._errors import _fail  # noqa: F401
from ._json import MAX_JSON_INT_DIGITS, _DuplicateKey, _unique_keys, strict_json  # noqa: F401
from .atomic import (  # noqa: F401
    _prepare_target,
    file_kind,
    open_regular,
    read_bounded,
    signals_held,
    write_atomic,
    write_target,
)
from .solution_file import (  # noqa: F401
    MAX_NPY_HEADER_BYTES,
    MAX_SOLUTION_MEMBER_BYTES,
    SOLUTION_FORMAT,
    SOLUTION_KEYS,
    SOLUTION_VERSION,
    SolutionFile,
    load_solution,
    read_npy,
    save_solution,
)
from .world_format import (  # noqa: F401
    MAX_LABEL_DEPTH,
    MAX_WORLD_FILE_BYTES,
    WORLD_FORMAT,
    WORLD_KEYS,
    WORLD_OPTIONAL_KEYS,
    WORLD_VERSION,
    WorldFile,
    decode_label,
    dumps_world,
    encode_label,
    load_world,
    loads_world,
    rational_string,
    read_world_file,
    save_world,
    task_from_dict,
    task_to_dict,
    world_from_dict,
    world_schema,
    world_to_dict,
)
