"""Pictures of one marine episode, drawn headless: the PNG summary and the drawing shared
with the GIF animation (:mod:`marine_sim.render_gif`).

Rendering lives apart from the physics: nothing in the simulator imports this module. An
episode is recorded by :func:`marine_sim.episode_record.record_episode` (the loop of
:meth:`marine_sim.task.MarineTask.episode`, so the reward is the same: a
:class:`~marine_sim.trace.TraceRecorder` trace plus, for every node path, on how many ticks
the node was reached), then drawn::

    png = render_png(task, tree, seed=100000)                 # bytes of one picture
    gif = render_gif(task, tree, seed=100000, max_frames=60)  # marine_sim.render_gif
    record = record_episode(task, tree, seed=100000)          # trace + result + tick counts
    render_png(task, tree, 100000, record=record)             # reuse a recorded episode

The PNG shows the map (metres, equal aspect): water current arrows (at depth, with a scale
in m/s), the roadmap, the comms range, base and drop-off, the entities (marker by type, fill
by their final state), every detection (false alarms apart) and the vehicle's track coloured
by the action running at each tick; beside it the reward over time with the running action
as a strip below, and the tree with each node's tick count
(:func:`bt_search.tree_picture.draw_tree`). Its PNG text chunk ``Description`` carries seed,
reward, runtime and tree as JSON.

This module also holds what both pictures draw: colours and markers, the figure at a design
size, the map, the legends; :mod:`marine_sim.render_gif` builds on it (and this module never
imports that one). :class:`~marine_sim.episode_record.EpisodeRecord` and
:func:`~marine_sim.episode_record.record_episode` are re-exported for convenience.

Everything is drawn on an Agg canvas (:class:`~matplotlib.figure.Figure` +
``FigureCanvasAgg``): no pyplot state, no display, no Graphviz. Both pictures are laid out
for a design size (1920 x 1080 and 960 x 720 pixels) and scaled to the requested ``size``.
"""

from __future__ import annotations

import io
import itertools
import json
import logging
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Polygon
from matplotlib.quiver import Quiver

from bt_search.tree.model import Tree
from bt_search.tree.picture import draw_tree
from marine_sim.episode_record import EpisodeRecord, record_episode
from marine_sim.params import KINDS, MarineParams
from marine_sim.trace import Frame

if TYPE_CHECKING:
    from marine_sim.current import CurrentField
    from marine_sim.task import MarineTask

__all__ = ["ACTION_COLORS", "EpisodeRecord", "action_color", "record_episode", "render_png"]

_log = logging.getLogger(__name__)

# --- colours and markers ------------------------------------------------------------------
ACTION_COLORS: Mapping[str, str] = {
    "coverage": "#1f77b4",
    "shortest_path": "#17becf",
    "random_walk": "#bcbd22",
    "go_to_likely_target": "#ff7f0e",
    "go_to_comms": "#9467bd",
    "report": "#e377c2",
    "disarm": "#d62728",
    "pick_up": "#8c564b",
    "take_to_drop_off": "#2ca02c",
}
"""The colour of each marine action's track (categorical, fixed across pictures)."""
_NO_ACTION = "#a0a0a0"
_NO_ACTION_LABEL = "none running"
_EXTRA_COLORS = ("#393b79", "#637939", "#8c6d31", "#843c39", "#7b4173", "#3182bd")

_KIND_MARKER = {"target": ("*", 190.0), "mine": ("X", 95.0), "object": ("s", 62.0),
                "clutter": ("^", 38.0)}
"""Scatter marker and area (points^2) of each entity kind."""
_KIND_LABEL = {"target": "target", "mine": "mine", "object": "object",
               "clutter": "clutter (never of interest)"}
_STATES = ("unseen", "detected", "done", "carried", "delivered")
_STATE_COLOR = {"unseen": "#ffffff", "detected": "#ffd92f", "done": "#1a9850",
                "carried": "#c51b7d", "delivered": "#2166ac"}
_STATE_LABEL = {"unseen": "not detected", "detected": "detected, pending",
                "done": "reported / disarmed", "carried": "picked up, on board",
                "delivered": "delivered"}
_DONE_STATES = {"reported": "done", "disarmed": "done", "carried": "carried",
                "delivered": "delivered"}
_DEPTH_COLOR = {"submerged": "#08306b", "diving": "#6baed6", "surfacing": "#6baed6",
                "at_surface": "#fd8d3c"}
_CURRENT_COLOR = "#9ecae1"
_ROAD_COLOR = "0.82"
_COMMS_COLOR = "#6a3d9a"
_DROP_COLOR = "#4d9221"
_FALSE_ALARM_COLOR = "#e41a1c"
_EDGE = "0.15"

_PNG_DESIGN = (1920, 1080)
_MIN_SIZE = (240, 180)


def action_color(name: str | None) -> str:
    """The track colour of action ``name`` (grey for none)."""
    if name is None:
        return _NO_ACTION
    c = ACTION_COLORS.get(name)
    if c is not None:
        return c
    return _EXTRA_COLORS[sum(name.encode()) % len(_EXTRA_COLORS)]


# --- shared pieces ------------------------------------------------------------------------
def _check_size(size: tuple[int, int]) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in size)
    except (TypeError, ValueError):
        raise ValueError(f"size: expected (width, height) in pixels, got {size!r}") from None
    if w < _MIN_SIZE[0] or h < _MIN_SIZE[1] or w > 8000 or h > 8000:
        raise ValueError(f"size: expected (width, height) between {_MIN_SIZE[0]} x "
                         f"{_MIN_SIZE[1]} and 8000 x 8000 pixels, got {w} x {h}")
    return w, h


def _figure(size: tuple[int, int], design: tuple[int, int]) -> tuple[Figure, FigureCanvasAgg]:
    """A figure of exactly ``size`` pixels whose layout in points is the design's (scaled)."""
    w, h = size
    dpi = 100.0 * min(w / design[0], h / design[1])
    fig = Figure(figsize=((w + 0.2) / dpi, (h + 0.2) / dpi), dpi=dpi)  # int() truncates
    fig.patch.set_facecolor("white")
    return fig, FigureCanvasAgg(fig)


def _axes(fig: Figure, left: float, bottom: float, width: float, height: float) -> Axes:
    """Axes at a rectangle given in inches."""
    fw, fh = fig.get_size_inches()
    return fig.add_axes((left / fw, bottom / fh, width / fw, height / fh))


def _entity_state(state: str, x: float, y: float, contacts: Sequence[tuple[float, ...]],
                  r2: float) -> str:
    done = _DONE_STATES.get(state)
    if done is not None:
        return done
    for c in contacts:
        if (c[0] - x) ** 2 + (c[1] - y) ** 2 <= r2:
            return "detected"
    return "unseen"


def _entity_colors(frame: Frame, r2: float) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {k: [] for k in KINDS}
    for kind, x, y, state in frame.entities:
        out[kind].append(_STATE_COLOR[_entity_state(state, x, y, frame.contacts, r2)])
    return out


def _actions_seen(frames: Sequence[Frame]) -> list[str | None]:
    seen = {f.action for f in frames}
    order: list[str | None] = [a for a in ACTION_COLORS if a in seen]
    order += sorted(a for a in seen if a is not None and a not in ACTION_COLORS)
    if None in seen:
        order.append(None)
    return order


def _track(frames: Sequence[Frame]) -> tuple[np.ndarray, list[str]]:
    """Segments between consecutive ticks, each coloured by the action running from it."""
    xy = np.array([(f.x, f.y) for f in frames], dtype=float).reshape(-1, 2)
    segs = np.stack([xy[:-1], xy[1:]], axis=1) if len(xy) > 1 else np.zeros((0, 2, 2))
    return segs, [action_color(f.action) for f in frames[:-1]]


def _triangle(x: float, y: float, heading: float, length: float) -> np.ndarray:
    pts = np.array([(0.6, 0.0), (-0.4, 0.32), (-0.25, 0.0), (-0.4, -0.32)]) * length
    c, s = math.cos(heading), math.sin(heading)
    rot = np.array([[c, -s], [s, c]])
    return np.asarray(pts @ rot.T + np.array([x, y]))


def _marker(marker: str, face: str, label: str, size: float = 9.0, edge: str = _EDGE,
            **kw: Any) -> Line2D:
    return Line2D([], [], linestyle="none", marker=marker, markerfacecolor=face,
                  markeredgecolor=edge, markersize=size, label=label, **kw)


def _line(color: str, label: str, lw: float = 2.5, **kw: Any) -> Line2D:
    return Line2D([], [], color=color, lw=lw, label=label, **kw)


def _nice(v: float) -> float:
    """``v`` rounded to one significant digit (for the current's scale arrow)."""
    if v <= 0:
        return 0.0
    e = 10 ** math.floor(math.log10(v))
    return float(max(1, round(v / e)) * e)


def _current_grid(params: MarineParams, n: int) -> tuple[np.ndarray, np.ndarray]:
    nx = n if params.width >= params.height else max(3, round(n * params.width / params.height))
    ny = n if params.height >= params.width else max(3, round(n * params.height / params.width))
    xs = (np.arange(nx) + 0.5) * params.width / nx
    ys = (np.arange(ny) + 0.5) * params.height / ny
    return np.meshgrid(xs, ys)


def _current_uv(current: CurrentField, gx: np.ndarray, gy: np.ndarray,
                t: float) -> tuple[np.ndarray, np.ndarray]:
    uv = [current.at(float(x), float(y), t) for x, y in zip(gx.ravel(), gy.ravel(), strict=True)]
    a = np.array(uv, dtype=float).reshape(*gx.shape, 2)
    return a[..., 0], a[..., 1]


def _max_current(current: CurrentField, gx: np.ndarray, gy: np.ndarray, duration: float) -> float:
    if current.steady:
        u, v = _current_uv(current, gx, gy, 0.0)
        return float(np.hypot(u, v).max())
    best = 0.0
    for t in np.linspace(0.0, duration, 9):
        u, v = _current_uv(current, gx, gy, float(t))
        best = max(best, float(np.hypot(u, v).max()))
    return best


@dataclass
class _Map:
    """The static map: what was drawn and the legend entries explaining it."""

    ax: Axes
    quiver: Quiver | None
    grid: tuple[np.ndarray, np.ndarray]
    handles: list[Artist]


def _draw_map(ax: Axes, rec: EpisodeRecord, *, arrows: int, t: float,
              animated_current: bool = False, key_fontsize: float = 8.0) -> _Map:
    p = rec.params
    W, H = p.width, p.height
    ax.set_xlim(0, W)
    ax.set_ylim(0, H)
    ax.set_aspect("equal")
    ax.set_xlabel("x, east (m)")
    ax.set_ylabel("y, north (m)")
    ax.set_facecolor("#fbfdff")
    handles: list[Artist] = []
    # water current
    gx, gy = _current_grid(p, arrows)
    vmax = _max_current(rec.current, gx, gy, p.duration_s)
    quiver = None
    if vmax > 1e-9:
        spacing = min(W / gx.shape[1], H / gx.shape[0])
        u, v = _current_uv(rec.current, gx, gy, t)
        quiver = ax.quiver(gx, gy, u, v, angles="xy", scale_units="xy",
                           scale=vmax / (0.75 * spacing), color=_CURRENT_COLOR, width=0.0028,
                           headwidth=4.0, headlength=4.5, zorder=1, animated=animated_current)
        key = _nice(vmax)
        half = 0.5 * key / (vmax / (0.75 * spacing)) / W  # half the key arrow, axes fraction
        ax.quiverkey(quiver, 1.0 - half - 0.004, 1.012, key, f"current {key:g} m/s", labelpos="W",
                     coordinates="axes", color="#4a90c0", fontproperties={"size": key_fontsize},
                     zorder=6)
        label = "water current (at depth" + (")" if rec.current.steady else ", changes)")
        handles.append(_marker(r"$\rightarrow$", _CURRENT_COLOR, label, size=13,
                               edge=_CURRENT_COLOR))
    else:
        handles.append(Patch(facecolor="none", edgecolor="none", label="no water current"))
    # roadmap
    pts = np.array(rec.trace.roadmap_points, dtype=float).reshape(-1, 2)
    edges = [(pts[a], pts[b]) for a, b in rec.trace.roadmap_edges]
    ax.add_collection(LineCollection(edges, colors=_ROAD_COLOR, linewidths=0.6, zorder=1.5))
    ax.scatter(pts[:, 0], pts[:, 1], s=7, color="0.62", lw=0, zorder=1.6)
    handles.append(Line2D([], [], color=_ROAD_COLOR, lw=1.2, marker="o", markersize=3,
                          markerfacecolor="0.62", markeredgecolor="0.62",
                          label="roadmap (edges, waypoints)"))
    # zones
    c, d, b = p.comms, p.drop_off, p.base
    ax.add_patch(Circle((c.x, c.y), c.radius, facecolor=to_rgba(_COMMS_COLOR, 0.06),
                        edgecolor=_COMMS_COLOR, linestyle="--", lw=1.2, zorder=1.2))
    handles.append(Patch(facecolor=to_rgba(_COMMS_COLOR, 0.06), edgecolor=_COMMS_COLOR,
                         linestyle="--", label=f"comms range ({c.radius:g} m)"))
    ax.add_patch(Circle((d.x, d.y), d.radius, facecolor=to_rgba(_DROP_COLOR, 0.3),
                        edgecolor=_DROP_COLOR, lw=1.2, zorder=1.2))
    handles.append(Patch(facecolor=to_rgba(_DROP_COLOR, 0.3), edgecolor=_DROP_COLOR,
                         label=f"drop-off ({d.radius:g} m)"))
    ax.scatter([b.x], [b.y], marker="p", s=120, color="black", edgecolor="white", lw=1.0,
               zorder=6)
    handles.append(_marker("p", "black", "base (start)", size=10, edge="white"))
    return _Map(ax, quiver, (gx, gy), handles)


def _entity_handles() -> tuple[list[Artist], list[Artist]]:
    kinds: list[Artist] = [_marker(_KIND_MARKER[k][0], "0.8", _KIND_LABEL[k],
                                   size=math.sqrt(_KIND_MARKER[k][1]) * 0.9) for k in KINDS]
    states: list[Artist] = [Patch(facecolor=_STATE_COLOR[s], edgecolor=_EDGE,
                                  label=_STATE_LABEL[s]) for s in _STATES]
    return kinds, states


def _action_handles(actions: Sequence[str | None]) -> list[Artist]:
    return [_line(action_color(a), a if a is not None else _NO_ACTION_LABEL) for a in actions]


def _stack_legends(ax: Axes, columns: Sequence[Sequence[tuple[str, Sequence[Artist]]]],
                   fontsize: float, gap_px: float = 10.0) -> None:
    """Legends in columns, top-down, each placed below the previous (measured, no overlap)."""
    fig = ax.get_figure(root=True)
    assert isinstance(fig, Figure)
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    box = ax.get_window_extent(renderer)
    x = 0.0
    for column in columns:
        y = 1.0
        widest = 0.0
        for title, handles in column:
            if not handles:
                continue
            leg = Legend(ax, list(handles), [str(h.get_label()) for h in handles],
                         loc="upper left", bbox_to_anchor=(x, y), bbox_transform=ax.transAxes,
                         title=title, fontsize=fontsize, title_fontsize=fontsize + 0.5,
                         alignment="left", frameon=False, borderaxespad=0.0, borderpad=0.2,
                         handlelength=1.8, labelspacing=0.35, handletextpad=0.6)
            leg.get_title().set_fontweight("bold")
            ax.add_artist(leg)
            bb = leg.get_window_extent(renderer)
            y -= (bb.height + gap_px) / box.height
            widest = max(widest, bb.width)
            if y < -0.02:
                _log.warning("legend %r runs below its panel; use a larger size", title)
        x += (widest + 2 * gap_px) / box.width
    if x > 1.05:
        _log.warning("legends are wider than their panel (%.2f); use a larger size", x)


def _scenario_line(rec: EpisodeRecord) -> str:
    p = rec.params
    c = p.current
    cur = f"current {c.speed:g} m/s to {c.direction_deg:g}°"
    extras = []
    if c.shear:
        extras.append("shear")
    if c.vortices:
        extras.append(f"{len(c.vortices)} edd{'y' if len(c.vortices) == 1 else 'ies'}")
    if c.tidal_period_s > 0 and c.tidal_amplitude > 0:
        extras.append(f"tide {c.tidal_period_s:g} s")
    if extras:
        cur += " + " + ", ".join(extras)
    e = p.entities
    ents = f"{e.targets} targets, {e.mines} mines, {e.objects} objects, {e.clutter} clutter"
    return (f"{p.width:g} × {p.height:g} m, {p.duration_s:g} s · {cur} · {ents} · "
            f"tree of {rec.tree.size()} nodes, runtime {rec.runtime}")


def _result_line(rec: EpisodeRecord, scenario: str | None) -> str:
    info = rec.result.info
    n = {k: int(info.get(k, 0)) for k in ("reports", "false_reports", "disarms", "pickups",
                                           "deliveries")}
    false = f" (+{n['false_reports']} false)" if n["false_reports"] else ""
    name = f"{scenario} · " if scenario else "marine episode · "
    end = rec.frames[-1].time if rec.frames else 0.0
    how = "all done" if info.get("finished") else "time up"
    return (f"{name}seed {rec.seed} · reward {rec.result.reward:g} · reports "
            f"{n['reports']}{false} · disarms {n['disarms']} · pick-ups {n['pickups']} · "
            f"deliveries {n['deliveries']} · ended at {end:g} s ({how})")


# --- the PNG -------------------------------------------------------------------------------
def _events(frames: Sequence[Frame]) -> list[tuple[float, float, str, str]]:
    """``(time, reward, kind, new state)`` whenever an entity changed state."""
    out = []
    for prev, f in itertools.pairwise(frames):
        if prev.entities == f.entities:
            continue
        for (kind, _, _, s0), (_, _, _, s1) in zip(prev.entities, f.entities, strict=True):
            if s0 != s1:
                out.append((f.time, f.reward, kind, _DONE_STATES.get(s1, "unseen")))
    return out


_EVENT_LABEL = {("target", "done"): "report", ("mine", "done"): "disarm",
                ("object", "carried"): "pick-up", ("object", "delivered"): "delivery"}


def _draw_reward(ax: Axes, strip: Axes, rec: EpisodeRecord) -> None:
    frames = rec.frames
    ts = [0.0] + [f.time for f in frames]
    rs = [0.0] + [f.reward for f in frames]
    end = max(ts[-1] + rec.params.tick_period_s, rec.params.tick_period_s)
    ts.append(end)
    rs.append(rs[-1])
    ax.step(ts, rs, where="post", color="black", lw=1.6, zorder=2)
    seen: dict[str, Artist] = {}
    for t, r, kind, state in _events(frames):
        label = _EVENT_LABEL.get((kind, state), f"{kind} {state}")
        marker, area = _KIND_MARKER[kind]
        ax.scatter([t], [r], marker=marker, s=area * 0.8, color=_STATE_COLOR[state],
                   edgecolor=_EDGE, lw=0.7, zorder=3)
        seen.setdefault(label, _marker(marker, _STATE_COLOR[state], label,
                                       size=math.sqrt(area) * 0.8))
    top = max(rs)
    ax.set_ylim(-0.03 * max(top, 1.0), top * 1.22 + 1.0)
    ax.set_xlim(0.0, end)
    ax.set_ylabel("reward")
    ax.set_title("reward over time (events marked)", loc="left", fontsize=11)
    ax.grid(alpha=0.3)
    ax.tick_params(labelbottom=False)
    if seen:
        ax.legend(handles=list(seen.values()), loc="upper left", ncol=len(seen), fontsize=8.5,
                  frameon=True, framealpha=0.9, handletextpad=0.3, columnspacing=1.0)
    # the running action, as a strip of time spans
    spans: dict[str | None, list[tuple[float, float]]] = {}
    start = 0
    for i in range(1, len(frames) + 1):
        if i == len(frames) or frames[i].action != frames[start].action:
            t0 = frames[start].time
            t1 = frames[i].time if i < len(frames) else end
            spans.setdefault(frames[start].action, []).append((t0, t1 - t0))
            start = i
    for a, bars in spans.items():
        strip.broken_barh(bars, (0, 1), facecolors=action_color(a), lw=0)
    strip.set_xlim(0.0, end)
    strip.set_ylim(0, 1)
    strip.set_yticks([])
    strip.set_ylabel("action", rotation=0, ha="right", va="center", fontsize=9)
    strip.set_xlabel("time (s)")


def _png_figure(rec: EpisodeRecord, size: tuple[int, int], scenario: str | None) -> Figure:
    fig, _ = _figure(size, _PNG_DESIGN)
    fw, fh = fig.get_size_inches()
    p = rec.params
    frames = rec.frames
    # layout (inches): title band, map on the left, panels on the right
    top_band, bottom, left = 0.95, 0.6, 0.75
    side = min(fh - top_band - bottom, 0.5 * fw)
    aspect = p.width / p.height
    mw, mh = (side, side / aspect) if aspect >= 1 else (side * aspect, side)
    ax = _axes(fig, left, bottom + (side - mh), mw, mh)
    fig.text(0.5, 1 - 0.22 / fh, _result_line(rec, scenario), ha="center", va="top",
             fontsize=14, weight="bold")
    fig.text(0.5, 1 - 0.55 / fh, _scenario_line(rec), ha="center", va="top", fontsize=10.5,
             color="0.25")
    m = _draw_map(ax, rec, arrows=13, t=0.0)
    ax.set_title("map: track coloured by running action", loc="left", fontsize=11)
    r2 = p.work.match_radius ** 2
    # track
    segs, colors = _track(frames)
    ax.add_collection(LineCollection(list(segs), colors=colors, linewidths=2.0, zorder=3,
                                     capstyle="round"))
    # detections
    det = [(x, y, k) for f in frames for x, y, _, k in f.detections]
    true = np.array([(x, y) for x, y, k in det if k != "false_alarm"], dtype=float).reshape(-1, 2)
    false = np.array([(x, y) for x, y, k in det if k == "false_alarm"], dtype=float).reshape(-1, 2)
    ax.scatter(true[:, 0], true[:, 1], s=5, color="black", alpha=0.45, lw=0, zorder=4)
    ax.scatter(false[:, 0], false[:, 1], s=16, marker="x", color=_FALSE_ALARM_COLOR, lw=0.9,
               zorder=4)
    # entities, final state
    last = frames[-1]
    cols = _entity_colors(last, r2)
    for kind in KINDS:
        xy = np.array([(x, y) for k, x, y, _ in last.entities if k == kind],
                      dtype=float).reshape(-1, 2)
        marker, area = _KIND_MARKER[kind]
        ax.scatter(xy[:, 0], xy[:, 1], marker=marker, s=area, c=cols[kind] or None,
                   edgecolors=_EDGE, linewidths=0.8, zorder=5)
    # vehicle at the end
    L = 0.03 * max(p.width, p.height)
    ax.add_patch(Polygon(_triangle(last.x, last.y, last.heading, L), closed=True,
                         facecolor=_DEPTH_COLOR["submerged"], edgecolor="white", lw=0.8,
                         zorder=7))
    # right column: reward over time and the action strip, legends, the tree
    rx = left + mw + 0.65
    rw = fw - rx - 0.25
    r_h, s_h = 1.95, 0.22
    r_bottom = fh - top_band - r_h
    rax = _axes(fig, rx, r_bottom, rw, r_h)
    sax = _axes(fig, rx, r_bottom - 0.06 - s_h, rw, s_h)
    _draw_reward(rax, sax, rec)
    leg_top = r_bottom - 0.06 - s_h - 0.62
    leg_h = 2.55
    if side - mh >= leg_h + 0.75:  # a wide area leaves room for the legends below the map
        leg_ax = _axes(fig, left, bottom + (side - mh) - 0.7 - leg_h, mw, leg_h)
        tree_top = leg_top
    else:
        leg_ax = _axes(fig, rx - 0.45, leg_top - leg_h, rw + 0.45, leg_h)
        tree_top = leg_top - leg_h - 0.15
    leg_ax.set_axis_off()
    kinds, states = _entity_handles()
    sonar: list[Artist] = [
        _marker("o", "black", f"detection of an entity ({len(true)})", size=3, edge="black"),
        _marker("x", _FALSE_ALARM_COLOR, f"false alarm ({len(false)})", size=5,
                edge=_FALSE_ALARM_COLOR),
        Patch(facecolor=_DEPTH_COLOR["submerged"], edgecolor="white", label="vehicle at the end")]
    _stack_legends(leg_ax, [[("Map", m.handles), ("Sonar and vehicle", sonar)],
                            [("Entities (shape = type)", kinds),
                             ("Entity state (fill, at the end)", states)],
                            [("Track: running action", _action_handles(_actions_seen(frames)))]],
                   fontsize=9.0)
    tax = _axes(fig, rx - 0.45, 0.08, rw + 0.6, tree_top - 0.08)
    draw_tree(tax, rec.tree, rec.counts, title=f"the tree: ticks reaching each node (of "
              f"{len(frames)} ticks)", fontsize=10.0)
    return fig


def render_png(task: MarineTask, tree: Tree, seed: int, *, runtime: str = "py_trees",
               size: tuple[int, int] = _PNG_DESIGN, scenario: str | None = None,
               record: EpisodeRecord | None = None) -> bytes:
    """PNG bytes of one whole episode of ``tree`` in world ``seed`` (see the module text).

    ``size`` is (width, height) in pixels; ``scenario`` names the scenario in the title;
    ``record`` reuses an episode from :func:`record_episode` instead of running it.
    """
    size = _check_size(size)
    t0 = time.perf_counter()
    rec = record if record is not None else record_episode(task, tree, seed, runtime)
    if not rec.frames:  # pragma: no cover - an episode has at least one tick
        raise RuntimeError("the episode recorded no frames")
    t1 = time.perf_counter()
    fig = _png_figure(rec, size, scenario)
    meta = {"Title": _result_line(rec, scenario), "Software": "bt-search marine_sim.render",
            "Description": json.dumps({"seed": rec.seed, "reward": rec.result.reward,
                                       "runtime": rec.runtime, "tree": str(rec.tree)})}
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=fig.dpi, metadata=meta)
    _log.debug("render_png seed %d: episode %.2f s, drawing %.2f s", seed, t1 - t0,
               time.perf_counter() - t1)
    return buf.getvalue()
