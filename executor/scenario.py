"""Scenario files (TOML): the object, the planner's and hand's settings, the execution.

Every key, unit and default is in docs/scenarios.md. Paths are relative to the
scenario file. Any problem (missing ``object.mesh``, an unknown key, a wrong
type, a missing file) is an :class:`InputError` naming the key.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path

from executor.simulation import Disturbance, SimSettings
from fcgrasp.errors import InputError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

DEFAULT_MU = 0.5
DEFAULT_TOP_K = 6
DEFAULT_SECURITY_DISTANCE = 0.005
DEFAULT_F_MIN = 0.5
DEFAULT_F_MAX = 20.0

_NUMBER = (int, float)
_SCHEMA: dict[str, dict[str, tuple]] = {
    "object": {
        "mesh": (str,),
        "scale": _NUMBER,
        "mass": _NUMBER,
        "mu": _NUMBER,
        "pose": (str, list),
    },
    "planner": {"top_k": (int,), "security_distance": _NUMBER},
    "hand": {"urdf": (str,), "f_min": _NUMBER, "f_max": _NUMBER},
    "execution": {
        "time_step": _NUMBER,
        "solver_iterations": (int,),
        "lift_height": _NUMBER,
        "hold_time": _NUMBER,
        "log_every": (int,),
        "disturbances": (list,),
    },
}
_TOP = {"name": (str,), "description": (str,)}
_DISTURBANCE = {"force": (list,), "torque": (list,), "start": _NUMBER, "duration": _NUMBER}


@dataclass(frozen=True)
class Scenario:
    """A parsed scenario: SI units, paths resolved; ``mass`` None = volume x 700 kg/m³."""

    path: Path
    name: str
    mesh: Path
    scale: float
    mass: float | None
    mu: float
    pose: tuple[float, ...] | None
    top_k: int
    security_distance: float
    urdf: Path | None
    f_min: float
    f_max: float
    settings: SimSettings


def _check_type(key: str, value, types: tuple) -> None:
    if isinstance(value, bool) or not isinstance(value, types):
        names = " or ".join(
            {"str": "a string", "int": "an integer", "float": "a number", "list": "a list"}[
                t.__name__
            ]
            for t in types
        )
        raise InputError(f"scenario key {key!r}: expected {names}, got {value!r}")


def _positive(key: str, value: float, zero_ok: bool = False) -> float:
    value = float(value)
    if not math.isfinite(value) or value < 0 or (value == 0 and not zero_ok):
        bound = "non-negative" if zero_ok else "positive"
        raise InputError(f"scenario key {key!r}: expected a {bound} number, got {value!r}")
    return value


def _vector(key: str, value, length: int) -> tuple[float, ...]:
    if not isinstance(value, list) or len(value) != length:
        raise InputError(f"scenario key {key!r}: expected a list of {length} numbers")
    for item in value:
        _check_type(key, item, _NUMBER)
    return tuple(float(v) for v in value)


def _disturbances(raw: list) -> tuple[Disturbance, ...]:
    out = []
    for k, item in enumerate(raw):
        key = f"execution.disturbances[{k}]"
        if not isinstance(item, dict):
            raise InputError(
                f"scenario key {key!r}: expected a table {{force, torque, start, ...}}"
            )
        for name, value in item.items():
            if name not in _DISTURBANCE:
                raise InputError(f"scenario: unknown key {key + '.' + name!r}")
            _check_type(f"{key}.{name}", value, _DISTURBANCE[name])
        out.append(
            Disturbance(
                force=_vector(f"{key}.force", item.get("force", [0, 0, 0]), 3),
                torque=_vector(f"{key}.torque", item.get("torque", [0, 0, 0]), 3),
                start=_positive(f"{key}.start", item.get("start", 0.0), zero_ok=True),
                duration=_positive(f"{key}.duration", item.get("duration", 0.0), zero_ok=True),
            )
        )
    return tuple(out)


def _validate(document: dict) -> None:
    for section, value in document.items():
        if section in _TOP:
            _check_type(section, value, _TOP[section])
            continue
        if section not in _SCHEMA:
            raise InputError(f"scenario: unknown key {section!r}")
        if not isinstance(value, dict):
            raise InputError(f"scenario key {section!r}: expected a table [{section}]")
        for key, item in value.items():
            if key not in _SCHEMA[section]:
                raise InputError(f"scenario: unknown key {section + '.' + key!r}")
            _check_type(f"{section}.{key}", item, _SCHEMA[section][key])


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file."""
    path = Path(path)
    try:
        document = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise InputError(f"{path}: no such scenario file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"{path}: cannot read ({error})") from None
    except tomllib.TOMLDecodeError as error:
        raise InputError(f"{path}: not valid TOML ({error})") from None
    _validate(document)
    obj = document.get("object", {})
    if "mesh" not in obj:
        raise InputError(f"{path}: scenario key 'object.mesh' is missing")
    mesh = (path.parent / obj["mesh"]).resolve()
    if not mesh.is_file():
        raise InputError(f"scenario key 'object.mesh': no such file {mesh}")
    pose = obj.get("pose", "auto")
    if isinstance(pose, str):
        if pose != "auto":
            raise InputError(
                f"scenario key 'object.pose': expected 'auto' or 6 numbers, got {pose!r}"
            )
        pose = None
    else:
        pose = _vector("object.pose", pose, 6)
    planner, hand, execution = (document.get(k, {}) for k in ("planner", "hand", "execution"))
    urdf = None
    if "urdf" in hand:
        urdf = (path.parent / hand["urdf"]).resolve()
        if not urdf.is_file():
            raise InputError(f"scenario key 'hand.urdf': no such file {urdf}")
    defaults = SimSettings()
    top_k = planner.get("top_k", DEFAULT_TOP_K)
    if top_k < 1:
        raise InputError(f"scenario key 'planner.top_k': expected at least 1, got {top_k}")
    f_min = _positive("hand.f_min", hand.get("f_min", DEFAULT_F_MIN), zero_ok=True)
    f_max = _positive("hand.f_max", hand.get("f_max", DEFAULT_F_MAX))
    if f_min > f_max:
        raise InputError(f"scenario key 'hand.f_min': {f_min} N exceeds hand.f_max = {f_max} N")
    settings = SimSettings(
        time_step=_positive("execution.time_step", execution.get("time_step", defaults.time_step)),
        solver_iterations=int(execution.get("solver_iterations", defaults.solver_iterations)),
        lift_height=_positive(
            "execution.lift_height", execution.get("lift_height", defaults.lift_height), True
        ),
        hold_time=_positive(
            "execution.hold_time", execution.get("hold_time", defaults.hold_time), True
        ),
        log_every=int(execution.get("log_every", defaults.log_every)),
        disturbances=_disturbances(execution.get("disturbances", [])),
    )
    for k, d in enumerate(settings.disturbances):
        if d.start + d.duration > settings.hold_time + 1e-9:
            raise InputError(
                f"scenario key 'execution.disturbances[{k}]': it ends at "
                f"{d.start + d.duration:g} s, after the hold phase (hold_time = "
                f"{settings.hold_time:g} s)"
            )
    mass = obj.get("mass")
    return Scenario(
        path=path,
        name=str(document.get("name", path.stem)),
        mesh=mesh,
        scale=_positive("object.scale", obj.get("scale", 1.0)),
        mass=None if mass is None else _positive("object.mass", mass),
        mu=_positive("object.mu", obj.get("mu", DEFAULT_MU)),
        pose=pose,
        top_k=int(top_k),
        security_distance=_positive(
            "planner.security_distance",
            planner.get("security_distance", DEFAULT_SECURITY_DISTANCE),
            zero_ok=True,
        ),
        urdf=urdf,
        f_min=f_min,
        f_max=f_max,
        settings=settings,
    )
