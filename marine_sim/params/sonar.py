"""The sonar's and the belief's parameters (``task_params.sensor``, ``task_params.belief``).

``belief.model`` is ``fixed`` (the default: a new contact starts from ``belief.prior``) or
``calibrated`` (it starts from the expected density of entities and clutter over its gate,
:attr:`BeliefParams.density`, set from the entities and the area by
:func:`~marine_sim.params.parse_params`; ``prior`` and ``clutter_share`` are then refused).
``belief.decay_s`` > 0 makes every contact's belief forget towards the prior with that time
constant (the model: :mod:`marine_sim.sensors`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from bt_search.errors import ScenarioError
from marine_sim.params.kinds import CLASSES, KINDS, LABELS
from marine_sim.params.reader import Section

__all__ = ["BELIEF_MODELS", "BeliefParams", "SensorParams", "read_belief", "read_sensor"]

BELIEF_MODELS = ("fixed", "calibrated")
"""How a new contact's prior is set."""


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
    model: str = "fixed"
    decay_s: float = 0.0
    """Time constant (s) of forgetting towards the prior; 0: never forget."""
    density: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    """``calibrated``: expected entities per m^2 of clutter, targets, mines, objects."""


def read_sensor(root: Section) -> SensorParams:
    """The ``sensor`` section of ``root``; each given confusion row is a distribution."""
    d = SensorParams()
    s = root.section("sensor", ("max_range", "r0", "p_max", "false_alarm_rate", "sigma",
                                "sigma_per_m", "confusion"))
    rows = list(d.confusion)
    c = s.section("confusion", KINDS)
    for k, kind in enumerate(KINDS):
        rows[k] = c.distribution(kind, LABELS, rows[k])
    return SensorParams(
        max_range=s.num("max_range", d.max_range),
        r0=s.positive("r0", d.r0),
        p_max=s.prob("p_max", d.p_max),
        false_alarm_rate=s.num("false_alarm_rate", d.false_alarm_rate, maximum=100.0),
        sigma=s.num("sigma", d.sigma),
        sigma_per_m=s.num("sigma_per_m", d.sigma_per_m),
        confusion=tuple(rows),
    )


def read_belief(root: Section) -> BeliefParams:
    """The ``belief`` section of ``root``; ``likely`` may not exceed ``found``."""
    d = BeliefParams()
    s = root.section("belief", ("found", "likely", "prior", "clutter_share", "gate", "drop",
                                "model", "decay_s"))
    model = s.choice("model", d.model, BELIEF_MODELS)
    if model == "calibrated":
        for key in ("prior", "clutter_share"):
            if s.has(key):
                raise ScenarioError(f"{s.path(key)}: only with belief.model: fixed (the "
                                    f"calibrated model derives its prior from the entities' "
                                    f"expected density)")
    p = s.distribution("prior", CLASSES, d.prior)
    prior = (p[0], p[1], p[2], p[3])
    b = BeliefParams(found=s.prob("found", d.found), likely=s.prob("likely", d.likely),
                     prior=prior, clutter_share=s.prob("clutter_share", d.clutter_share),
                     gate=s.num("gate", d.gate), drop=s.prob("drop", d.drop), model=model,
                     decay_s=s.num("decay_s", d.decay_s))
    if b.likely > b.found:
        raise ScenarioError(f"{s.path('likely')}: expected a probability <= belief.found "
                            f"({b.found:g}), got {b.likely:g}")
    return b
