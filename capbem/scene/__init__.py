"""Scenes: the TOML reader, its sections and validation, the frozen Scene and the built-in scenes.

Owns the parsing of a scene file, once, into frozen dataclasses (``validate``
for the typed key readers, ``punch`` for the [punch] profiles and their table
files, ``sections`` for the [solid], [liquid], [load],
[sweep], [map], [effects] and [numerics] tables, ``scene`` for ``Scene`` and
its dimensionless ``Problem``), with every error a ``SceneError`` that names
the key. It may import ``capbem.model``, ``capbem.calculus`` and
``capbem.errors``; after it, no dicts travel.
"""
