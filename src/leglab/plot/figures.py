"""Matplotlib figures from computed arrays. Each function takes arrays (or a model and
the arrays computed from it) and an optional axes, and returns the figure or axes.

Importing this module puts Matplotlib on its Agg backend (files, no window): the figures are
written by :func:`save_figure` and :func:`write_animation`."""

from __future__ import annotations

import io
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from numpy.typing import ArrayLike, NDArray  # noqa: E402

from .._extras import missing  # noqa: E402
from .._types import Array  # noqa: E402
from ..chain.kinematics import forward_kinematics, link_frames  # noqa: E402
from ..chain.model import SerialChain  # noqa: E402
from ..errors import ModelError  # noqa: E402
from ..linkage.model import Linkage  # noqa: E402
from ..safefile import atomic_write  # noqa: E402
from ..terrain.tracks import Tracks  # noqa: E402
from ..units import rad_s_to_rpm  # noqa: E402

__all__ = ["draw_linkage", "draw_chain", "foot_path", "animate_linkage", "animate_chain", "save_figure", "write_animation",
           "check_figure_path", "FIGURE_FORMATS", "ANIMATION_FORMATS", "response", "foot_over_terrain", "walk_series",
           "animate_walk", "seed_histograms"]

FIGURE_FORMATS = (".png", ".svg", ".pdf")
"""Still figures: the format follows the file's extension (Matplotlib's writers)."""
ANIMATION_FORMATS = (".gif", ".mp4")
"""Animations: GIF (Pillow) or MP4 (H.264 by the ffmpeg that the ``imageio-ffmpeg`` wheel carries)."""


def draw_linkage(model: Linkage, xy: Array, *, ax: Any = None, path: Array | None = None, title: str | None = None) -> Any:
    """Draw the linkage at one configuration ``xy`` (J, 2) in mm; optionally the foot path."""
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 5))
    mm = 1000.0 * xy
    for b in model.bodies:
        pts = mm[list(b.points)]
        if len(pts) > 2:
            ax.fill(pts[:, 0], pts[:, 1], alpha=0.25, color="tab:blue")
            pts = np.vstack([pts, pts[:1]])
        ax.plot(pts[:, 0], pts[:, 1], "-", color="tab:blue", lw=2)
    g = mm[list(model.ground)]
    ax.plot(g[:, 0], g[:, 1], "^", color="k", ms=10, label="ground pivots")
    ax.plot(mm[:, 0], mm[:, 1], "o", color="tab:orange", ms=4)
    for name, (x, y) in zip(model.names, mm, strict=True):
        ax.annotate(name, (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8)
    if path is not None:
        fp = 1000 * path
        ax.plot(fp[:, 0], fp[:, 1], "--", color="tab:red", lw=1, label="foot path")
        low = np.nanmin(fp[:, 1])
        band = low + 0.05 * (np.nanmax(fp[:, 1]) - low)  # the stance band (docs/gait.md)
        st = fp[:, 1] <= band
        ax.plot(np.where(st, fp[:, 0], np.nan), np.where(st, fp[:, 1], np.nan), "-", color="tab:red", lw=2.5, label="stance")
        ax.axhline(low, color="0.4", lw=0.8, label="ground line")
    # the crank and the way it turns (the model's sense)
    c = mm[model.crank.refs[0]]
    r = float(np.hypot(*(mm[model.crank.point] - c)))
    arc = np.linspace(0.2, 1.6 * np.pi, 30)[:: int(model.sense)]
    ax.plot(c[0] + 0.6 * r * np.cos(arc), c[1] + 0.6 * r * np.sin(arc), color="0.3", lw=0.8)
    ax.annotate("", xy=(c[0] + 0.6 * r * np.cos(arc[-1]), c[1] + 0.6 * r * np.sin(arc[-1])),
                xytext=(c[0] + 0.6 * r * np.cos(arc[-3]), c[1] + 0.6 * r * np.sin(arc[-3])),
                arrowprops={"arrowstyle": "->", "color": "0.3", "lw": 0.8})
    ax.legend(fontsize=7, loc="best")
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(title or model.name)
    ax.grid(True, alpha=0.3)
    return ax


def foot_path(path: Array, stance: NDArray[np.bool_] | None = None, *, ax: Any = None, title: str = "foot path") -> Any:
    """The foot path (N, 2) in mm, with the stance samples marked."""
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
    mm = 1000.0 * path
    closed = np.vstack([mm, mm[:1]])
    ax.plot(closed[:, 0], closed[:, 1], "-", color="tab:blue", label="foot path")
    if stance is not None:
        ax.plot(mm[stance, 0], mm[stance, 1], ".", color="tab:green", ms=3, label="stance")
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return ax


def check_figure_path(path: str | os.PathLike[str], *, animation: bool = False) -> str:
    """The format a figure (or, with ``animation``, an animation) file's extension names, or a
    :class:`~leglab.errors.ModelError` naming the ones supported; call it before the work."""
    suffix = Path(path).suffix.lower()
    allowed = ANIMATION_FORMATS if animation else FIGURE_FORMATS
    if suffix not in allowed:
        what = "an animation" if animation else "a figure"
        raise ModelError(f"{path}: {what} is written as {', '.join(allowed)}; the extension names the format"
                         + (f" (got {suffix!r})" if suffix else " (no extension given)"))
    return suffix[1:]


def save_figure(fig: Any, path: str | os.PathLike[str]) -> None:
    """Save a figure atomically in the format its extension names (PNG, SVG or PDF)."""
    fmt = check_figure_path(path)
    buf = io.BytesIO()
    meta = {"png": {"Software": "leglab"}, "svg": {"Date": None}, "pdf": {"CreationDate": None}}[fmt]
    fig.savefig(buf, format=fmt, dpi=120, bbox_inches="tight", metadata=meta)
    plt.close(fig)
    atomic_write(path, buf.getvalue())


def _grab(fig: Any) -> NDArray[np.uint8]:
    """The figure's pixels (H, W, 3) after one canvas draw."""
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


def write_animation(frames: Sequence[NDArray[np.uint8]], path: str | os.PathLike[str], *, fps: float = 24) -> None:
    """Frames (each (H, W, 3) uint8, all the same size) as a GIF or an MP4, by the extension,
    written atomically. MP4 is H.264 in yuv420p (plays everywhere); frames are padded to even
    sizes, which that needs."""
    from PIL import Image

    fmt = check_figure_path(path, animation=True)
    if not frames:
        raise ModelError(f"{path}: an animation needs at least one frame")
    if fmt == "gif":
        # an octree palette per frame keeps the few pixels of a marker colour (red feet) apart from its neighbours
        images = [Image.fromarray(f).quantize(colors=255, method=Image.Quantize.FASTOCTREE) for f in frames]
        buf = io.BytesIO()
        images[0].save(buf, format="GIF", save_all=True, append_images=images[1:], duration=int(round(1000 / fps)), loop=0)
        atomic_write(path, buf.getvalue())
        return
    try:
        import imageio_ffmpeg
    except ImportError as exc:
        raise missing("video", "MP4 animations", exc) from None

    h, w = frames[0].shape[:2]
    H, W = h + h % 2, w + w % 2
    with tempfile.TemporaryDirectory() as tmp:
        movie = Path(tmp) / "movie.mp4"
        writer = imageio_ffmpeg.write_frames(str(movie), (W, H), fps=fps, codec="libx264", pix_fmt_out="yuv420p",
                                             macro_block_size=1, quality=7, ffmpeg_log_level="error",
                                             output_params=["-movflags", "+faststart"])
        writer.send(None)  # start the encoder
        for f in frames:
            padded = np.full((H, W, 3), 255, np.uint8)
            padded[:h, :w] = f
            writer.send(np.ascontiguousarray(padded))
        writer.close()
        atomic_write(path, movie.read_bytes())


def animate_linkage(model: Linkage, xy: Array, path: str | os.PathLike[str], *, fps: int = 24,
                    angles: Array | None = None) -> None:
    """An animation (GIF or MP4, by the extension) of the configurations ``xy`` (N, J, 2), one
    crank turn at the crank angles ``angles`` (rad; evenly over a turn by default), written
    atomically."""
    check_figure_path(path, animation=True)
    fig, ax = plt.subplots(figsize=(5, 4.5), dpi=90)
    foot = xy[:, model.foot]
    lo = 1000 * np.nanmin(xy.reshape(-1, 2), axis=0) - 10
    hi = 1000 * np.nanmax(xy.reshape(-1, 2), axis=0) + 10
    deg = np.linspace(0.0, 360.0, xy.shape[0], endpoint=False) if angles is None else np.degrees(np.asarray(angles))
    frames = []
    for k in range(xy.shape[0]):
        ax.clear()
        draw_linkage(model, xy[k], ax=ax, path=foot, title=f"{model.name}: crank at {deg[k]:.0f} deg")
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        frames.append(_grab(fig))
    plt.close(fig)
    write_animation(frames, path, fps=fps)


def _chain_points(model: SerialChain, q: Array) -> tuple[Array, Array]:
    """Joint origins (n + 2, 3) from the base to the tool, and the tool pose (4, 4)."""
    frames = link_frames(model, q)
    tool = forward_kinematics(model, q)
    return np.vstack([frames[:, :3, 3], tool[None, :3, 3]]), tool


def _chain_limits(model: SerialChain, qs: Array) -> tuple[Array, float]:
    pts = np.concatenate([_chain_points(model, q)[0] for q in qs])
    centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    half = max(0.5 * float(np.max(np.ptp(pts, axis=0))), 1e-3) * 1.15
    return centre, half


def draw_chain(model: SerialChain, q: ArrayLike, *, ax: Any = None, title: str | None = None, limits: tuple[Array, float] | None = None,
               axes_length: float | None = None) -> Any:
    """A 3-D stick figure of a serial chain at ``q`` (n,): the base frame, a line through the
    joint origins (revolute joints as circles, prismatic as squares), the tool frame's axes
    (x red, y green, z blue). Lengths in mm; returns the 3-D axes."""
    q = np.asarray(q, float)
    if ax is None:
        fig = plt.figure(figsize=(6, 5))
        ax = fig.add_subplot(projection="3d")
    pts, tool = _chain_points(model, q)
    mm = 1000 * pts
    ax.plot(mm[:, 0], mm[:, 1], mm[:, 2], "-", color="tab:blue", lw=3, label="links")
    frames = link_frames(model, q)
    for i in range(model.n):  # joint i moves about/along z of frame i - 1 (standard DH) or frame i (modified)
        j = mm[i] if model.convention.value == "standard" else 1000 * frames[i + 1, :3, 3]
        ax.plot([j[0]], [j[1]], [j[2]], "s" if model.prismatic[i] else "o", color="tab:orange", ms=6)
    ax.plot([mm[0, 0]], [mm[0, 1]], [mm[0, 2]], "^", color="k", ms=10, label="base")
    span = float(np.max(np.ptp(mm, axis=0))) if mm.shape[0] > 1 else 100.0
    L = axes_length if axes_length is not None else 0.15 * max(span, 1.0)
    for k, colour in enumerate(("tab:red", "tab:green", "tab:blue")):
        e = L * tool[:3, k]
        o = 1000 * tool[:3, 3]
        ax.plot([o[0], o[0] + e[0]], [o[1], o[1] + e[1]], [o[2], o[2] + e[2]], "-", color=colour, lw=2)
    centre, half = limits if limits is not None else _chain_limits(model, q[None])
    c, h = 1000 * centre, 1000 * half
    ax.set_xlim(c[0] - h, c[0] + h)
    ax.set_ylim(c[1] - h, c[1] + h)
    ax.set_zlim(c[2] - h, c[2] + h)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    ax.set_title(title or model.name, fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    return ax


def animate_chain(model: SerialChain, qs: ArrayLike, path: str | os.PathLike[str], *, fps: int = 24,
                  labels: Sequence[str] | None = None) -> None:
    """An animation (GIF or MP4, by the extension) of a chain along the joint trajectory
    ``qs`` (N, n), with fixed axes so that the motion reads; written atomically."""
    check_figure_path(path, animation=True)
    qs = np.asarray(qs, float)
    limits = _chain_limits(model, qs)
    fig = plt.figure(figsize=(5, 4.5), dpi=90)
    ax = fig.add_subplot(projection="3d")
    frames = []
    for k, q in enumerate(qs):
        ax.clear()
        draw_chain(model, q, ax=ax, limits=limits, title=None if labels is None else labels[k])
        frames.append(_grab(fig))
    plt.close(fig)
    write_animation(frames, path, fps=fps)


def response(results: list[Any], labels: list[str], *, title: str, styles: list[str] | None = None) -> Any:
    """The paper's Figures 2-4 layout: foot displacement, velocity, acceleration (body
    frame, x and y) and crank torque against time, one line per result."""
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    styles = styles or ["-"] * len(results)
    for i, (r, lab, st) in enumerate(zip(results, labels, styles, strict=True)):
        s = r.series
        rev = s["t"]
        # one colour pair per result, the same in every panel: x darker, y lighter
        cx, cy = plt.get_cmap("tab20")(4 * i % 20), plt.get_cmap("tab20")((4 * i + 1) % 20)
        for ax, key, scale, name in (
            (axes[0, 0], "foot_{}_body", 1000.0, "foot position from the hip (mm)"),
            (axes[0, 1], "foot_v{}_body", 1000.0, "foot velocity (mm/s)"),
            (axes[1, 0], "foot_a{}_body", 1000.0, "foot acceleration (mm/s²)"),
        ):
            ax.plot(rev, scale * s[key.format("x")], st, color=cx, lw=1, label=f"{lab}, x")
            ax.plot(rev, scale * s[key.format("y")], st, color=cy, lw=1, label=f"{lab}, y")
            ax.set_ylabel(name)
        axes[1, 1].plot(rev, 1000.0 * s["crank_torque"], st, color=cx, lw=1, label=lab)
    axes[1, 1].set_ylabel("crank torque (N·mm)")
    for ax in axes.ravel():
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    for ax in axes[1]:
        ax.set_xlabel("time (s)")
    fig.suptitle(title, fontsize=10, wrap=True)
    fig.tight_layout()
    return fig


def foot_over_terrain(results: list[Any], labels: list[str], *, title: str = "foot path over the terrain") -> Any:
    """Foot world paths over the terrain profile they walked, in mm."""
    fig, ax = plt.subplots(figsize=(11, 3.5))
    for r, lab in zip(results, labels, strict=True):
        s = r.series
        ax.plot(1000 * s["foot_x_world"], 1000 * s["terrain_height"], "-", color="0.5", lw=0.8)
        ax.plot(1000 * s["foot_x_world"], 1000 * s["foot_y_world"], lw=1, label=lab)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(title + " (grey: terrain)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def walk_series(walks: list[Any], labels: list[str], *, title: str) -> Any:
    """The machine walking: body height and pitch, feet in contact and their total normal
    force, stability margin, crank speed, motor torque and electrical power against time."""
    fig, axes = plt.subplots(4, 2, figsize=(12, 10), sharex=True)
    panels = [
        ("z", 1000.0, "body height (mm)"), ("pitch", 180 / np.pi, "body pitch (deg, + nose down)"),
        ("feet_in_contact", 1.0, "feet in contact"), (None, 1.0, "total normal force (N)"),
        ("stability_margin", 1000.0, "stability margin (mm)"), ("crank_speed", rad_s_to_rpm(1.0), "crank speed (rpm)"),
        ("motor_torque", 1000.0, "motor torque at the crank (N·mm)"), ("electrical_power", 1.0, "electrical power (W)"),
    ]
    for r, lab in zip(walks, labels, strict=True):
        s = r.series
        for ax, (key, scale, name) in zip(axes.ravel(), panels, strict=True):
            y = r.feet["normal_force"].sum(axis=1) if key is None else s[key]
            ax.plot(s["t"], scale * np.where(np.isfinite(y), y, np.nan), lw=0.9, label=lab)
            ax.set_ylabel(name, fontsize=8)
    for ax in axes.ravel():
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig


def animate_walk(walk: Any, terrain: Any, path: str | os.PathLike[str], *, chassis: Any = None, frames: int = 60, fps: int = 12) -> None:
    """Side view of a walk (x-z plane) following the body: the terrain (the left track of a
    ``(left, right)`` pair), the body's box (``chassis``: its size and centre; a 0.1 m box at
    the crank axis without one) with its pitch, lines from the crank axis to every foot
    (filled while it carries load), and the time in each frame. GIF or MP4, by the extension.

    The view moves with the body: x is drawn relative to the body, so the axes, ticks and
    labels are drawn once and each frame redraws only the moving artists (blitting), about
    a tenth of a full canvas draw."""
    from matplotlib.patches import Polygon

    check_figure_path(path, animation=True)
    s = walk.series
    idx = np.linspace(0, s["t"].size - 1, min(frames, s["t"].size)).astype(int)
    x_all = walk.feet["x"]
    half = max(0.15, 0.6 * float(np.nanmax(np.ptp(x_all, axis=1))))
    xs = np.linspace(float(np.nanmin(x_all)) - half, float(np.nanmax(x_all)) + half, 2000)
    ground = None if terrain is None else Tracks.of(terrain).left
    hs = np.zeros_like(xs) if ground is None else ground.height(xs)
    L, _, H = (0.1, 0.1, 0.02) if chassis is None else chassis.size
    ox, _, oz = (0.0, 0.0, 0.0) if chassis is None else chassis.center
    fig, ax = plt.subplots(figsize=(8, 3.6), dpi=90)
    fig.subplots_adjust(bottom=0.17, top=0.9)
    bottom = 1000 * (hs.min() - 0.01)
    ax.set_xlim(-1000 * half, 1000 * half)
    ax.set_ylim(bottom, 1000 * (float(np.nanmax(s["z"])) + H + 0.02))
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x relative to the body (mm)")
    ax.set_ylabel("z (mm)")
    ax.set_title(f"{walk.walker} on {walk.terrain} (red: feet carrying load)", fontsize=8)
    K = x_all.shape[1]
    fill = Polygon(np.zeros((0, 2)), closed=True, color="0.8", lw=0)
    ax.add_patch(fill)
    (line,) = ax.plot([], [], color="0.4", lw=0.8)
    (body,) = ax.plot([], [], color="tab:orange", lw=1.5)
    legs = [ax.plot([], [], color="tab:blue", lw=0.6, alpha=0.5)[0] for _ in range(K)]
    (up,) = ax.plot([], [], "o", mfc="white", mec="tab:blue", ms=4)
    (down,) = ax.plot([], [], "o", color="tab:red", ms=4)
    clock = ax.text(0.01, 0.97, "", transform=ax.transAxes, va="top", fontsize=8)
    moving = [fill, line, body, *legs, up, down, clock]
    for artist in moving:
        artist.set_animated(True)
    fig.canvas.draw()  # the static part, once
    background = fig.canvas.copy_from_bbox(fig.bbox)  # type: ignore[attr-defined]
    box = np.array([[-L / 2, -H / 2], [L / 2, -H / 2], [L / 2, H / 2], [-L / 2, H / 2], [-L / 2, -H / 2]]) + [ox, oz]
    images = []
    for i in idx:
        xb = s["x"][i]
        gx = 1000 * (xs - xb)
        fill.set_xy(np.column_stack([np.r_[gx[0], gx, gx[-1]], np.r_[bottom, 1000 * hs, bottom]]))
        line.set_data(gx, 1000 * hs)
        c, p = np.cos(s["pitch"][i]), np.sin(s["pitch"][i])
        body.set_data(1000 * (c * box[:, 0] + p * box[:, 1]), 1000 * (s["z"][i] - p * box[:, 0] + c * box[:, 1]))
        fx, fz = walk.feet["x"][i] - xb, walk.feet["z"][i]
        for j, ln in enumerate(legs):
            ln.set_data(1000 * np.array([0.0, fx[j]]), 1000 * np.array([s["z"][i], fz[j]]))
        on = walk.feet["contact"][i] > 0
        up.set_data(1000 * fx[~on], 1000 * fz[~on])
        down.set_data(1000 * fx[on], 1000 * fz[on])
        clock.set_text(f"t = {s['t'][i]:.2f} s, body at x = {1000 * xb:.0f} mm")
        fig.canvas.restore_region(background)  # type: ignore[attr-defined]
        for artist in moving:
            ax.draw_artist(artist)
        images.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())  # type: ignore[attr-defined]
    plt.close(fig)
    write_animation(images, path, fps=fps)


def seed_histograms(summaries: list[dict[str, Any]]) -> Any:
    """Histograms across terrain seeds of torque peak, cost of transport and minimum stability margin."""
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.2))
    for ax, (key, scale, name) in zip(axes, (("torque_peak_Nm", 1000.0, "torque peak (N·mm)"),
                                             ("cost_of_transport", 1.0, "cost of transport"),
                                             ("min_stability_margin_m", 1000.0, "min stability margin (mm)")), strict=True):
        v = np.array([s[key] for s in summaries], float) * scale
        ax.hist(v[np.isfinite(v)], bins=max(5, len(v) // 4))
        ax.set_xlabel(name)
        ax.set_ylabel("runs")
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"{len(summaries)} terrain seeds")
    fig.tight_layout()
    return fig
