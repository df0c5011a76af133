"""The compiled arithmetic of motion: the current field, the pilot, one control period's
motion and the navigation's drift (compiled by :func:`marine_sim.dynamics.jit.kernel`).

The rules are documented where their concepts live (:mod:`marine_sim.dynamics.current`,
:mod:`marine_sim.dynamics.vehicle`, :mod:`marine_sim.dynamics.drag`,
:mod:`marine_sim.dynamics.navigation`), whose classes call these functions; they are kept in
this one file because numba's disk cache checks only the file a compiled function is defined
in, so kernels calling each other must share it.

The arguments are floats, ints and float64 arrays (:func:`marine_sim.dynamics.jit.data`): the
current field's parameters as :attr:`CurrentField.kernel
<marine_sim.dynamics.current.CurrentField.kernel>`, the waypoints as an ``(n, 2)`` array.
Every result is bit-identical to the pure-Python arithmetic this replaced (the fingerprint
tests hold it): ``+ - * /`` and ``sqrt`` round
the same, ``exp``, ``cos``, ``sin``, ``atan2`` and ``hypot`` are the C library's, complex
arithmetic is written out in real numbers as CPython computes it (:func:`_cmul`,
:func:`_cdiv`; ``abs`` of a complex is the C library's ``hypot``), and :func:`py_hypot` is
CPython's ``math.hypot``.
"""

from __future__ import annotations

import math
from typing import Any

from marine_sim.dynamics.jit import kernel

__all__ = ["at_depth", "control_period", "control_periods", "current_at", "depth_moved",
           "depth_period", "held_command", "nav_drift", "period_correct", "period_predict",
           "pilot_force", "py_hypot"]

# CurrentField.kernel layout: 11 numbers, then 5 per eddy (x, y, 1/R, k, cutoff^2)
CUR_DX, CUR_DY, CUR_SPEED, CUR_SHEAR, CUR_CX, CUR_CY, CUR_TIDAL, CUR_AMP, CUR_OMEGA, \
    CUR_PHASE, CUR_EDDIES = range(11)
# Vehicle.kernel layout
(VEH_SURFACE, VEH_WR2, VEH_VMAX2, VEH_TRACK, VEH_C1, VEH_C2, VEH_MASS, VEH_TMAX, VEH_TURN,
 VEH_H, VEH_INV_H, VEH_STEADY_X, VEH_STEADY_Y, VEH_GAIN) = range(14)
VEH_SIZE = 14


@kernel
def current_at(cur: Any, x: float, y: float, t: float) -> tuple[float, float]:
    """The water velocity at ``(x, y)`` and time ``t``, at depth
    (:mod:`marine_sim.dynamics.current`)."""
    dx, dy = cur[CUR_DX], cur[CUR_DY]
    s = cur[CUR_SPEED]
    shear = cur[CUR_SHEAR]
    if shear != 0.0:
        s += shear * (-(x - cur[CUR_CX]) * dy + (y - cur[CUR_CY]) * dx)
    if cur[CUR_TIDAL] != 0.0:
        amp = cur[CUR_AMP]
        s *= 1.0 - amp + amp * math.cos(cur[CUR_OMEGA] * t + cur[CUR_PHASE])
    u, v = s * dx, s * dy
    for j in range(CUR_EDDIES, len(cur), 5):
        rx, ry = x - cur[j], y - cur[j + 1]
        r2 = rx * rx + ry * ry
        if r2 < cur[j + 4]:
            inv_r = cur[j + 2]
            f = cur[j + 3] * math.exp(-0.5 * r2 * inv_r * inv_r)
            u -= f * ry
            v += f * rx
    return u, v


@kernel
def at_depth(cx: float, cy: float, d: float, surface_factor: float) -> tuple[float, float]:
    """The current ``(cx, cy)`` as it acts at depth fraction ``d`` (scaled up towards
    ``surface_factor`` at the surface)."""
    if d < 1.0:
        k = 1.0 + (surface_factor - 1.0) * (1.0 - (d if d > 0.0 else 0.0))
        return cx * k, cy * k
    return cx, cy


@kernel
def pilot_force(veh: Any, wps: Any, index: int, nav: bool, ox: float, oy: float,
                px: float, py: float, ux: float, uy: float, cx: float,
                cy: float) -> tuple[int, float, float, bool]:
    """The pilot's ``(index, fx, fy, any)`` (:meth:`marine_sim.dynamics.vehicle.Vehicle.aim`): the
    waypoint index advanced past reached ones and the force it wants, steering the estimate
    ``(px, py) + (ox, oy)`` when ``nav``; ``any`` False when there are no waypoints."""
    n = len(wps)
    if n == 0:
        return index, 0.0, 0.0, False
    if nav:
        px, py = px + ox, py + oy
    last = n - 1
    i = index
    dx, dy = wps[i][0] - px, wps[i][1] - py
    d2 = dx * dx + dy * dy
    wr2 = veh[VEH_WR2]
    while i < last and d2 < wr2:
        i += 1
        dx, dy = wps[i][0] - px, wps[i][1] - py
        d2 = dx * dx + dy * dy
    if d2 > 1e-12:
        dist = math.sqrt(d2)
        ex, ey = dx / dist, dy / dist
        dc = ex * cx + ey * cy
        disc = dc * dc - (cx * cx + cy * cy) + veh[VEH_VMAX2]
        s = dc + math.sqrt(disc) if disc > 0.0 else 0.0
        gain = veh[VEH_GAIN]
        if i == last and s > gain * dist:
            s = gain * dist
        wx, wy = s * ex - cx, s * ey - cy
    else:
        wx, wy = -cx, -cy
    kd = veh[VEH_C1] + veh[VEH_C2] * math.sqrt(wx * wx + wy * wy)
    a = veh[VEH_TRACK]
    return i, kd * wx + a * (wx - ux), kd * wy + a * (wy - uy), True


@kernel
def held_command(tx: float, ty: float, theta: float, max_turn: float, h: float,
                 max_thrust: float) -> tuple[float, float]:
    """The ``(thrust, omega)`` held over a period
    (:func:`marine_sim.dynamics.drag.held_command`)."""
    if tx * tx + ty * ty <= 1e-12:
        return 0.0, 0.0
    ch, sh = math.cos(theta), math.sin(theta)
    err = math.atan2(ty * ch - tx * sh, tx * ch + ty * sh)  # heading error in (-pi, pi]
    if err > max_turn:
        err = max_turn
    elif err < -max_turn:
        err = -max_turn
    mid = theta + 0.5 * err
    thrust = tx * math.cos(mid) + ty * math.sin(mid)
    if thrust < 0.0:
        thrust = 0.0
    elif max_thrust < thrust:
        thrust = max_thrust
    return thrust, err / h


# --- complex arithmetic, as CPython does it (a float operand is the complex (x, 0.0)) --------
@kernel
def _cmul(ar: float, ai: float, br: float, bi: float) -> tuple[float, float]:
    return ar * br - ai * bi, ar * bi + ai * br


@kernel
def _cdiv(ar: float, ai: float, br: float, bi: float) -> tuple[float, float]:
    """Smith's division, as CPython's ``_Py_c_quot``."""
    abs_br = -br if br < 0 else br
    abs_bi = -bi if bi < 0 else bi
    if abs_br >= abs_bi:
        if abs_br == 0.0:
            raise ZeroDivisionError("complex division by zero")
        ratio = bi / br
        denom = br + bi * ratio
        return (ar + ai * ratio) / denom, (ai - ar * ratio) / denom
    ratio = br / bi
    denom = br * ratio + bi
    return (ar * ratio + ai) / denom, (ai * ratio - ar) / denom


@kernel
def _rotation(omega: float, h: float) -> tuple[float, float, float, float, float, float]:
    """``e^{i omega h/2}``, ``e^{i omega h}`` and ``integral_0^h e^{i omega t} dt``."""
    z = omega * h
    if -1e-6 < z < 1e-6:  # e^{i omega t} ~ 1 + i omega t
        return 1.0, 0.5 * z, 1.0, z, h, 0.5 * z * h
    qr, qi = _cmul(0.0, 0.5, z, 0.0)  # 0.5j * z
    lm = math.exp(qr)
    mr, mi = lm * math.cos(qi), lm * math.sin(qi)
    hr, hi = _cmul(mr, mi, mr, mi)
    wr, wi = _cmul(0.0, 1.0, omega, 0.0)  # 1j * omega
    tr, ti = _cdiv(hr - 1.0, hi - 0.0, wr, wi)
    return mr, mi, hr, hi, tr, ti


@kernel
def _force(thrust: float, mass: float, theta0: float) -> tuple[float, float]:
    """``cmath.rect(thrust / mass, theta0)``."""
    r = thrust / mass
    if theta0 == 0.0:
        return r, r * theta0
    return r * math.cos(theta0), r * math.sin(theta0)


@kernel
def _decayed(u0r: float, u0i: float, e: float, gr: float, gi: float, rr: float,
             ri: float) -> tuple[float, float]:
    """``u0 * e + g * (rot - e)``."""
    ar, ai = _cmul(u0r, u0i, e, 0.0)
    br, bi = _cmul(gr, gi, rr - e, ri - 0.0)
    return ar + br, ai + bi


@kernel
def period_predict(vx: float, vy: float, c0x: float, c0y: float, thrust: float, theta0: float,
                   omega: float, h: float, mass: float, c1: float,
                   c2: float) -> tuple[float, float, float]:
    """The predictor pass of :func:`marine_sim.dynamics.drag.exact_period`: the corrector's
    drag rate ``a`` and the predicted displacement to the period's middle."""
    u0r, u0i = vx - c0x, vy - c0y
    fr, fi = _force(thrust, mass, theta0)
    mr, mi, hr, hi, tr, ti = _rotation(omega, h)
    wr, wi = _cmul(0.0, 1.0, omega, 0.0)
    n0 = abs(complex(u0r, u0i))
    a = (c1 + c2 * n0) / mass
    e_m = math.exp(-0.5 * a * h)
    e_h = e_m * e_m
    gr, gi = _cdiv(fr, fi, a + wr, 0.0 + wi)
    umr, umi = _decayed(u0r, u0i, e_m, gr, gi, mr, mi)
    uhr, uhi = _decayed(u0r, u0i, e_h, gr, gi, hr, hi)
    a = (c1 + c2 * (n0 + 4.0 * abs(complex(umr, umi)) + abs(complex(uhr, uhi))) / 6.0) / mass
    decay = (1.0 - e_h) / a
    ar, ai = _cmul(u0r, u0i, decay, 0.0)
    br, bi = _cmul(gr, gi, tr - decay, ti - 0.0)
    cr, ci = _cmul(c0x, c0y, h, 0.0)
    mx, my = _cmul(0.5, 0.0, ar + br + cr, ai + bi + ci)
    return a, mx, my


@kernel
def period_correct(vx: float, vy: float, cx: float, cy: float, thrust: float, theta0: float,
                   omega: float, h: float, mass: float,
                   a: float) -> tuple[float, float, float, float, float]:
    """The corrector pass of :func:`marine_sim.dynamics.drag.exact_period` with drag rate
    ``a`` and the current ``(cx, cy)``: ``(dx, dy, vx, vy, distance)``."""
    u0r, u0i = vx - cx, vy - cy
    fr, fi = _force(thrust, mass, theta0)
    mr, mi, hr, hi, tr, ti = _rotation(omega, h)
    wr, wi = _cmul(0.0, 1.0, omega, 0.0)
    e_m = math.exp(-0.5 * a * h)
    e_h = e_m * e_m
    gr, gi = _cdiv(fr, fi, a + wr, 0.0 + wi)
    decay = (1.0 - e_h) / a  # integral_0^h e^{-a t} dt
    ar, ai = _cmul(u0r, u0i, decay, 0.0)
    br, bi = _cmul(gr, gi, tr - decay, ti - 0.0)
    sr, si = _cmul(cx, cy, h, 0.0)
    dx, dy = ar + br + sr, ai + bi + si
    vmr, vmi = _decayed(u0r, u0i, e_m, gr, gi, mr, mi)
    vhr, vhi = _decayed(u0r, u0i, e_h, gr, gi, hr, hi)
    vmr, vmi, vhr, vhi = vmr + cx, vmi + cy, vhr + cx, vhi + cy
    dist = (abs(complex(vx, vy)) + 4.0 * abs(complex(vmr, vmi)) + abs(complex(vhr, vhi))) \
        * h / 6.0
    return dx, dy, vhr, vhi, dist


@kernel
def control_period(cur: Any, veh: Any, wps: Any, index: int, nav: bool,
                   ox: float, oy: float, px: float, py: float, vx: float, vy: float,
                   theta: float, t: float, d0: float, rate: float,
                   varying: bool) -> tuple[int, float, float, float, float, float, float]:
    """One control period of the ``exact`` integrator from time ``t``
    (:meth:`marine_sim.dynamics.vehicle.Vehicle.begin_period`): the pilot's command, then the motion
    in closed form, the current evaluated at the start and the predicted middle (at depth
    ``d0 + rate s``) when ``varying``, else held at the steady current. Returns the waypoint
    index, the turn rate, the mean velocity, the end velocity and the distance."""
    sf = veh[VEH_SURFACE]
    h = veh[VEH_H]
    if varying:
        c0x, c0y = current_at(cur, px, py, t + 0.0)
        c0x, c0y = at_depth(c0x, c0y, d0 + rate * 0.0, sf)
    else:
        c0x, c0y = veh[VEH_STEADY_X], veh[VEH_STEADY_Y]
    index, fx, fy, wants = pilot_force(veh, wps, index, nav, ox, oy, px, py, vx - c0x,
                                       vy - c0y, c0x, c0y)
    thrust, omega = 0.0, 0.0
    if wants:
        thrust, omega = held_command(fx, fy, theta, veh[VEH_TURN], h, veh[VEH_TMAX])
    mass, c1, c2 = veh[VEH_MASS], veh[VEH_C1], veh[VEH_C2]
    a, mx, my = period_predict(vx, vy, c0x, c0y, thrust, theta, omega, h, mass, c1, c2)
    cx, cy = c0x, c0y
    if varying:
        s = 0.5 * h
        cx, cy = current_at(cur, px + mx, py + my, t + s)
        cx, cy = at_depth(cx, cy, d0 + rate * s, sf)
    dx, dy, vxe, vye, dist = period_correct(vx, vy, cx, cy, thrust, theta, omega, h, mass, a)
    inv = veh[VEH_INV_H]
    return index, omega, dx * inv, dy * inv, vxe, vye, dist


@kernel
def depth_period(depth: float, target: float, steady: bool,
                 rates: Any) -> tuple[bool, bool, float]:
    """For a control period from ``depth`` towards ``target``: whether the depth moves,
    whether the current varies along the period (not when it is steady and the vehicle stays
    submerged) and the depth's rate (per second; ``rates``: dive and surface rates per
    period, then per second)."""
    moving = depth != target
    varying = not (steady and depth >= 1.0 and not moving)
    rate = 0.0 if not moving else rates[2] if target > depth else -rates[3]
    return moving, varying, rate


@kernel
def depth_moved(depth: float, target: float, rates: Any) -> float:
    """The depth one period on towards ``target`` (snapped to 0 or 1 at the end)."""
    if target > depth:
        d = depth + rates[0]
        return 1.0 if d >= 1.0 - 1e-9 else d
    d = depth - rates[1]
    return 0.0 if d <= 1e-9 else d


@kernel
def control_periods(cur: Any, veh: Any, wps: Any, index: int, nav: bool, ox: float,
                    oy: float, px: float, py: float, vx: float, vy: float, theta: float,
                    step: int, n: int, depth: float, target: float, rates: Any,
                    steady: bool, distance: float) -> tuple[int, float, float, float, float,
                                                            float, float, float, float]:
    """``n`` control periods from physics step ``step`` of a body that nothing can collide
    with (:meth:`marine_sim.dynamics.vehicle.Vehicle.advance`), each as ``begin_period``, the
    space's step and ``end_period`` make it: the pilot and :func:`control_period`, the depth
    moved at its rate (``rates``: dive and surface rates per step, speeds per second), then the step
    pymunk would make, ``p + v dt`` and ``angle + omega dt`` with the mean velocity and the
    turn rate (``cpBodyUpdatePosition``; the velocity update is the identity in a space
    without damping, gravity or forces), and the end velocity. Returns the waypoint index,
    the position, the end velocity, the angle, the last turn rate, the depth and the
    distance (``distance`` plus each period's, in turn)."""
    h = veh[VEH_H]
    omega = 0.0
    for k in range(n):
        moving, varying, rate = depth_period(depth, target, steady, rates)
        index, omega, mx, my, vxe, vye, dist = control_period(
            cur, veh, wps, index, nav, ox, oy, px, py, vx, vy, theta, (step + k) * h, depth,
            rate, varying)
        distance += dist
        if moving:
            depth = depth_moved(depth, target, rates)
        px += mx * h
        py += my * h
        theta += omega * h
        vx, vy = vxe, vye
    return index, px, py, vx, vy, theta, omega, depth, distance


@kernel
def py_hypot(x: float, y: float) -> float:
    """CPython's ``math.hypot(x, y)`` (its ``vector_norm``: Dekker products, a compensated
    sum and a differential correction), which the C library's ``hypot`` may not match in the
    last bit."""
    x, y = abs(x), abs(y)
    if x != x or y != y:
        return math.inf if math.isinf(x) or math.isinf(y) else math.nan
    big = x if x > y else y
    if math.isinf(big) or big == 0.0:
        return big
    scale_e = math.frexp(big)[1]
    tiny = 1.0
    if scale_e < -1023:  # subnormal: scale up first
        x, y, big, tiny = x / 2.2250738585072014e-308, y / 2.2250738585072014e-308, \
            big / 2.2250738585072014e-308, 2.2250738585072014e-308
        scale_e = math.frexp(big)[1]
    scale = math.ldexp(1.0, -scale_e)
    csum, frac1, frac2 = 1.0, 0.0, 0.0
    for v in (x, y):
        v *= scale
        hi, lo = _dl_mul(v, v)
        s = csum + hi
        frac2 += (csum - s) + hi
        csum = s
        frac1 += lo
    h = math.sqrt(csum - 1.0 + (frac1 + frac2))
    hi, lo = _dl_mul(-h, h)
    s = csum + hi
    frac2 += (csum - s) + hi
    csum = s
    frac1 += lo
    v = csum - 1.0 + (frac1 + frac2)
    h += v / (2.0 * h)
    return tiny * (h / scale)


@kernel
def _dl_mul(x: float, y: float) -> tuple[float, float]:
    """Dekker's error-free product ``x * y = hi + lo``."""
    t = x * 134217729.0
    xh = t - (t - x)
    xl = x - xh
    t = y * 134217729.0
    yh = t - (t - y)
    yl = y - yh
    p = xh * yh
    q = xh * yl + xl * yh
    z = p + q
    return z, p - z + q + xl * yl


@kernel
def nav_drift(cur: Any, surface_factor: float, depth: float, x: float, y: float,
              ex: float, ey: float, t: float, dt: float, miss: float, s: float, n1: float,
              n2: float, bias: float) -> tuple[float, float, float]:
    """One drifting tick of the dead reckoning's error ``(ex, ey)`` of a vehicle truly at
    ``(x, y)`` (:meth:`marine_sim.dynamics.navigation.DeadReckoning.update`): the random walk
    ``s (n1, n2)``, the unmodelled fraction ``miss`` of the current, and the bias bound.
    Returns ``(ex, ey, bias)``."""
    if miss > 0.0:
        cx, cy = current_at(cur, x + ex, y + ey, t)
        cx, cy = at_depth(cx, cy, depth, surface_factor)
        bias += miss * py_hypot(cx, cy) * dt
    ex += s * n1
    ey += s * n2
    if miss > 0.0:
        cx, cy = current_at(cur, x, y, t)
        cx, cy = at_depth(cx, cy, depth, surface_factor)
        ex -= miss * cx * dt
        ey -= miss * cy * dt
    return ex, ey, bias
