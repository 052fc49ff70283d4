"""File formats: worlds and solutions (:mod:`.world_file`, the documented path, re-exporting
:mod:`.world_format` and :mod:`.solution_file`), other implementations' answers and index maps
(:mod:`.answers`), sweep stores and the resumable runner that fills them (:mod:`.sweep`).

Every reader is bounded (size, depth, digits; :mod:`.atomic`, :mod:`._json`) and refuses what it does not
understand with a named error; every writer is atomic (:func:`.atomic.write_atomic`).  See
``docs/file-format.md``.
"""
