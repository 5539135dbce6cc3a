"""Scenes: the TOML reader, its sections and validation, the frozen Scene and the built-in scenes.

Owns the parsing of a scene file, once, into frozen dataclasses (``validate``
for the typed key readers, ``punch`` for the [punch] profiles and their table
files, ``sections`` for the [solid], [liquid], [load],
[sweep], [effects] and [numerics] tables, ``axes`` for the scene quantities a
sweep or map axis runs over, the [map] axes and records, ``surface`` for the
[surface] table of a rough surface, ``quantities`` for scenes with quantities
overridden (``with_values``, ``problem_at``), ``scene`` for ``Scene`` and
its dimensionless ``Problem``), with every error a ``SceneError`` that names
the key. It may import ``capbem.model``, ``capbem.calculus`` and
``capbem.errors``; after it, no dicts travel.
"""
