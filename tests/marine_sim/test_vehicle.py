"""The vehicle's physics: drift with the water, crabbing waypoint control, depth changes."""

from __future__ import annotations

import math

import pymunk
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from marine_helpers import make_world, place

from marine_sim.dynamics.vehicle import DepthState
from marine_sim.world import World

VMAX = 2.5  # the default vehicle.max_speed, which is also its stated maximum current


def _world(speed: float, direction: float, **current: object) -> World:
    return make_world({"current": {"speed": speed, "direction_deg": direction, **current},
                       "sensor": {"max_range": 0}}, start=(300.0, 300.0))


def _speed_error(world: World) -> float:
    x, y, vx, vy = world.vehicle.state()
    cx, cy = world.current.at(x, y, world.time)
    return math.hypot(vx - cx, vy - cy) / math.hypot(cx, cy)


@pytest.mark.parametrize("direction", [0.0, 30.0, 135.0, 250.0])
def test_passive_vehicle_converges_to_the_uniform_current(direction: float) -> None:
    world = _world(0.6, direction)
    world.step_physics(int(120 / world.dt))
    assert _speed_error(world) < 0.02


def test_passive_vehicle_converges_to_the_local_current_in_shear() -> None:
    # shear: the along-flow speed depends on the cross-flow position, which a drifting
    # vehicle keeps, so it settles on its own streamline's speed
    world = _world(0.4, 0.0, shear=0.002)
    place(world, 100.0, 420.0)
    world.step_physics(int(120 / world.dt))
    assert _speed_error(world) < 0.02
    _x, y, vx, _vy = world.vehicle.state()
    assert vx == pytest.approx(0.4 + 0.002 * (y - 300.0), rel=0.02)


def test_vehicle_starting_fast_in_still_water_comes_to_rest() -> None:
    world = _world(0.0, 0.0)
    world.vehicle.body.velocity = (2.0, -1.0)
    world.step_physics(int(60 / world.dt))
    _, _, vx, vy = world.vehicle.state()
    assert math.hypot(vx, vy) < 0.02


def _time_to_reach(speed: float, direction: float, goal: tuple[float, float],
                   limit_s: float) -> float:
    # surface_factor 1: the whole of max_speed is available against the current at depth
    world = _world(speed, direction, surface_factor=1.0)
    world.vehicle.command(object(), [goal])
    steps = int(limit_s / world.dt)
    for _ in range(steps):
        world.step_physics(1)
        x, y, _, _ = world.vehicle.state()
        if math.hypot(x - goal[0], y - goal[1]) < 2.0:
            return world.time
    return math.inf


@pytest.mark.parametrize("fraction", [0.0, 0.5, 0.9, 0.95])
@pytest.mark.parametrize("direction", [0.0, 45.0, 90.0, 180.0, 270.0])
def test_controller_reaches_waypoints_against_any_beatable_current(fraction: float,
                                                                    direction: float) -> None:
    speed = fraction * VMAX
    goal = (420.0, 300.0)  # 120 m east; direction 180 is a head current
    worst = 120.0 / (VMAX - speed)
    t = _time_to_reach(speed, direction, goal, limit_s=1.5 * worst + 120.0)
    assert t < math.inf, f"did not reach the waypoint in current {speed} m/s at {direction} deg"


def test_stronger_head_current_costs_more_time() -> None:
    goal = (420.0, 300.0)
    times = [_time_to_reach(s, 180.0, goal, limit_s=2000.0) for s in (0.0, 0.8, 1.6)]
    assert times[0] < times[1] < times[2]
    assert times[2] > 1.5 * times[0]


def test_vehicle_holds_station_at_its_last_waypoint_in_a_current() -> None:
    world = _world(1.0, 90.0)
    world.vehicle.command(object(), [(300.0, 300.0)])
    world.step_physics(int(60 / world.dt))
    worst = 0.0
    for _ in range(int(60 / world.dt)):
        world.step_physics(1)
        x, y, _, _ = world.vehicle.state()
        worst = max(worst, math.hypot(x - 300.0, y - 300.0))
    assert worst < 2.0


def test_heading_changes_no_faster_than_the_turn_rate() -> None:
    world = _world(0.3, 0.0)
    world.vehicle.command(object(), [(100.0, 300.0)])  # straight behind: a full turn
    limit = math.radians(world.params.vehicle.turn_rate_deg_s) * world.dt
    before = world.vehicle.body.angle
    turned = 0.0
    for _ in range(40):
        world.step_physics(1)
        now = world.vehicle.body.angle
        assert abs(now - before) <= limit + 1e-9
        turned += abs(now - before)
        before = now
    assert turned > math.radians(150)


def test_released_vehicle_stops_thrusting_and_drifts() -> None:
    world = _world(0.5, 90.0)
    owner = object()
    world.vehicle.command(owner, [(300.0, 100.0)])
    world.step_physics(40)
    world.vehicle.release(object())  # not the owner: no effect
    assert world.vehicle.owner is owner
    world.vehicle.release(owner)
    assert world.vehicle.owner is None and world.vehicle.goal is None
    world.step_physics(int(120 / world.dt))
    assert _speed_error(world) < 0.02


def test_surfacing_and_diving_take_their_times() -> None:
    world = _world(0.0, 0.0)
    v = world.vehicle
    p = world.params.vehicle
    assert v.depth_state is DepthState.SUBMERGED
    v.surface()
    world.step_physics(1)
    assert v.depth_state is DepthState.SURFACING
    surfacing = math.ceil(p.surface_time_s / world.dt - 1e-9)  # physics steps it takes
    world.step_physics(surfacing - 2)
    assert not v.at_surface
    world.step_physics(1)
    assert v.at_surface and v.depth_state is DepthState.AT_SURFACE
    v.dive()
    world.step_physics(1)
    assert v.depth_state is DepthState.DIVING and not v.submerged
    world.step_physics(math.ceil(p.dive_time_s / world.dt - 1e-9) - 1)
    assert v.submerged


def test_surface_drift_is_faster_than_submerged_drift() -> None:
    world = _world(0.4, 0.0)
    world.vehicle.surface()
    world.step_physics(int(150 / world.dt))
    _, _, vx, _ = world.vehicle.state()
    assert vx == pytest.approx(0.4 * world.params.current.surface_factor, rel=0.02)


def test_stated_maximum_current_is_the_max_speed() -> None:
    world = _world(0.0, 0.0)
    p = world.params.vehicle
    assert p.max_current == p.max_speed == VMAX
    assert p.terminal_speed > p.max_speed
    # at depth, the surface factor leaves max_speed / surface_factor
    assert world.params.max_current == pytest.approx(VMAX / world.params.current.surface_factor)


_VORTEX = {"speed": 0.8, "direction_deg": 60.0, "tidal_amplitude": 0.3,
           "vortices": [{"x": 350, "y": 320, "radius": 60, "speed": 0.5}]}


def _vortex_world(integrator: str) -> World:
    return make_world({"integrator": integrator, "current": _VORTEX, "sensor": {"max_range": 0}},
                      start=(300.0, 300.0))


def _public(body: pymunk.Body) -> tuple[float, ...]:
    """The body's state as pymunk's public ``Body`` API reads it."""
    return (*body.position, *body.velocity, body.angle, *body.rotation_vector,
            body.angular_velocity)


@pytest.mark.parametrize("integrator", ["stepped", "exact", "kernel"])
def test_the_c_calls_read_the_body_as_its_public_api_does(integrator: str) -> None:
    """The vehicle reads and writes its body only through pymunk's cffi library
    (marine_sim.dynamics.chipmunk). After every step of a turning, diving vehicle, what it
    reads (state, position, pose, heading) must be bit for bit what pymunk's public Body API
    reads, and the state the kernel holds between ticks (Vehicle.advance) must land in the
    body as it is (sync)."""
    world = _vortex_world("stepped" if integrator == "stepped" else "exact")
    world.alone = integrator == "kernel"
    v = world.vehicle
    v.command(object(), [(200.0, 200.0), (450.0, 400.0)])
    omegas = set()
    for step in range(200):
        if step == 40:
            v.surface()
        if step == 80:
            v.dive()
        world.step_physics(1)
        held = v._held
        # the held state, if any, else the body
        state, position, heading = v.state(), v.position(), v.heading_vector()
        b = _public(v.body)  # writes the held state into the body first
        if held is not None:
            assert held == (*b[:5], b[7])
        assert (state, position, heading) == (b[:4], b[:2], b[5:7])
        assert (v._pose(), v.heading_vector()) == ((*b[:5],), b[5:7])
        omegas.add(b[7])
    assert (world.alone and v._held is None) == (integrator == "kernel")
    assert len(omegas) > 10  # it turned


@settings(max_examples=500, deadline=None)
@given(st.floats(min_value=-1e4, max_value=1e4, allow_nan=False))
def test_chipmunk_turns_an_angle_into_its_cos_and_sin_bit_for_bit(angle: float) -> None:
    """VehicleBody.heading_vector reads a held heading as (cos, sin) of its angle instead
    of writing it into the body and reading the body's rotation back: the two must be the
    same doubles for any angle the vehicle can reach (it winds up over a long mission)."""
    body = pymunk.Body(1.0, 1.0)
    body.angle = angle
    assert tuple(body.rotation_vector) == (math.cos(angle), math.sin(angle))


def test_the_stepped_vehicle_drifts_as_a_plain_pymunk_body() -> None:
    """The drift replayed on a plain pymunk Body in a Space of its own, read and written
    only through pymunk's public API, with the drag computed here from its own state: the
    vehicle's body, read and written through the cffi calls, must be bit for bit the
    reference's after every step (a read or write through the C calls out of order, or of
    another quantity, shows as another track)."""
    world = _vortex_world("stepped")
    v, dt, p = world.vehicle, world.dt, world.params.vehicle
    body = v.body
    body.velocity, body.angular_velocity = (1.3, -0.4), 0.02
    ref = pymunk.Body(body.mass, body.moment)
    ref.position, ref.angle, ref.velocity, ref.angular_velocity = (
        body.position, body.angle, body.velocity, body.angular_velocity)
    space = pymunk.Space()
    space.iterations = 10
    space.add(ref)
    cap = p.mass / dt
    for step in range(400):
        (px, py), (vx, vy) = ref.position, ref.velocity
        cx, cy = v.current.at(px, py, step * dt)
        ux, uy = vx - cx, vy - cy
        k = min(p.drag_linear + p.drag_quadratic * math.sqrt(ux * ux + uy * uy), cap)
        ref.force = (-k * ux, -k * uy)
        space.step(dt)
        world.step_physics(1)
        assert _public(v.body) == _public(ref), step
    assert math.hypot(*(ref.position - (300.0, 300.0))) > 50.0  # it drifted through the field


def _body(world: World) -> tuple[float, ...]:
    b = world.vehicle.body
    return (*b.position, *b.velocity, b.angle, *b.rotation_vector, b.angular_velocity,
            world.vehicle.depth, world.vehicle.distance, float(world.vehicle.index))


def test_the_kernel_steps_the_body_as_pymunk_does() -> None:
    """Without obstacles the vehicle's kernel makes a tick's control periods and the space's
    steps in one call (Vehicle.advance); the body, the depth and the pilot must be bit for
    bit what begin_period, pymunk's space.step and end_period make of them, period by
    period, through a dive, a surfacing and a drifting estimate."""

    def run(alone: bool) -> list[tuple[float, ...]]:
        world = _world(0.8, 60.0, vortices=[{"x": 350, "y": 320, "radius": 60, "speed": 0.5}],
                       tidal_amplitude=0.3)
        assert world.alone
        world.alone = alone
        world.vehicle.command(object(), [(200.0, 200.0), (450.0, 400.0)])
        out = []
        for tick in range(120):
            if tick == 20:
                world.vehicle.surface()
            if tick == 50:
                world.vehicle.dive()
            world.vehicle.nav_offset = (0.01 * tick, -0.02 * tick) if tick > 70 else None
            world.step_physics(4)
            out.append(_body(world))
        return out

    kernel, stepped = run(True), run(False)
    assert kernel == stepped
    assert len({row[8] for row in kernel}) > 3  # it dived and surfaced
