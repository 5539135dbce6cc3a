"""The layer rule of docs/architecture.md, read from every module's imports with ast.

A module imports from its own subpackage and from the layers its subpackage
may use (LAYERS below, the same table as the subpackages' docstrings); no
module imports an underscore name from another subpackage; the BEM path and
the series never import each other. Imports inside functions count as well.
"""

import ast
import pathlib

import pytest

PACKAGE = pathlib.Path(__file__).resolve().parents[1] / "capbem"

BOTTOM = {"errors", "_version", "calculus"}
#: what each part of capbem may import besides itself
LAYERS = {
    "errors": set(),
    "_version": set(),
    "calculus": {"errors"},
    "model": {"calculus", "errors"},
    "bem": {"model", "calculus", "errors"},
    "series": {"calculus", "errors"},
    "reference": {"calculus", "errors"},
    "scene": {"model", "calculus", "errors"},
    "equilibrium": {"bem", "model", "calculus", "errors"},
    "rough": {"equilibrium", "reference", "model", "calculus", "errors"},
    "api": {"equilibrium", "series", "reference", "scene", "model", "calculus", "errors", "_version", "rough"},
    "apps": {"api", "equilibrium", "series", "reference", "scene", "model", "calculus", "errors", "_version", "rough"},
    "__init__": {"api", "equilibrium", "scene", "model", "errors", "_version"},
}


def part_of(path):
    """The layer a file belongs to: its top-level subpackage or module below capbem/."""
    rel = path.relative_to(PACKAGE)
    return rel.parts[0] if len(rel.parts) > 1 else rel.stem


def module_name(path):
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports(path):
    """(imported module, imported names, line) of every import in the file, resolved to absolute names."""
    tree = ast.parse(path.read_text(), filename=str(path))
    here = module_name(path).split(".")
    package = here if path.name == "__init__.py" else here[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, (), node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module
            yield mod, tuple(a.name for a in node.names), node.lineno


def violations(path):
    """Every forbidden import of one file, as readable strings."""
    mine = part_of(path)
    allowed = LAYERS[mine] | {mine}
    out = []
    for mod, names, line in imports(path):
        parts = mod.split(".")
        if parts[0] != "capbem":
            continue
        if len(parts) == 1:
            # `from capbem import x`: x is a subpackage or a module of capbem
            targets = [(n, n) for n in names]
        else:
            targets = [(parts[1], n) for n in names] or [(parts[1], "")]
            if not names:
                targets = [(parts[1], "")]
        for target, name in targets:
            where = f"{path.relative_to(PACKAGE.parent)}:{line}"
            if target not in allowed:
                out.append(f"{where}: {mine} may not import capbem.{target}")
            submodule_private = any(p.startswith("_") and p != "__init__" for p in parts[2:])
            crossing = target != mine and target not in BOTTOM - {"calculus"}
            if crossing and (name.startswith("_") or submodule_private):
                out.append(f"{where}: underscore name {mod}.{name or ''} imported across subpackages")
    return out


MODULES = sorted(PACKAGE.rglob("*.py"))


def test_every_module_belongs_to_a_layer():
    unknown = {part_of(p) for p in MODULES} - LAYERS.keys()
    assert not unknown, f"modules outside the layer table: {unknown}"


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_imports_follow_the_layers(path):
    assert violations(path) == []


def test_bem_and_series_never_meet():
    # the cross-check means something only if neither side can see the other
    assert not {"series", "reference"} & (LAYERS["bem"] | LAYERS["equilibrium"])
    for independent in ("series", "reference"):
        assert not LAYERS[independent] & {"bem", "equilibrium", "api", "apps", "scene"}


def test_the_checker_catches_a_forbidden_import(tmp_path, monkeypatch):
    # a BEM module that imports the series, and an app that imports an underscore name across layers
    fake = tmp_path / "capbem"
    (fake / "bem").mkdir(parents=True)
    (fake / "apps").mkdir()
    bad_bem = fake / "bem" / "leak.py"
    bad_bem.write_text("from capbem.series import terms\nfrom ..equilibrium.ladder import solve_at\n")
    bad_app = fake / "apps" / "leak.py"
    bad_app.write_text("def f():\n    from capbem.api.run import _bem\n")
    monkeypatch.setattr(__import__(__name__), "PACKAGE", fake)
    found_bem = violations(bad_bem)
    assert any("bem may not import capbem.series" in v for v in found_bem)
    assert any("bem may not import capbem.equilibrium" in v for v in found_bem)
    assert any("underscore name capbem.api.run._bem" in v for v in violations(bad_app))
