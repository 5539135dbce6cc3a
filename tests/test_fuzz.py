"""Extreme magnitudes through the whole command line: an answer or a named error, nothing else.

Every numeric key of every section of a few example-like scenes (both unit
systems) is set to sign * 10**u with u log-uniform in [-300, 300], or to 0.
``capbem solve/sweep --json`` must exit 0, 2, 3 or 4, raise nothing, warn
nothing, and print no NaN or infinity.
"""

import contextlib
import io
import json
import math
import warnings

from hypothesis import HealthCheck, given, settings, strategies as st

from capbem.apps.cli import main

settings.register_profile("fuzz", max_examples=30, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

PAPER = {  # examples/paper_fig2.toml
    "units": "paper",
    "punch": {"profile": "power", "n": 1},
    "liquid": {"K": 1e-4, "V": 1e-4},
    "load": {"Q": 0.0},
    "numerics": {"method": "bem", "tol": 1e-5},
}
SI = {  # examples/power_n1_radius.toml
    "units": "si",
    "punch": {"profile": "power", "n": 1, "radius": 10e-6},
    "solid": {"E": 70e9, "nu": 0.17},
    "liquid": {"surface_tension": 0.072, "contact_angle": 0, "volume": 6e-22},
    "load": {"force": 0.0},
    "numerics": {"tol": 1e-5},
}
SI_A = {  # examples/power_n2_A.toml style, with the Kelvin control and a contact-radius load
    "units": "si",
    "punch": {"profile": "power", "n": 2, "A": 1e12},
    "solid": {"reduced_modulus": 7e10},
    "liquid": {"surface_tension": 0.072, "relative_humidity": 0.5, "temperature": 298.0, "molar_volume": 1.8e-5},
    "load": {"contact_radius": 1e-7},
    "numerics": {"tol": 1e-6},
}
PAPER_P0 = {
    "units": "paper",
    "punch": {"profile": "power", "n": 1.5},
    "liquid": {"K": 1e-3, "P0": 1e-2, "contact_angle": 20.0},
    "load": {"alpha": 0.05},
    "effects": {"azimuthal_curvature": True},
    "numerics": {"tol": 1e-6, "rings": 2, "degree": 6},
}
SWEEP = {
    "units": "si",
    "punch": {"profile": "sphere", "radius": 1e-5},
    "solid": {"E": 70e9, "nu": 0.17},
    "liquid": {"surface_tension": 0.072, "volume": 6e-22},
    "sweep": {"force": [-1e-6, 1e-6], "points": 2},
    "numerics": {"tol": 1e-5},
}
POLYNOMIAL = {
    "units": "si",
    "punch": {"profile": "polynomial", "terms": [[5e4, 2], [5e16, 4]]},
    "solid": {"E": 70e9, "nu": 0.17},
    "liquid": {"surface_tension": 0.072, "contact_angle": 30, "volume": 4e-22},
    "load": {"gamma": 0.3},
    "numerics": {"tol": 1e-5},
}
SCENES = [PAPER, SI, SI_A, PAPER_P0, SWEEP, POLYNOMIAL]
#: integer keys get integer magnitudes: a huge ring count is a (slow) valid request, not an edge case
INTEGER_KEYS = {"rings", "degree", "points"}


def _numeric_paths(node, path=()):
    """(path, index-or-None) of every number in a scene dict, array entries included."""
    for key, value in node.items():
        if isinstance(value, dict):
            yield from _numeric_paths(value, path + (key,))
        elif isinstance(value, list):
            for i, item in enumerate(value):
                if isinstance(item, list):
                    for j, _ in enumerate(item):
                        yield path + (key, i), j
                else:
                    yield path + (key,), i
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            yield path, key


def _toml_value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return repr(value)


def _toml(scene):
    lines = [f"units = {_toml_value(scene['units'])}"]
    for name, table in scene.items():
        if isinstance(table, dict):
            lines.append(f"[{name}]")
            lines += [f"{k} = {_toml_value(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


def _magnitude(integer):
    value = st.tuples(st.sampled_from((-1, 1)), st.floats(-300, 300)).map(lambda su: su[0] * 10.0 ** su[1])
    if integer:
        value = st.tuples(st.sampled_from((-1, 1)), st.floats(0, 3)).map(lambda su: su[0] * int(10.0 ** su[1]))
    return st.one_of(st.just(0 if integer else 0.0), value)


@st.composite
def extreme_scenes(draw):
    scene = json.loads(json.dumps(draw(st.sampled_from(SCENES))))
    paths = list(_numeric_paths(scene))
    for path, key in draw(st.lists(st.sampled_from(paths), min_size=1, max_size=3, unique=True)):
        node = scene
        for part in path:
            node = node[part]
        node[key] = draw(_magnitude(key in INTEGER_KEYS))
    return scene


def _no_non_finite(constant):
    raise AssertionError(f"the JSON output holds {constant}")


@settings(settings.get_profile("fuzz"))
@given(scene=extreme_scenes())
def test_extreme_magnitudes_end_in_an_answer_or_a_named_error(tmp_path, scene):
    path = tmp_path / "extreme.toml"
    path.write_text(_toml(scene))
    argv = ["solve", str(path), "--json"]
    if "sweep" in scene:
        argv = ["sweep", str(path), "--json", "-o", str(tmp_path / "curve.csv"), "--force"]
    out, err = io.StringIO(), io.StringIO()
    with warnings.catch_warnings(record=True) as caught, contextlib.redirect_stdout(out), \
            contextlib.redirect_stderr(err):
        warnings.simplefilter("always")
        code = main(argv)
    context = f"\n{_toml(scene)}stderr: {err.getvalue()}"
    assert code in (0, 2, 3, 4), context
    assert not caught, "\n".join(str(w.message) for w in caught) + context
    assert "Traceback" not in err.getvalue(), context
    if code == 0:
        result = json.loads(out.getvalue(), parse_constant=_no_non_finite)
        assert all(math.isfinite(x) for x in _numbers(result)), context
    else:
        assert err.getvalue().startswith("capbem: "), context


def _numbers(node):
    if isinstance(node, dict):
        for v in node.values():
            yield from _numbers(v)
    elif isinstance(node, list):
        for v in node:
            yield from _numbers(v)
    elif isinstance(node, float):
        yield node
