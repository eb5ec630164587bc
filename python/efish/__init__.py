"""efish from Python: scenarios, runs, electric solves, the robot's dynamics, the convergence
reports and the calibration (docs/python.md).

    import efish
    s = efish.load_scenario("scenarios/default.yaml", set=["simulation.duration_s=10"])
    run = efish.run(s)                      # {"summary": dict, "timeseries": {column: array}}
    sol = efish.currents(s)                 # {"currents_A": {...}, ..., "mesh": {...}}

Bad input raises efish.InputError (a ValueError) with efish's one-line message.
"""
import json as _json
import os as _os

from . import _efish
from ._efish import Dynamics, InputError, Scenario

__all__ = ["InputError", "Scenario", "Dynamics", "load_scenario", "parse_scenario", "run",
           "currents", "convergence", "calibrate", "scenario_dict"]


def _path(value, name):
    """A path argument as text: a str or an os.PathLike, nothing else (None is not "None")."""
    if isinstance(value, (str, _os.PathLike)):
        return _os.fspath(value)
    raise TypeError(f"{name}: expected a path (str or os.PathLike), got {type(value).__name__}")


def _overrides(set):
    """`set` as a list of "key.path=value" strings: one string is one override."""
    if set is None:
        return []
    if isinstance(set, str):
        return [set]
    try:
        items = list(set)
    except TypeError:
        raise TypeError(f"set: expected \"key.path=value\" strings, got {type(set).__name__}") from None
    for x in items:
        if not isinstance(x, str):
            raise TypeError(f"set: expected \"key.path=value\" strings, got {type(x).__name__} {x!r}")
    return items


def load_scenario(path, set=()):
    """Reads a scenario file; `set`: overrides "key.path=value" (as `efish run --set`)."""
    return _efish.load_scenario(_path(path, "path"), _overrides(set))


def parse_scenario(text, source="<string>", set=()):
    """Parses scenario YAML text; `source` names it in messages."""
    if not isinstance(text, str):
        raise TypeError(f"text: expected the scenario's YAML text (str), got {type(text).__name__}")
    return _efish.parse_scenario(text, str(source), _overrides(set))


def _as_scenario(scenario, set=()):
    if isinstance(scenario, Scenario):
        set = _overrides(set)
        if set:  # the resolved scenario with more overrides
            return _efish.parse_scenario(scenario.yaml(), scenario.name, set)
        return scenario
    if not isinstance(scenario, (str, _os.PathLike)):
        raise TypeError(f"scenario: expected a Scenario or a path, got {type(scenario).__name__}")
    return load_scenario(scenario, set)


def scenario_dict(scenario):
    """The resolved scenario as nested dicts and lists (numbers as floats)."""
    import yaml  # python3-yaml, only for this helper
    return yaml.safe_load(_as_scenario(scenario).yaml())


def run(scenario, set=(), progress=False):
    """Runs the coupled simulation (as `efish run`, without files). `scenario`: a Scenario or a
    file. Returns {"summary": the summary.json dict, "timeseries": {column: numpy array}}.
    Ctrl-C stops it within a tenth of a second of wall time (after the tick under way) and
    raises KeyboardInterrupt."""
    r = _efish.run(_as_scenario(scenario, set), progress)
    return {"summary": _json.loads(r["summary_json"]), "timeseries": r["timeseries"]}


def _numbers(value, name, count, what):
    try:
        v = [float(x) for x in value]
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected {what}, got {value!r}") from None
    if len(v) != count:
        raise InputError(f"{name}: expected {what} ({count} numbers), got {len(v)}")
    return v


def _pose_overrides(pose, joints_deg):
    out = []
    if pose is not None:
        x, y, heading = _numbers(pose, "pose", 3, "(x_m, y_m, heading_deg) of the nose")
        out += [f"robot.start.position_m=[{x!r}, {y!r}]", f"robot.start.heading_deg={heading!r}"]
    if joints_deg is not None:
        q1, q2 = _numbers(joints_deg, "joints_deg", 2, "(q1, q2) [deg]")
        out.append(f"robot.joints_deg=[{q1!r}, {q2!r}]")
    return out


def currents(scenario, set=(), pose=None, joints_deg=None, field=None, field_z=None):
    """Solves the electric problem (as `efish currents`) with the robot at the scenario's start
    pose, or at pose=(x_m, y_m, heading_deg) of the nose with joints_deg=(q1, q2). Returns the
    report's dict plus "mesh" (arrays of the solved boundary mesh) and, with
    field=(x0, x1, nx, y0, y1, ny), "field" ({x_m, y_m, phi_V, ...: array}, x fastest)."""
    args = [] if field is None else [float(v) for v in field]
    set = _overrides(set) + _pose_overrides(pose, joints_deg)
    try:
        r = _efish.currents(_as_scenario(scenario, set), args,
                            float("nan") if field_z is None else float(field_z))
    except InputError as e:
        if pose is not None and "robot.start.position_m" in str(e):
            raise InputError(f"pose={tuple(pose)!r}: {e}") from None  # the key the caller gave
        raise
    out = _json.loads(r["report_json"])
    out["mesh"] = r["mesh"]
    if "field" in r:
        out["field"] = r["field"]
    return out


def convergence(what="bem", quick=False):
    """The BEM convergence report (`efish convergence bem|bem3d`) as the dict of its JSON."""
    return _json.loads(_efish.convergence(what, quick))


def calibrate(data, config=None):
    """Fits eta (and the configured sensor parameters) to a lab CSV (`efish calibrate`);
    returns the dict of calibration.json."""
    return _json.loads(_efish.calibrate(_path(data, "data"),
                                        "" if config is None else _path(config, "config")))
