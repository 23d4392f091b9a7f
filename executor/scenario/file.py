"""Scenario files (TOML): the object, the planner's and hand's settings, the execution.

Every key, unit and default is in docs/scenarios.md. Paths are relative to the
scenario file. Any problem (neither or both of ``object.mesh`` and ``object.urdf``,
an unknown key, a wrong type, a missing file) is an :class:`InputError` naming the key.
"""

from __future__ import annotations

import math
import sys
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from executor.forces.grasp_map import STANDARD_GRAVITY
from executor.forces.problem import MAX_LOAD
from executor.plans.object_pose import check_pose_values
from executor.sim.types import Disturbance, SimSettings, disturbance_steps
from fcgrasp.errors import InputError
from fcgrasp.limits import check_mu

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

DEFAULT_MU = 0.5
DEFAULT_TOP_K = 6
DEFAULT_SECURITY_DISTANCE = 0.005
DEFAULT_F_MIN = 0.5
DEFAULT_F_MAX = 20.0

MAX_TIME_STEP = 1.0 / 2000.0
"""s: the longest step at which the hand closes onto its planned contacts. At 0.75 ms to 5 ms
the fingertips end millimetres off them (docs/execution.md, "Time step and solver
iterations"), and every shipped scenario fails as "not the planned grasp"."""
MAX_STEPS = 1_000_000
"""Simulation steps of one run (the default run takes 7,800, ~3 s)."""
MAX_LIFT = 1.0
"""m: the palm rises ``lift_height`` in ``lift_time`` (1 s)."""

_NUMBER = (int, float)
_SCHEMA: dict[str, dict[str, tuple]] = {
    "object": {
        "mesh": (str,),
        "urdf": (str,),
        "scale": _NUMBER,
        "mass": _NUMBER,
        "mu": _NUMBER,
        "pose": (str, list),
        "angle_tolerance": _NUMBER,
    },
    "planner": {"top_k": (int,), "security_distance": _NUMBER},
    "hand": {"urdf": (str,), "f_min": _NUMBER, "f_max": _NUMBER},
    "execution": {
        "time_step": _NUMBER,
        "solver_iterations": (int,),
        "lift_height": _NUMBER,
        "hold_time": _NUMBER,
        "log_every": (int,),
        "state_logs": (bool,),
        "disturbances": (list,),
    },
}
_TOP = {"name": (str,), "description": (str,)}
_DISTURBANCE = {"force": (list,), "torque": (list,), "start": _NUMBER, "duration": _NUMBER}


@dataclass(frozen=True)
class Scenario:
    """A parsed scenario: SI units, paths resolved; ``mass`` None = the URDF's ``<inertial>``
    mass for an ``object.urdf`` that gives one, else volume x 700 kg/m³.

    ``mesh`` is the object's file, a mesh or (``mesh_key`` "object.urdf") an object URDF;
    ``urdf`` is the hand's. ``angle_tolerance`` is in radians (the file gives degrees);
    None = the loader's default.
    """

    path: Path
    name: str
    mesh: Path
    scale: float
    mass: float | None
    mu: float
    pose: tuple[float, ...] | None
    angle_tolerance: float | None
    top_k: int
    security_distance: float
    urdf: Path | None
    f_min: float
    f_max: float
    settings: SimSettings
    mesh_key: str = "object.mesh"
    """The key that named ``mesh``: "object.mesh" or "object.urdf"."""

    @property
    def object_urdf(self) -> Path | None:
        """The object's URDF, None when the scenario gives a mesh."""
        return self.mesh if self.mesh_key == "object.urdf" else None


def _check_type(key: str, value, types: tuple) -> None:
    if (isinstance(value, bool) and bool not in types) or not isinstance(value, types):
        names = " or ".join(
            {"str": "a string", "int": "an integer", "float": "a number", "list": "a list",
             "bool": "true or false"}[t.__name__]
            for t in types
        )  # fmt: skip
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
    if not all(math.isfinite(v) for v in value):
        raise InputError(f"scenario key {key!r}: expected finite numbers, got {value!r}")
    return tuple(float(v) for v in value)


def _at_most(key: str, value: float, limit: float, unit: str, why: str) -> float:
    if value > limit:
        raise InputError(
            f"scenario key {key!r}: at most {limit:.6g}{unit} ({why}), got {value:g}{unit}"
        )
    return value


def _file(key: str, path: Path) -> Path:
    if path.is_dir():
        raise InputError(f"scenario key {key!r}: {path} is a directory, not a file")
    if not path.is_file():
        raise InputError(f"scenario key {key!r}: no such file {path}")
    return path


def _at_least_one(key: str, value: int) -> int:
    if value < 1:
        raise InputError(f"scenario key {key!r}: expected at least 1, got {value}")
    return int(value)


def _check_duration(settings: SimSettings) -> None:
    """The run's simulated time (fixed phases plus hold) in at most MAX_STEPS steps."""
    seconds = (
        settings.settle_time
        + settings.close_time
        + settings.squeeze_time
        + settings.lift_time
        + settings.hold_time
    )
    steps = seconds / settings.time_step
    if steps > MAX_STEPS:
        raise InputError(
            f"scenario keys 'execution.hold_time' and 'execution.time_step': {seconds:g} s "
            f"simulated in steps of {settings.time_step:g} s is {steps:.3g} steps, more than "
            f"{MAX_STEPS:g} (shorten hold_time or lengthen time_step)"
        )


def _mu(value: float) -> float:
    """The friction coefficient as the planner takes it (:func:`fcgrasp.limits.check_mu`)."""
    value = _positive("object.mu", value)  # its message names the key already
    try:
        return check_mu(value)
    except InputError as error:
        raise InputError(f"scenario key 'object.mu': {error}") from None


def _angle_tolerance(degrees: float) -> float:
    """Degrees in [0, 90) as ``fcgrasp plan --angle-tolerance`` takes them, to radians."""
    if not (math.isfinite(degrees) and 0 <= degrees < 90):
        raise InputError(
            f"scenario key 'object.angle_tolerance': expected degrees in [0, 90), got {degrees!r}"
        )
    return math.radians(degrees)


def _mass(value: float) -> float:
    """The scenario's mass: positive, and a weight the force QP can take."""
    return check_mass(_positive("object.mass", value), "scenario key 'object.mass'")


MIN_MASS = 1e-3
"""kg: the least mass a run takes. A tiny one (1e-300 kg) became 0 in PyBullet, which makes
a body of mass 0 static: the object stood fixed in the air whatever the hand did."""


def check_mass(mass: float, what: str) -> float:
    """A mass of at least :data:`MIN_MASS` whose weight the force QP can take (MAX_LOAD
    newtons); ``what`` names it."""
    if mass < MIN_MASS:
        raise InputError(
            f"{what}: {mass:g} kg is less than the least mass a run takes, {MIN_MASS:g} kg (1 g)"
        )
    weight = mass * abs(STANDARD_GRAVITY[2])
    if weight > MAX_LOAD:
        raise InputError(
            f"{what}: {mass:g} kg weighs {weight:.4g} N, more than the force QP's {MAX_LOAD:g} N"
        )
    return mass


def _magnitude(key: str, vector: tuple[float, ...], unit: str) -> tuple[float, ...]:
    """A force (N) or torque (N m) no larger than the force QP's loads (MAX_LOAD)."""
    size = math.hypot(*vector)
    if size > MAX_LOAD:
        raise InputError(
            f"scenario key {key!r}: its magnitude is {size:.4g} {unit}, more than the force "
            f"QP's {MAX_LOAD:g} {unit}"
        )
    return vector


def _disturbances(raw: list, time_step: float) -> tuple[Disturbance, ...]:
    """Each disturbance's wrench, start (default 0) and duration (required, >= one step)."""
    out = []
    for k, item in enumerate(raw):
        key = f"execution.disturbances[{k}]"
        if not isinstance(item, dict):
            raise InputError(
                f"scenario key {key!r}: expected a table {{force, torque, start, duration}}"
            )
        for name, value in item.items():
            if name not in _DISTURBANCE:
                raise InputError(f"scenario: unknown key {key + '.' + name!r}")
            _check_type(f"{key}.{name}", value, _DISTURBANCE[name])
        force = _vector(f"{key}.force", item.get("force", [0, 0, 0]), 3)
        torque = _vector(f"{key}.torque", item.get("torque", [0, 0, 0]), 3)
        if "duration" not in item:  # a default of 0 made a disturbance that never acted
            raise InputError(
                f"scenario key {key + '.duration'!r} is missing: how long it acts (s, > 0)"
            )
        duration = _positive(f"{key}.duration", item["duration"])
        if duration < time_step * (1.0 - 1e-9):
            raise InputError(
                f"scenario key {key + '.duration'!r}: {duration:g} s is shorter than one time "
                f"step (execution.time_step = {time_step:g} s); PyBullet pushes for whole steps"
            )
        out.append(
            Disturbance(
                force=_magnitude(f"{key}.force", force, "N"),
                torque=_magnitude(f"{key}.torque", torque, "N m"),
                start=_positive(f"{key}.start", item.get("start", 0.0), zero_ok=True),
                duration=duration,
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


@contextmanager
def naming_file(path: Path):
    """Begin the one-line message of every InputError inside with the scenario file's name."""
    try:
        yield
    except InputError as error:
        if str(error).startswith(f"{path}:"):
            raise
        raise InputError(f"{path}: {error}") from None


def read_scenario_document(path: str | Path) -> dict:
    """A scenario file's TOML document, not yet validated (:func:`scenario_from_document`)."""
    path = Path(path)
    try:
        return tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise InputError(f"{path}: no such scenario file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"{path}: cannot read ({error})") from None
    except tomllib.TOMLDecodeError as error:
        raise InputError(f"{path}: not valid TOML ({error})") from None
    except RecursionError:
        raise InputError(f"{path}: not valid TOML (arrays or tables nested too deeply)") from None


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file; every error names the file and the key."""
    path = Path(path)
    with naming_file(path):
        return scenario_from_document(read_scenario_document(path), path)


def scenario_from_document(document: dict, path: Path) -> Scenario:
    """Validate a scenario document; ``path`` is the file its relative paths start from and
    whose stem is the default name (``fcgrasp batch --objects`` builds one per object from a
    template)."""
    _validate(document)
    obj = document.get("object", {})
    mesh_key, mesh = _object_file(path, obj)
    pose = obj.get("pose", "auto")
    if isinstance(pose, str):
        if pose != "auto":
            raise InputError(
                f"scenario key 'object.pose': expected 'auto' or 6 numbers, got {pose!r}"
            )
        pose = None
    else:
        pose = check_pose_values(_vector("object.pose", pose, 6), "scenario key 'object.pose'")
    planner, hand, execution = (document.get(k, {}) for k in ("planner", "hand", "execution"))
    urdf = None
    if "urdf" in hand:
        urdf = _file("hand.urdf", (path.parent / hand["urdf"]).resolve())
    defaults = SimSettings()
    top_k = planner.get("top_k", DEFAULT_TOP_K)
    if top_k < 1:
        raise InputError(f"scenario key 'planner.top_k': expected at least 1, got {top_k}")
    f_min = _positive("hand.f_min", hand.get("f_min", DEFAULT_F_MIN), zero_ok=True)
    f_max = _positive("hand.f_max", hand.get("f_max", DEFAULT_F_MAX))
    if f_min > f_max:
        raise InputError(f"scenario key 'hand.f_min': {f_min} N exceeds hand.f_max = {f_max} N")
    time_step = _at_most(
        "execution.time_step",
        _positive("execution.time_step", execution.get("time_step", defaults.time_step)),
        MAX_TIME_STEP,
        " s",
        "longer steps leave the fingertips off their contacts",
    )
    lift = _positive(
        "execution.lift_height", execution.get("lift_height", defaults.lift_height), True
    )
    settings = SimSettings(
        time_step=time_step,
        solver_iterations=_at_least_one(
            "execution.solver_iterations",
            execution.get("solver_iterations", defaults.solver_iterations),
        ),
        lift_height=_at_most(
            "execution.lift_height", lift, MAX_LIFT, " m", "the palm rises it in 1 s"
        ),
        hold_time=_positive(
            "execution.hold_time", execution.get("hold_time", defaults.hold_time), True
        ),
        log_every=_at_least_one(
            "execution.log_every", execution.get("log_every", defaults.log_every)
        ),
        state_logs=execution.get("state_logs", defaults.state_logs),
        disturbances=_disturbances(execution.get("disturbances", []), time_step),
    )
    _check_duration(settings)
    for k, d in enumerate(settings.disturbances):
        if d.start + d.duration > settings.hold_time + 1e-9:
            raise InputError(
                f"scenario key 'execution.disturbances[{k}]': it ends at "
                f"{d.start + d.duration:g} s, after the hold phase (hold_time = "
                f"{settings.hold_time:g} s)"
            )
    try:  # the steps the simulation will push in: at least one each, inside the hold
        disturbance_steps(settings)
    except InputError as error:
        raise InputError(f"scenario key 'execution.disturbances': {error}") from None
    mass = obj.get("mass")
    return Scenario(
        path=path,
        name=str(document.get("name", path.stem)),
        mesh=mesh,
        scale=_positive("object.scale", obj.get("scale", 1.0)),
        mass=None if mass is None else _mass(mass),
        mu=_mu(obj.get("mu", DEFAULT_MU)),
        pose=pose,
        angle_tolerance=(
            None if "angle_tolerance" not in obj else _angle_tolerance(obj["angle_tolerance"])
        ),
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
        mesh_key=mesh_key,
    )


def _object_file(path: Path, obj: dict) -> tuple[str, Path]:
    """The object's file and the key that names it: exactly one of object.mesh, object.urdf."""
    given = [key for key in ("mesh", "urdf") if key in obj]
    if not given:
        raise InputError(
            f"{path}: scenario key 'object.mesh' is missing (a mesh file; or 'object.urdf', "
            "an object URDF)"
        )
    if len(given) == 2:
        raise InputError(
            f"{path}: scenario keys 'object.mesh' and 'object.urdf' are both given; "
            "the object is one file, give one of them"
        )
    key = f"object.{given[0]}"
    file = _file(key, (path.parent / obj[given[0]]).resolve())
    is_urdf = file.suffix.lower() == ".urdf"
    if key == "object.urdf" and not is_urdf:
        raise InputError(
            f"scenario key 'object.urdf': expected a .urdf file, got {file.name} "
            "(a mesh goes in 'object.mesh')"
        )
    if key == "object.mesh" and is_urdf:
        raise InputError(
            f"scenario key 'object.mesh': {file.name} is a URDF; give it as 'object.urdf'"
        )
    return key, file
