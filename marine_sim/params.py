"""The marine task's parameters: frozen dataclasses built from a scenario's ``task_params``.

Units are SI throughout: metres, seconds, metres per second, newtons, kilograms; angles
in degrees where the key says ``_deg``. The world spans ``[0, width] x [0, height]`` with
``x`` east and ``y`` north; directions are measured counter-clockwise from east (the
mathematical convention) and name where the water flows *to*.

Every key, with its default (the defaults are the scenario ``scenarios/marine.yaml``)::

    area:            {width: 600, height: 600}          # m
    duration_s:      900          # episode length (s); it also ends when nothing is left to do
    physics_dt_s:    0.5          # pymunk step (s)
    tick_period_s:   2.0          # the tree is ticked (and the sonar looks) every tick period,
                                  #   a whole multiple of the physics step
    current:
      speed:           0.3        # uniform drift (m/s)
      direction_deg:   90         # where the uniform drift flows to (deg, ccw from east)
      shear:           0.0        # along-flow speed gained per metre across the flow (1/s),
                                  #   measured from the area centre to the flow's left
      vortices:        []         # list of {x, y, radius, speed}: eddies whose tangential
                                  #   speed peaks at ``speed`` (m/s, + = counter-clockwise)
                                  #   at ``radius`` (m) and fades beyond
      tidal_period_s:  0          # 0: steady; else the uniform and shear parts are scaled by
      tidal_amplitude: 0.0        #   1 - a + a cos(2 pi t / T + phase): a = 1 reverses fully
      tidal_phase_deg: 0
      surface_factor:  1.25       # the current at the surface is this times the current below
                                  #   (wind drift); in between it is interpolated with depth
    vehicle:
      max_speed:        2.5       # speed through the water the controller commands (m/s)
      max_thrust:       260       # N, forward only
      mass:             150       # kg (including added mass)
      drag_linear:      15        # N per m/s of water-relative speed
      drag_quadratic:   20        # N per (m/s)^2
      turn_rate_deg_s:  30        # heading rate limit
      dive_time_s:      20        # surface -> submerged
      surface_time_s:   15        # submerged -> surface
      waypoint_radius:  8         # a waypoint counts as passed within this distance (m)
    sensor:                       # an all-round sonar (a disc), working only when submerged
      max_range:        70        # nothing is detected beyond (m); 0 disables the sensor
      r0:               40        # p_d(r) = p_max * exp(-(r / r0)^2) for r <= max_range
      p_max:            0.9
      false_alarm_rate: 0.02      # expected false alarms per look, uniform over the footprint
      sigma:            1.5       # position noise of a detection (m) ...
      sigma_per_m:      0.03      #   ... plus this much per metre of range
      confusion:                  # true kind -> probabilities of the reported label
        target:  {clutter: 0.06, target: 0.82, mine: 0.06, object: 0.06}
        mine:    {clutter: 0.06, target: 0.06, mine: 0.82, object: 0.06}
        object:  {clutter: 0.06, target: 0.06, mine: 0.06, object: 0.82}
        clutter: {clutter: 0.55, target: 0.15, mine: 0.15, object: 0.15}
    belief:
      found:         0.9          # a class is "found" at this posterior probability
      likely:        0.5          # "likely": P(something of interest) at least this
      prior:         {nothing: 0.55, target: 0.15, mine: 0.15, object: 0.15}
      clutter_share: 0.5          # share of the prior "nothing" that is physical clutter
                                  #   (the rest: an empty spot, i.e. a false alarm)
      gate:          8            # minimum association distance of a detection (m)
      drop:          0.98         # forget a contact once P(empty spot) reaches this
    entities:
      targets: 5                  # to report (at the surface, in comms); each count <= 10000
      mines:   5                  # armed, to disarm on the spot
      objects: 5                  # to pick up and take to the drop-off
      clutter: 8                  # looks like the others now and then
      radius:  1.0                # m
      margin:  30                 # kept from the area's edge (m)
      min_separation: 20          # between entities, when there is room (m)
    comms:    {x: 60, y: 540, radius: 100}   # reporting works inside this circle
    base:     {x: 300, y: 30}                # where the vehicle starts
    drop_off: {x: 540, y: 60, radius: 20}    # where objects are delivered
    roadmap:
      waypoints:    100           # PRM samples (jittered grid) besides base/comms/drop-off
                                  #   (at most 2000)
      k_nearest:    6             # each waypoint is joined to its k nearest (at most 100)
      margin:       20            # kept from the area's edge (m)
      visit_radius: 25            # a waypoint counts as visited within this distance (m)
    work:
      report_s:      10           # transmitting, once at the surface
      disarm_s:      30           # on the spot
      pick_up_s:     20
      drop_off_s:    10
      work_radius:   5            # how close to the spot the vehicle must hold (m)
      match_radius:  10           # a report/disarm/pick-up hits an entity this close (m)
      inspect_range: 15           # go_to_likely_target is done this close to the contact (m)

Validation errors name the key path: ``task_params.current.speed: expected a number >= 0,
got -1``. The vehicle can beat any current slower than its ``max_speed`` (it crabs at full
speed through the water): a current field whose worst case (uniform + shear at the far edge
+ every vortex at its peak, times ``surface_factor`` when that exceeds 1) reaches
``vehicle.max_speed`` is rejected. So the stated maximum current at depth is
``max_speed / surface_factor`` (2.0 m/s with the defaults): :attr:`MarineParams.max_current`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from bt_search.checks import (
    check_int,
    check_keys,
    check_mapping,
    check_number,
    check_probability,
    show,
    type_name,
)
from bt_search.errors import ScenarioError

KINDS = ("target", "mine", "object", "clutter")
"""Physical entity kinds (index = kind code)."""
LABELS = ("clutter", "target", "mine", "object")
"""What the sensor can report for a detection (index = label code)."""
CLASSES = ("nothing", "target", "mine", "object")
"""The belief's classes; ``nothing`` is clutter or an empty spot (a false alarm)."""

_ROOT = "task_params"


@dataclass(frozen=True)
class Zone:
    """A circle in the world (m)."""

    x: float
    y: float
    radius: float = 0.0


@dataclass(frozen=True)
class Vortex:
    """An eddy: tangential speed ``speed`` (m/s, + counter-clockwise) peaks at ``radius``."""

    x: float
    y: float
    radius: float
    speed: float


@dataclass(frozen=True)
class CurrentParams:
    speed: float = 0.3
    direction_deg: float = 90.0
    shear: float = 0.0
    vortices: tuple[Vortex, ...] = ()
    tidal_period_s: float = 0.0
    tidal_amplitude: float = 0.0
    tidal_phase_deg: float = 0.0
    surface_factor: float = 1.25

    def max_speed_bound(self, width: float, height: float) -> float:
        """An upper bound of the current's speed anywhere in the area, at any time, at depth."""
        half_diagonal = 0.5 * math.hypot(width, height)
        return (abs(self.speed) + abs(self.shear) * half_diagonal
                + sum(abs(v.speed) for v in self.vortices))


@dataclass(frozen=True)
class VehicleParams:
    max_speed: float = 2.5
    max_thrust: float = 260.0
    mass: float = 150.0
    drag_linear: float = 15.0
    drag_quadratic: float = 20.0
    turn_rate_deg_s: float = 30.0
    dive_time_s: float = 20.0
    surface_time_s: float = 15.0
    waypoint_radius: float = 8.0

    @property
    def terminal_speed(self) -> float:
        """The fastest the full thrust can push the vehicle through still water (m/s)."""
        a, b, c = self.drag_quadratic, self.drag_linear, -self.max_thrust
        if a == 0.0:
            return -c / b if b > 0 else math.inf
        return (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)

    @property
    def max_current(self) -> float:
        """The stated maximum current the vehicle can beat (exclusive): its ``max_speed``.

        Crabbing at full speed through the water, the ground speed towards a waypoint is
        ``d.c + sqrt((d.c)^2 - |c|^2 + max_speed^2)`` (d the unit direction, c the current),
        positive for every direction whenever ``|c| < max_speed``.
        """
        return self.max_speed


def _default_confusion() -> tuple[tuple[float, ...], ...]:
    return (
        (0.06, 0.82, 0.06, 0.06),  # target
        (0.06, 0.06, 0.82, 0.06),  # mine
        (0.06, 0.06, 0.06, 0.82),  # object
        (0.55, 0.15, 0.15, 0.15),  # clutter
    )


@dataclass(frozen=True)
class SensorParams:
    max_range: float = 70.0
    r0: float = 40.0
    p_max: float = 0.9
    false_alarm_rate: float = 0.02
    sigma: float = 1.5
    sigma_per_m: float = 0.03
    confusion: tuple[tuple[float, ...], ...] = field(default_factory=_default_confusion)
    """``confusion[kind][label]``: kinds in :data:`KINDS` order, labels in :data:`LABELS`."""

    def p_detect(self, r: float) -> float:
        """Detection probability of a thing at range ``r`` (m)."""
        if r > self.max_range:
            return 0.0
        q = r / self.r0
        return self.p_max * math.exp(-q * q)


@dataclass(frozen=True)
class BeliefParams:
    found: float = 0.9
    likely: float = 0.5
    prior: tuple[float, float, float, float] = (0.55, 0.15, 0.15, 0.15)
    """Over :data:`CLASSES`."""
    clutter_share: float = 0.5
    gate: float = 8.0
    drop: float = 0.98


@dataclass(frozen=True)
class EntityParams:
    targets: int = 5
    mines: int = 5
    objects: int = 5
    clutter: int = 8
    radius: float = 1.0
    margin: float = 30.0
    min_separation: float = 20.0

    def counts(self) -> tuple[int, int, int, int]:
        """Counts in :data:`KINDS` order."""
        return (self.targets, self.mines, self.objects, self.clutter)


@dataclass(frozen=True)
class RoadmapParams:
    waypoints: int = 100
    k_nearest: int = 6
    margin: float = 20.0
    visit_radius: float = 25.0


@dataclass(frozen=True)
class WorkParams:
    report_s: float = 10.0
    disarm_s: float = 30.0
    pick_up_s: float = 20.0
    drop_off_s: float = 10.0
    work_radius: float = 5.0
    match_radius: float = 10.0
    inspect_range: float = 15.0


@dataclass(frozen=True)
class MarineParams:
    """All the marine task's parameters (see the module docstring for keys and defaults)."""

    width: float = 600.0
    height: float = 600.0
    duration_s: float = 900.0
    physics_dt_s: float = 0.5
    tick_period_s: float = 2.0
    current: CurrentParams = field(default_factory=CurrentParams)
    vehicle: VehicleParams = field(default_factory=VehicleParams)
    sensor: SensorParams = field(default_factory=SensorParams)
    belief: BeliefParams = field(default_factory=BeliefParams)
    entities: EntityParams = field(default_factory=EntityParams)
    comms: Zone = Zone(60.0, 540.0, 100.0)
    base: Zone = Zone(300.0, 30.0)
    drop_off: Zone = Zone(540.0, 60.0, 20.0)
    roadmap: RoadmapParams = field(default_factory=RoadmapParams)
    work: WorkParams = field(default_factory=WorkParams)

    @property
    def steps_per_tick(self) -> int:
        return round(self.tick_period_s / self.physics_dt_s)

    @property
    def max_current(self) -> float:
        """The stated maximum current at depth (exclusive) the vehicle beats everywhere:
        ``vehicle.max_speed / max(1, current.surface_factor)`` (the current is stronger by
        the surface factor at the surface)."""
        return self.vehicle.max_current / max(1.0, self.current.surface_factor)

    @property
    def n_ticks(self) -> int:
        return math.floor(self.duration_s / self.tick_period_s + 1e-9)


# --- reading --------------------------------------------------------------------------------
class _Section:
    """Reads one mapping of ``task_params``, rejecting unknown keys."""

    def __init__(self, value: object, where: str, allowed: Sequence[str]):
        self.where = where
        self.data: Mapping[str, Any] = {} if value is None else check_mapping(value, where)
        check_keys(self.data, allowed, where)

    def path(self, key: str) -> str:
        return f"{self.where}.{key}"

    def has(self, key: str) -> bool:
        return key in self.data

    def num(self, key: str, default: float, *, minimum: float | None = 0.0,
            maximum: float | None = None, positive: bool = False) -> float:
        if key not in self.data:
            return default
        return float(check_number(self.data[key], self.path(key), minimum=minimum,
                                  maximum=maximum, exclusive_minimum=positive))

    def positive(self, key: str, default: float) -> float:
        return self.num(key, default, minimum=0.0, positive=True)

    def prob(self, key: str, default: float) -> float:
        if key not in self.data:
            return default
        return check_probability(self.data[key], self.path(key))

    def count(self, key: str, default: int, minimum: int = 0, maximum: int = 10_000) -> int:
        if key not in self.data:
            return default
        return check_int(self.data[key], self.path(key), minimum=minimum, maximum=maximum)

    def section(self, key: str, allowed: Sequence[str]) -> _Section:
        return _Section(self.data.get(key), self.path(key), allowed)


def _distribution(value: object, where: str, names: Sequence[str]) -> tuple[float, ...]:
    section = _Section(value, where, names)
    missing = [n for n in names if n not in section.data]
    if missing:
        raise ScenarioError(f"{where}: missing {', '.join(missing)}: give a probability for each "
                            f"of {', '.join(names)}")
    probs = tuple(section.prob(n, 0.0) for n in names)
    if abs(sum(probs) - 1.0) > 1e-6:
        raise ScenarioError(f"{where}: probabilities must sum to 1, got {sum(probs):.6g}")
    return probs


def _zone(root: _Section, key: str, default: Zone, width: float, height: float,
          with_radius: bool) -> Zone:
    s = root.section(key, ("x", "y", "radius") if with_radius else ("x", "y"))
    x = s.num("x", default.x, maximum=width)
    y = s.num("y", default.y, maximum=height)
    r = s.positive("radius", default.radius) if with_radius else 0.0
    return Zone(x, y, r)


def _vortices(value: object, where: str) -> tuple[Vortex, ...]:
    if value is None:
        return ()
    if not isinstance(value, list):
        raise ScenarioError(f"{where}: expected a list of {{x, y, radius, speed}}, got "
                            f"{type_name(value)} {show(value)}")
    out = []
    for i, item in enumerate(value):
        s = _Section(item, f"{where}[{i}]", ("x", "y", "radius", "speed"))
        for key in ("x", "y", "radius", "speed"):
            if key not in s.data:
                raise ScenarioError(f"{s.path(key)}: missing (a vortex needs x, y, radius, speed)")
        out.append(Vortex(s.num("x", 0.0, minimum=None), s.num("y", 0.0, minimum=None),
                          s.positive("radius", 1.0), s.num("speed", 0.0, minimum=None)))
    return tuple(out)


def _current(root: _Section) -> CurrentParams:
    d = CurrentParams()
    s = root.section("current", ("speed", "direction_deg", "shear", "vortices", "tidal_period_s",
                                 "tidal_amplitude", "tidal_phase_deg", "surface_factor"))
    return CurrentParams(
        speed=s.num("speed", d.speed),
        direction_deg=s.num("direction_deg", d.direction_deg, minimum=None),
        shear=s.num("shear", d.shear, minimum=None),
        vortices=_vortices(s.data.get("vortices"), s.path("vortices")),
        tidal_period_s=s.num("tidal_period_s", d.tidal_period_s),
        tidal_amplitude=s.prob("tidal_amplitude", d.tidal_amplitude),
        tidal_phase_deg=s.num("tidal_phase_deg", d.tidal_phase_deg, minimum=None),
        surface_factor=s.num("surface_factor", d.surface_factor),
    )


def _vehicle(root: _Section) -> VehicleParams:
    d = VehicleParams()
    s = root.section("vehicle", ("max_speed", "max_thrust", "mass", "drag_linear",
                                 "drag_quadratic", "turn_rate_deg_s", "dive_time_s",
                                 "surface_time_s", "waypoint_radius"))
    v = VehicleParams(
        max_speed=s.positive("max_speed", d.max_speed),
        max_thrust=s.positive("max_thrust", d.max_thrust),
        mass=s.positive("mass", d.mass),
        drag_linear=s.positive("drag_linear", d.drag_linear),
        drag_quadratic=s.num("drag_quadratic", d.drag_quadratic),
        turn_rate_deg_s=s.positive("turn_rate_deg_s", d.turn_rate_deg_s),
        dive_time_s=s.num("dive_time_s", d.dive_time_s),
        surface_time_s=s.num("surface_time_s", d.surface_time_s),
        waypoint_radius=s.positive("waypoint_radius", d.waypoint_radius),
    )
    if v.terminal_speed < v.max_speed:
        need = v.drag_linear * v.max_speed + v.drag_quadratic * v.max_speed ** 2
        raise ScenarioError(
            f"{s.path('max_thrust')}: {v.max_thrust:g} N cannot hold vehicle.max_speed = "
            f"{v.max_speed:g} m/s against drag (needs at least {need:.4g} N)")
    return v


def _sensor(root: _Section) -> SensorParams:
    d = SensorParams()
    s = root.section("sensor", ("max_range", "r0", "p_max", "false_alarm_rate", "sigma",
                                "sigma_per_m", "confusion"))
    rows = list(d.confusion)
    c = s.section("confusion", KINDS)
    for k, kind in enumerate(KINDS):
        if kind in c.data:
            rows[k] = _distribution(c.data[kind], c.path(kind), LABELS)
    return SensorParams(
        max_range=s.num("max_range", d.max_range),
        r0=s.positive("r0", d.r0),
        p_max=s.prob("p_max", d.p_max),
        false_alarm_rate=s.num("false_alarm_rate", d.false_alarm_rate, maximum=100.0),
        sigma=s.num("sigma", d.sigma),
        sigma_per_m=s.num("sigma_per_m", d.sigma_per_m),
        confusion=tuple(rows),
    )


def _belief(root: _Section) -> BeliefParams:
    d = BeliefParams()
    s = root.section("belief", ("found", "likely", "prior", "clutter_share", "gate", "drop"))
    prior = d.prior
    if s.has("prior"):
        p = _distribution(s.data["prior"], s.path("prior"), CLASSES)
        prior = (p[0], p[1], p[2], p[3])
    b = BeliefParams(found=s.prob("found", d.found), likely=s.prob("likely", d.likely),
                     prior=prior, clutter_share=s.prob("clutter_share", d.clutter_share),
                     gate=s.num("gate", d.gate), drop=s.prob("drop", d.drop))
    if b.likely > b.found:
        raise ScenarioError(f"{s.path('likely')}: expected a probability <= belief.found "
                            f"({b.found:g}), got {b.likely:g}")
    return b


def _entities(root: _Section) -> EntityParams:
    d = EntityParams()
    s = root.section("entities", ("targets", "mines", "objects", "clutter", "radius", "margin",
                                  "min_separation"))
    return EntityParams(
        targets=s.count("targets", d.targets), mines=s.count("mines", d.mines),
        objects=s.count("objects", d.objects), clutter=s.count("clutter", d.clutter),
        radius=s.positive("radius", d.radius), margin=s.num("margin", d.margin),
        min_separation=s.num("min_separation", d.min_separation),
    )


def _roadmap(root: _Section) -> RoadmapParams:
    d = RoadmapParams()
    s = root.section("roadmap", ("waypoints", "k_nearest", "margin", "visit_radius"))
    return RoadmapParams(
        waypoints=s.count("waypoints", d.waypoints, minimum=1, maximum=2000),
        k_nearest=s.count("k_nearest", d.k_nearest, minimum=1, maximum=100),
        margin=s.num("margin", d.margin), visit_radius=s.positive("visit_radius", d.visit_radius),
    )


def _work(root: _Section) -> WorkParams:
    d = WorkParams()
    s = root.section("work", ("report_s", "disarm_s", "pick_up_s", "drop_off_s", "work_radius",
                              "match_radius", "inspect_range"))
    return WorkParams(
        report_s=s.num("report_s", d.report_s), disarm_s=s.num("disarm_s", d.disarm_s),
        pick_up_s=s.num("pick_up_s", d.pick_up_s), drop_off_s=s.num("drop_off_s", d.drop_off_s),
        work_radius=s.positive("work_radius", d.work_radius),
        match_radius=s.positive("match_radius", d.match_radius),
        inspect_range=s.positive("inspect_range", d.inspect_range),
    )


_TOP_KEYS = ("area", "duration_s", "physics_dt_s", "tick_period_s", "current", "vehicle",
             "sensor", "belief", "entities", "comms", "base", "drop_off", "roadmap", "work")


def parse_params(task_params: Mapping[str, object] | None) -> MarineParams:
    """Validate ``task_params`` and build :class:`MarineParams`; errors name the key path."""
    root = _Section(dict(task_params) if task_params is not None else None, _ROOT, _TOP_KEYS)
    d = MarineParams()
    area = root.section("area", ("width", "height"))
    width, height = area.positive("width", d.width), area.positive("height", d.height)
    dt = root.positive("physics_dt_s", d.physics_dt_s)
    tick = root.positive("tick_period_s", d.tick_period_s)
    ratio = tick / dt
    if ratio < 1.0 - 1e-9 or abs(ratio - round(ratio)) > 1e-6 * max(1.0, ratio):
        raise ScenarioError(f"{root.path('tick_period_s')}: expected a whole multiple of "
                            f"physics_dt_s ({dt:g}), got {tick:g}")
    duration = root.positive("duration_s", d.duration_s)
    if duration < tick:
        raise ScenarioError(f"{root.path('duration_s')}: expected at least one tick period "
                            f"({tick:g} s), got {duration:g}")
    current = _current(root)
    vehicle = _vehicle(root)
    params = MarineParams(
        width=width, height=height, duration_s=duration, physics_dt_s=dt, tick_period_s=tick,
        current=current, vehicle=vehicle, sensor=_sensor(root), belief=_belief(root),
        entities=_entities(root),
        comms=_zone(root, "comms", d.comms, width, height, True),
        base=_zone(root, "base", d.base, width, height, False),
        drop_off=_zone(root, "drop_off", d.drop_off, width, height, True),
        roadmap=_roadmap(root), work=_work(root),
    )
    _check_current_beatable(params)
    return params


def _check_current_beatable(p: MarineParams) -> None:
    c = p.current
    bound = c.max_speed_bound(p.width, p.height) * max(1.0, c.surface_factor)
    limit = p.vehicle.max_current
    if bound < limit:
        return
    key = "speed" if abs(c.speed) * max(1.0, c.surface_factor) >= limit else ""
    where = f"{_ROOT}.current" + (f".{key}" if key else "")
    raise ScenarioError(
        f"{where}: the current reaches up to {bound:.3g} m/s (uniform {c.speed:g} + shear "
        f"{abs(c.shear) * 0.5 * math.hypot(p.width, p.height):.3g} + vortices "
        f"{sum(abs(v.speed) for v in c.vortices):.3g}, times surface_factor "
        f"{max(1.0, c.surface_factor):g}): the vehicle can never beat it; keep it below "
        f"vehicle.max_speed = {limit:g} m/s")
