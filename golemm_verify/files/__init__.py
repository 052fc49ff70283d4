"""File formats: worlds and solutions (:mod:`.world_file`), other implementations' answers and index maps
(:mod:`.answers`), sweep stores and the resumable runner that fills them (:mod:`.sweep`).

Every reader is bounded (size, depth, digits) and refuses what it does not understand with a named error;
every writer is atomic (:func:`.world_file.write_atomic`).  See ``docs/file-format.md``.
"""
