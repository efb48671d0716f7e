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
           "animate_walk", "seed_histograms", "walk_scene", "WalkScene", "supporting", "weight", "throw_colours",
           "GRAVITY"]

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
    return _pixels(fig.canvas)


def _image(canvas: Any) -> Any:
    """An Agg canvas's pixels as they are, a Pillow RGB image (Pillow drops the alpha many times
    faster than NumPy's strided copy)."""
    from PIL import Image

    return Image.frombuffer("RGBA", canvas.get_width_height(), canvas.buffer_rgba(), "raw", "RGBA", 0, 1).convert("RGB")


def _pixels(canvas: Any) -> NDArray[np.uint8]:
    """An Agg canvas's pixels (H, W, 3)."""
    return np.asarray(_image(canvas))


class _Stamps:
    """Text that changes every frame, written by Pillow on the frame's pixels in Matplotlib's
    own font (a Matplotlib text costs ~10 ms a draw, Pillow's ~0.1 ms)."""

    def __init__(self, fig: Any) -> None:
        from matplotlib import font_manager
        from PIL import ImageFont

        self.height = fig.canvas.get_width_height()[1]
        self.px = fig.dpi / 72.0
        path = font_manager.findfont(font_manager.FontProperties())
        self.fonts = {size: ImageFont.truetype(path, round(size * self.px)) for size in (10, 15)}

    def pixel(self, transform: Any, xy: tuple[float, float]) -> tuple[float, float]:
        """Image pixel (x right, y down) of a point in the coordinates of ``transform``."""
        x, y = transform.transform(xy)
        return float(x), float(self.height - y)

    def stamp(self, image: Any, texts: list[tuple[float, float, str, int, str]]) -> NDArray[np.uint8]:
        """``image`` with each ``(x, y, text, size in pt, anchor)`` written on it, as pixels (H, W, 3)."""
        from PIL import ImageDraw

        draw = ImageDraw.Draw(image)
        for x, y, text, size, anchor in texts:
            draw.text((x, y), text, fill=(0, 0, 0) if size > 10 else (77, 77, 77), font=self.fonts[size], anchor=anchor)
        return np.asarray(image)


def write_animation(frames: Sequence[NDArray[np.uint8]], path: str | os.PathLike[str], *, fps: float = 24) -> None:
    """Frames (each (H, W, 3) uint8, all the same size) as a GIF or an MP4, by the extension,
    written atomically. MP4 is H.264 in yuv420p (plays everywhere); frames are padded to even
    sizes, which that needs."""
    from PIL import Image

    fmt = check_figure_path(path, animation=True)
    if not frames:
        raise ModelError(f"{path}: an animation needs at least one frame")
    if fmt == "gif":
        # one octree palette from a few frames side by side keeps the few pixels of a marker colour (red
        # feet) apart from its neighbours; one palette for all frames is 3x faster to map and to encode
        picks = np.unique(np.linspace(0, len(frames) - 1, min(4, len(frames))).astype(int))
        palette = Image.fromarray(np.concatenate([frames[k] for k in picks], axis=0)).quantize(
            colors=255, method=Image.Quantize.FASTOCTREE)
        images = [Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in frames]
        buf = io.BytesIO()
        images[0].save(buf, format="GIF", save_all=True, append_images=images[1:], duration=int(round(1000 / fps)), loop=0,
                       optimize=False)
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
    """The paper's Figures 2-4 from rig runs (:class:`~leglab.rig.RigResult`), against time.

    One run (Figures 2 and 3): foot displacement, velocity, acceleration (body frame; x
    solid, y dashed) and crank torque. Several (Figure 4, a comparison): the crank torque of
    each, its peak and RMS (bars, labelled), the force input (the ground's force on the foot,
    x and y, as each run's load gave it) and the foot's displacement (marked identical when
    the motion is the same in every run, as under an ideal speed source). ``styles``: a
    line style per run (by default, each its own)."""
    if len(results) != len(labels):
        raise ModelError(f"labels: one per result ({len(results)}), got {len(labels)}")
    if styles is not None and len(styles) != len(results):
        raise ModelError(f"styles: one per result ({len(results)}), got {len(styles)}")
    if len(results) > 1:
        return _rig_comparison(results, labels, title=title, styles=styles)
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for r, lab in zip(results, labels, strict=True):
        s = r.series
        for ax, key, name in (
            (axes[0, 0], "foot_{}_body", "foot position from the hip (mm)"),
            (axes[0, 1], "foot_v{}_body", "foot velocity (mm/s)"),
            (axes[1, 0], "foot_a{}_body", "foot acceleration (mm/s²)"),
        ):
            ax.plot(s["t"], 1000.0 * s[key.format("x")], "-", color=_COLOURS[0], lw=1, label=f"{lab}, x")
            ax.plot(s["t"], 1000.0 * s[key.format("y")], "--", color=_COLOURS[1], lw=1.2, label=f"{lab}, y")
            ax.set_ylabel(name)
        axes[1, 1].plot(s["t"], 1000.0 * s["crank_torque"], "-", color=_COLOURS[0], lw=1,
                        label=f"{lab}: {_peak_rms(r)}")
    axes[1, 1].set_ylabel("crank torque (N·mm)")
    for ax in axes.ravel():
        ax.grid(True, alpha=0.3)
        # a fixed corner, not Matplotlib's "best", which tests every candidate box against each
        # of the thousands of samples of every line (about 0.7 s a figure)
        ax.legend(fontsize=8, loc="upper right", framealpha=0.85)
    for ax in axes[1]:
        ax.set_xlabel("time (s)")
    fig.suptitle(title, fontsize=11, wrap=True)
    fig.tight_layout()
    return fig


def _torque_stats(r: Any) -> tuple[float, float]:
    """Peak |torque| and RMS torque (N·mm) of a rig run, from its series."""
    tau = 1000.0 * np.asarray(r.series["crank_torque"], float)
    tau = tau[np.isfinite(tau)]
    return (float(np.max(np.abs(tau))), float(np.sqrt(np.mean(tau ** 2)))) if tau.size else (float("nan"), float("nan"))


def _peak_rms(r: Any) -> str:
    peak, rms = _torque_stats(r)
    return f"peak {peak:.3g}, RMS {rms:.3g} N·mm"


def _rig_comparison(results: list[Any], labels: list[str], *, title: str, styles: list[str] | None) -> Any:
    """Figure 4: the crank torque of several rig runs, its peak and RMS, the force input, the motion."""
    fig = plt.figure(figsize=(12, 10))
    gs = fig.add_gridspec(3, 2, width_ratios=[2.2, 1], hspace=0.5, wspace=0.25)
    ax_tau, ax_bar = fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[0, 1])
    ax_fx = fig.add_subplot(gs[1, 0], sharex=ax_tau)
    ax_fy = fig.add_subplot(gs[1, 1])
    small = _small_torque(results)
    ax_foot = fig.add_subplot(gs[2, 0] if small else gs[2, :], sharex=ax_tau)
    ax_fx.set_label("force input x")
    ax_fy.set_label("force input y")
    for i, (r, lab) in enumerate(zip(results, labels, strict=True)):
        s, st = r.series, _style(i)
        if styles is not None:
            st["ls"] = styles[i]
        ax_tau.plot(s["t"], 1000.0 * s["crank_torque"], lw=1.1, label=f"{lab}: {_peak_rms(r)}", **st)
        ax_fx.plot(s["t"], s["ground_force_x"], lw=1.1, label=lab, **st)
        ax_fy.plot(s["t"], s["ground_force_y"], lw=1.1, label=lab, **st)
    same = _same_motion(results)
    _foot_panel(ax_foot, results[:1] if same else results, [""] if same else labels)
    _torque_bars(ax_bar, results, labels)
    if small:
        _small_torque_panel(fig.add_subplot(gs[2, 1]), results, labels, styles)
    ax_tau.set_ylabel("crank torque (N·mm)")
    ax_fx.set_ylabel("force input x: ground on foot (N)")
    ax_fy.set_ylabel("force input y: ground on foot (N)")
    ax_fy.set_xlabel("time (s)")
    ax_foot.set_ylabel("foot from the hip (mm)")
    ax_foot.set_xlabel("time (s)")
    ax_foot.set_title("foot position (body frame): " + ("the same in every run (the motion is prescribed)" if same
                                                         else "the runs' motions differ"), fontsize=9)
    ax_tau.set_title("crank torque", fontsize=9)
    ax_fx.set_title("\n".join(["the force input (each run's load, as applied to the foot)",
                               *(f"{lab}: {r.load}" for r, lab in zip(results, labels, strict=True))]), fontsize=8)
    for ax in (ax_tau, ax_fx, ax_fy, ax_foot):
        ax.grid(True, alpha=0.3)
        # a fixed corner, not Matplotlib's "best", which tests every candidate box against each
        # of the thousands of samples of every line (about 0.7 s a figure)
        ax.legend(fontsize=8, loc="upper right", framealpha=0.85)
    fig.suptitle(title, fontsize=11, wrap=True)
    return fig


def _foot_panel(ax: Any, results: list[Any], labels: list[str]) -> None:
    """The foot's body-frame x (solid) and y (dashed) of each run."""
    for i, (r, lab) in enumerate(zip(results, labels, strict=True)):
        s, colour = r.series, _style(i)["color"]
        pre = f"{lab}, " if lab else ""
        ax.plot(s["t"], 1000.0 * s["foot_x_body"], "-", color=colour, lw=1.1, label=f"{pre}x")
        ax.plot(s["t"], 1000.0 * s["foot_y_body"], "--", color=colour, lw=1.1, label=f"{pre}y")


def _small_torque(results: list[Any]) -> bool:
    """The first run's torque peak is under a fifth of the largest (a flat line on the common scale)."""
    peaks = [_torque_stats(r)[0] for r in results]
    return bool(np.isfinite(peaks).all() and peaks[0] < 0.2 * max(peaks))


def _small_torque_panel(ax: Any, results: list[Any], labels: list[str], styles: list[str] | None) -> None:
    """The first run's crank torque on its own scale."""
    ax.set_label("small torque")
    s, st = results[0].series, _style(0)
    if styles is not None:
        st["ls"] = styles[0]
    ax.plot(s["t"], 1000.0 * s["crank_torque"], lw=1.1, **st)
    ax.set_title(f"crank torque, {labels[0]} on its own scale", fontsize=9)
    ax.set_ylabel("crank torque (N·mm)")
    ax.set_xlabel("time (s)")
    ax.grid(True, alpha=0.3)


def _torque_bars(ax: Any, results: list[Any], labels: list[str]) -> None:
    """Peak |torque| and RMS torque per run as labelled bars (a small torque stays readable)."""
    stats = np.array([_torque_stats(r) for r in results])
    x = np.arange(len(results))
    for j, (name, hatch) in enumerate((("peak |torque|", ""), ("RMS torque", "//"))):
        bars = ax.bar(x + (j - 0.5) * 0.38, stats[:, j], 0.38, label=name, color=["0.25", "0.7"][j], hatch=hatch,
                      edgecolor="k", lw=0.6)
        ax.bar_label(bars, fmt="%.3g", fontsize=8, padding=2)
    ax.set_xticks(x, labels=labels, fontsize=8)
    ax.set_ylabel("N·mm")
    ax.set_title("peak and RMS of the crank torque", fontsize=9)
    ax.legend(fontsize=8, loc="upper left", ncol=2)
    top = float(np.nanmax(stats)) if np.isfinite(stats).any() else 0.0
    ax.set_ylim(0.0, 1.4 * top if top > 0 else 1.0)  # headroom: the legend above the tallest bar's label
    ax.grid(True, axis="y", alpha=0.3)


def _same_motion(results: list[Any]) -> bool:
    """The foot moves the same way in every run (same times, same body-frame path to 1 µm)."""
    ref = results[0].series
    for r in results[1:]:
        s = r.series
        if s["t"].shape != ref["t"].shape or not np.allclose(s["t"], ref["t"]):
            return False
        for key in ("foot_x_body", "foot_y_body"):
            if not np.allclose(s[key], ref[key], rtol=0.0, atol=1e-6, equal_nan=True):
                return False
    return True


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


GRAVITY = 9.81
"""m/s^2: the gravity in a walk's ``m g`` when no walker is given (the :class:`~leglab.walker.Walker` default)."""

_THROW_COLOURS = ("#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d", "#666666")
"""Legs on the same crank throw share a colour (ColorBrewer's Dark2: distinct hues, print-safe)."""

_LINESTYLES: tuple[Any, ...] = ("-", "--", ":", "-.", (0, (5, 1, 1, 1, 1, 1)))
_COLOURS = ("0.05", "#d95f02", "#1f78b4", "#33a02c", "#6a3d9a")
"""One walk or run per entry: a line style (it survives greyscale) and a colour of a distinct lightness."""


def _style(i: int) -> dict[str, Any]:
    return {"ls": _LINESTYLES[i % len(_LINESTYLES)], "color": _COLOURS[i % len(_COLOURS)]}


def weight(walk: Any, walker: Any = None) -> float:
    """The machine's weight ``m g`` (N): the walk's recorded mass times the walker's gravity
    (:data:`GRAVITY` without a walker)."""
    g = GRAVITY if walker is None else float(walker.gravity)
    return float(walk.summary["mass_kg"]) * g


def supporting(walk: Any, *, walker: Any = None, fraction: float | None = None) -> NDArray[np.bool_]:
    """(T, K) the feet that support the machine: by default the walk's own rule (its feet's
    ``contact`` column, :mod:`leglab.walker.record`: the mean normal force over
    :data:`~leglab.walker.summary.SUPPORT_TIME` reaching :data:`~leglab.walker.summary.SUPPORT_SHARE`
    of ``m g``, kept until all of that window is under it); with ``fraction``, every sample
    whose normal force is above that fraction of ``m g``."""
    if fraction is None:
        return np.asarray(walk.feet["contact"], float) > 0
    if not 0 <= fraction < 1:
        raise ModelError(f"support fraction: between 0 and 1 of m g, got {fraction!r}")
    fn = np.nan_to_num(np.asarray(walk.feet["normal_force"], float))
    return fn > fraction * weight(walk, walker)


def _support_rule(fraction: float | None) -> str:
    """The supporting rule in words, for a figure's caption."""
    if fraction is not None:
        return f"normal force above {100 * fraction:.0f} % of m g"
    from ..walker.summary import SUPPORT_SHARE, SUPPORT_TIME

    return f"mean normal force over {1000 * SUPPORT_TIME:.0f} ms at least {100 * SUPPORT_SHARE:.0f} % of m g"


def throw_colours(walker: Any) -> list[Any]:
    """A colour per leg, the same for the legs on one crank throw (pin phase on the shaft)."""
    ph = [round(float(np.mod(leg.phase, 2 * np.pi)) % (2 * np.pi), 6) for leg in walker.legs]
    uniq = sorted(set(ph))
    if len(uniq) <= len(_THROW_COLOURS):
        return [_THROW_COLOURS[uniq.index(p)] for p in ph]
    cmap = plt.get_cmap("hsv")
    return [cmap(p / (2 * np.pi)) for p in ph]


class WalkScene:
    """A walk's side view (the x-z plane, seen from the right: the right legs are the near
    side) as Matplotlib artists made once and updated per frame (blitting on Agg).

    Each frame draws every leg's linkage (:func:`leglab.plot.scene.leg_segments`: solved at
    the recorded crank angle, placed on the recorded body pose), near-side legs strong and
    far-side ones faint, coloured by crank throw; the body's box with its pitch; the ground
    (the near track filled, the far one dashed when they differ) with marks every 10 mm that
    move with it and labels of the distance from the walk's start; the supporting feet
    (:func:`supporting`) and the ground's force on them (arrows, ``m g`` to scale); the time,
    the distance and the speed. The view follows the body: x is drawn relative to it.

    Attributes
    ----------
    fig, ax : the figure and its axes
    index : (F,) the records drawn, one per frame
    legs : per leg, in the walker's order, ``(collection, slice)``: its bars are the segments
        ``slice`` of that :class:`~matplotlib.collections.LineCollection` (one for each side)
    near : (K,) the legs drawn strong
    """

    def __init__(self, walk: Any, terrain: Any = None, *, walker: Any = None, chassis: Any = None, frames: int = 60,
                 support: float | None = None, width: int = 1280) -> None:
        if not isinstance(frames, (int, np.integer)) or frames < 1:
            raise ModelError(f"frames: a whole number, at least 1, got {frames!r}")
        if not isinstance(width, (int, np.integer)) or not 320 <= width <= 4096:
            raise ModelError(f"width: a whole number of pixels from 320 to 4096, got {width!r}")
        from .scene import leg_segments

        s = walk.series
        self.walk, self.s = walk, s
        self.index = _drawable(s, int(frames))
        self.on = supporting(walk, walker=walker, fraction=support)
        self.mg = weight(walk, walker)
        if walker is not None:
            self.segs, _ = leg_segments(walker, walk, self.index)
            self.colours = throw_colours(walker)
            self.near = np.array([leg.y <= 0 for leg in walker.legs], bool)
            self.phases = [float(np.degrees(np.mod(leg.phase, 2 * np.pi))) for leg in walker.legs]
            chassis = walker.chassis if chassis is None else chassis
        else:
            self.segs, self.colours, self.phases = [], [], []
            self.near = np.ones(walk.feet["x"].shape[1], bool)
        self.box = _chassis_box(chassis)
        self._limits(terrain)
        self._figure(walk, int(width))
        self._ground_grid()
        self._make_artists()

    def _limits(self, terrain: Any) -> None:
        s, idx = self.s, self.index
        xb = s["x"][idx]
        rel = [np.abs(self.walk.feet["x"][idx] - xb[:, None]).ravel(), np.abs(self.box[:, 0])]
        tops = [self.walk.feet["z"][idx].ravel(), s["z"][idx] + float(np.max(np.hypot(*self.box.T)))]
        for g in self.segs:
            rel.append(np.abs(g[..., 0] - xb[:, None, None]).ravel())
            tops.append(g[..., 2].ravel())
        self.half = max(0.08, 1.2 * float(np.nanmax(np.concatenate(rel))))
        self.top = 1000 * (float(np.nanmax(np.concatenate(tops))) + 0.012)
        self.x0 = float(s["x"][0])
        self.tracks = None if terrain is None else Tracks.of(terrain)
        self._ground_grid()
        lows = [self.near_h] + ([] if self.far_h is None else [self.far_h])
        self.bottom = 1000 * (float(np.min(np.concatenate(lows))) - 0.015)

    def _ground_grid(self) -> None:
        """The two tracks' heights every mm under every x the view shows."""
        xb = self.s["x"][self.index]
        lo, hi = float(np.min(xb)) - self.half - 0.02, float(np.max(xb)) + self.half + 0.02
        self.gx = np.arange(lo, hi + 1e-4, 1e-3)
        tracks = self.tracks
        self.near_h = np.zeros_like(self.gx) if tracks is None else tracks.right.height(self.gx)
        self.far_h = None if tracks is None or tracks.is_symmetric else tracks.left.height(self.gx)

    def _figure(self, walk: Any, width: int) -> None:
        """A 16:9 figure; the view widened (more ground ahead and behind) or heightened to fill its axes."""
        dpi, box = 100, (0.07, 0.12, 0.74, 0.91)  # left, bottom, right, top
        height = int(round(width * 9 / 16 / 2)) * 2
        ratio = (box[2] - box[0]) * width / ((box[3] - box[1]) * height)
        span_x, span_z = 2000 * self.half, self.top - self.bottom
        if span_x / span_z < ratio:
            self.half = ratio * span_z / 2000
        else:
            self.top = self.bottom + span_x / ratio
        self.fig, self.ax = plt.subplots(figsize=(width / dpi, height / dpi), dpi=dpi)
        self.fig.subplots_adjust(left=box[0], bottom=box[1], right=box[2], top=box[3])
        ax = self.ax
        ax.set_xlim(-1000 * self.half, 1000 * self.half)
        ax.set_ylim(self.bottom, self.top)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x relative to the body (mm)", fontsize=13)
        ax.set_ylabel("z (mm)", fontsize=13)
        ax.tick_params(labelsize=12)
        ax.set_title(f"{walk.walker} on {walk.terrain}" + ("" if self.segs else " (no walker given: legs not drawn)"),
                     fontsize=15)

    def _make_artists(self) -> None:
        from matplotlib.patches import Polygon

        ax = self.ax
        self._make_ground()
        self._make_legs()
        self.body = Polygon(np.zeros((1, 2)), closed=True, facecolor="#fdd9a0", edgecolor="#8c4a00", lw=1.8,
                            alpha=0.9, zorder=4)
        ax.add_patch(self.body)
        (self.free,) = ax.plot([], [], "o", mfc="white", mec="0.35", ms=6, zorder=6)
        (self.down,) = ax.plot([], [], "o", color="#b2182b", ms=8, zorder=7)
        L = 0.45 * (self.top - self.bottom)  # mm: the arrow of m g
        zeros = np.zeros(self.on.shape[1])
        self.arrows = ax.quiver(zeros, zeros, zeros, zeros, angles="xy", scale_units="xy", scale=self.mg / L,
                                color="#b2182b", width=0.004, minlength=0, zorder=8)
        heads = ("time", "from the start", "speed over the last 1 s")
        for x, head in zip((0.01, 0.16, 0.36), heads, strict=True):
            ax.text(x, 0.975, head, transform=ax.transAxes, va="top", fontsize=11, color="0.35")
        self._stamps = _Stamps(self.fig)
        self.readout_at = [self._stamps.pixel(ax.transAxes, (x, 0.93)) for x in (0.01, 0.16, 0.36)]
        self.readout: list[str] = []
        self.ground_labels: list[tuple[float, float, str]] = []
        self._legend(L)
        self.moving = [self.fill, self.far_surface, self.surface, self.marks, *(lc for lc, _ in self.sides.values()),
                       self.body, self.free, self.down, self.arrows]
        self.moving.sort(key=lambda a: a.get_zorder())  # drawn in this order, each frame
        for artist in self.moving:
            artist.set_animated(True)
        self.fig.canvas.draw()  # the static part, once
        self.background = self.fig.canvas.copy_from_bbox(self.fig.bbox)  # type: ignore[attr-defined]

    def _make_ground(self) -> None:
        from matplotlib.collections import LineCollection
        from matplotlib.patches import Polygon

        ax = self.ax
        self.fill = Polygon(np.zeros((1, 2)), closed=True, facecolor="0.85", edgecolor="none", zorder=1)
        ax.add_patch(self.fill)
        (self.surface,) = ax.plot([], [], color="0.3", lw=1.2, zorder=2)
        (self.far_surface,) = ax.plot([], [], color="0.5", lw=0.9, ls="--", zorder=1.5)
        self.marks = LineCollection([], colors="0.35", linewidths=1.0, zorder=2)
        ax.add_collection(self.marks)

    def _make_legs(self) -> None:
        """Two collections (far, near): one draw call per side; each leg owns a slice of one."""
        from matplotlib.collections import LineCollection

        self.sides: dict[bool, tuple[Any, list[int]]] = {}
        self.legs: list[tuple[Any, slice]] = []
        sizes = [g.shape[1] for g in self.segs]
        for strong, (lw, alpha, z) in ((False, (1.4, 0.3, 3)), (True, (2.6, 1.0, 5))):
            ks = [k for k in range(len(sizes)) if bool(self.near[k]) == strong]
            colours = [c for k in ks for c in [self.colours[k]] * sizes[k]]
            lc = LineCollection([], colors=colours or ["k"], linewidths=lw, alpha=alpha, zorder=z, capstyle="round")
            self.ax.add_collection(lc)
            self.sides[strong] = (lc, ks)
        for k, n in enumerate(sizes):
            lc, ks = self.sides[bool(self.near[k])]
            start = sum(sizes[j] for j in ks[:ks.index(k)])
            self.legs.append((lc, slice(start, start + n)))

    def _legend(self, L: float) -> None:
        from matplotlib.lines import Line2D

        handles, seen = [], set()
        if self.legs:
            for leg_colour, p in zip(self.colours, self.phases, strict=True):
                if leg_colour not in seen:
                    seen.add(leg_colour)
                    handles.append(Line2D([], [], color=leg_colour, lw=2.6, label=f"crank throw {p:.0f}°"))
            handles += [Line2D([], [], color="0.2", lw=2.6, label="near side (right legs)"),
                        Line2D([], [], color="0.2", lw=1.4, alpha=0.3, label="far side (left legs)")]
        handles += [Line2D([], [], marker="o", ls="", color="#b2182b", ms=8, label="supporting foot"),
                    Line2D([], [], marker="o", ls="", mfc="white", mec="0.35", ms=6, label="foot in the air"),
                    Line2D([], [], color="#b2182b", lw=2, label=f"ground force on a foot\n({L:.0f} mm = m g = {self.mg:.2f} N)"),
                    Line2D([], [], color="0.35", lw=1, label="ground marks: 10 mm;\nlabels: mm from the start")]
        self.ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=11, frameon=False)

    def frame(self, f: int) -> NDArray[np.uint8]:
        """The pixels (H, W, 3) of frame ``f`` (record ``index[f]``)."""
        self.update(f)
        canvas = self.fig.canvas
        canvas.restore_region(self.background)  # type: ignore[attr-defined]
        for artist in self.moving:
            self.ax.draw_artist(artist)
        return self._stamps.stamp(_image(canvas), [(x, y, text, 15, "la") for (x, y), text in zip(
            self.readout_at, self.readout, strict=True)] + [(x, y, text, 10, "ma") for x, y, text in self.ground_labels])

    def update(self, f: int) -> None:
        """Set every moving artist to frame ``f``."""
        s, i = self.s, int(self.index[f])
        xb = float(s["x"][i])
        self._ground(xb)
        for lc, ks in self.sides.values():
            g = np.concatenate([self.segs[k][f] for k in ks]) if ks else np.empty((0, 2, 3))
            lc.set_segments(list(1000 * np.stack([g[..., 0] - xb, g[..., 2]], axis=-1)))
        c, p = np.cos(s["pitch"][i]), np.sin(s["pitch"][i])
        u, w = self.box[:, 0], self.box[:, 1]
        self.body.set_xy(1000 * np.column_stack([c * u + p * w, s["z"][i] - p * u + c * w]))
        fx, fz = 1000 * (self.walk.feet["x"][i] - xb), 1000 * self.walk.feet["z"][i]
        on = self.on[i]
        self.free.set_data(fx[~on], fz[~on])
        self.down.set_data(fx[on], fz[on])
        self.arrows.set_offsets(np.column_stack([fx, fz]))
        F = np.nan_to_num(np.column_stack([self.walk.feet["force_x"][i], self.walk.feet["force_z"][i]])) * on[:, None]
        self.arrows.set_UVC(F[:, 0], F[:, 1])
        t = s["t"]
        j = int(np.searchsorted(t, t[i] - 1.0))
        v = (s["x"][i] - s["x"][j]) / (t[i] - t[j]) if t[i] > t[j] else float(s["vx"][i])
        self.readout = [f"{t[i]:.2f} s", f"{1000 * (xb - self.x0):.0f} mm", f"{1000 * v:.0f} mm/s"]

    def _ground(self, xb: float) -> None:
        a, b = np.searchsorted(self.gx, [xb - self.half - 0.002, xb + self.half + 0.002])
        gx, h = 1000 * (self.gx[a:b] - xb), 1000 * self.near_h[a:b]
        self.fill.set_xy(np.column_stack([np.r_[gx[0], gx, gx[-1]], np.r_[self.bottom, h, self.bottom]]))
        self.surface.set_data(gx, h)
        if self.far_h is not None:
            self.far_surface.set_data(gx, 1000 * self.far_h[a:b])
        # marks every 10 mm of the ground (longer every 50 mm), labelled every 100 mm from the start
        n0 = int(np.ceil(1000 * (xb - self.half - self.x0) / 10))
        n = np.arange(n0, int(np.floor(1000 * (xb + self.half - self.x0) / 10)) + 1)
        wx = self.x0 + 0.01 * n
        hx = 1000 * np.interp(wx, self.gx, self.near_h)
        depth = np.where(n % 10 == 0, 6.0, np.where(n % 5 == 0, 4.0, 2.0))
        X = 1000 * (wx - xb)
        self.marks.set_segments(list(np.stack([np.column_stack([X, hx]), np.column_stack([X, hx - depth])], axis=1)))
        major = n % 10 == 0
        major &= np.abs(X) < 1000 * self.half - 12  # no label cut by the frame's edge
        self.ground_labels = [(*self._stamps.pixel(self.ax.transData, (xm, hm - 7.0)), f"{d:.0f}")
                              for xm, hm, d in zip(X[major], hx[major], 10 * n[major], strict=True)]


def _drawable(s: dict[str, Array], frames: int) -> NDArray[np.intp]:
    """Up to ``frames`` records, evenly over those with a finite pose (a diverged walk's last are not)."""
    keys = ("t", "x", "z", "roll", "pitch", "yaw", "crank_angle")
    ok = np.flatnonzero(np.logical_and.reduce([np.isfinite(s[k]) for k in keys]))
    if ok.size == 0:
        raise ModelError("the walk has no record with a finite pose to draw")
    return ok[np.unique(np.linspace(0, ok.size - 1, min(frames, ok.size)).astype(int))]


def _chassis_box(chassis: Any) -> Array:
    """The body's box outline in its x-z plane (5, 2), m: ``chassis`` size and centre (a 0.1 m box at the crank axis without one)."""
    L, _, H = (0.1, 0.1, 0.02) if chassis is None else chassis.size
    ox, _, oz = (0.0, 0.0, 0.0) if chassis is None else chassis.center
    return np.array([[-L / 2, -H / 2], [L / 2, -H / 2], [L / 2, H / 2], [-L / 2, H / 2]]) + [ox, oz]


def walk_scene(walk: Any, terrain: Any = None, *, walker: Any = None, chassis: Any = None, frames: int = 60,
               support: float | None = None, width: int = 1280) -> WalkScene:
    """The side view :func:`animate_walk` writes, as a :class:`WalkScene` (figure and artists)."""
    return WalkScene(walk, terrain, walker=walker, chassis=chassis, frames=frames, support=support, width=width)


def animate_walk(walk: Any, terrain: Any, path: str | os.PathLike[str], *, chassis: Any = None, frames: int = 60,
                 fps: int = 12, walker: Any = None, support: float | None = None, width: int = 1280) -> None:
    """Side view of a walk, GIF or MP4 by the extension (:class:`WalkScene`: every leg's
    linkage when ``walker`` is given, the body, the moving ground, the supporting feet and
    their forces, time, distance and speed), ``frames`` frames ``width`` pixels wide.

    ``terrain`` is the profile walked (or a ``(left, right)`` pair; None: flat); ``chassis``
    the body's box (the walker's by default); ``support``: the walk's own supporting rule
    (None) or the fraction of ``m g`` above which a foot's normal force makes it supporting
    (:func:`supporting`)."""
    check_figure_path(path, animation=True)
    scene = walk_scene(walk, terrain, walker=walker, chassis=chassis, frames=frames, support=support, width=width)
    try:
        images = [scene.frame(f) for f in range(scene.index.size)]
    finally:
        plt.close(scene.fig)
    write_animation(images, path, fps=fps)


def _intervals(mask: NDArray[np.bool_], t: Array) -> list[tuple[float, float]]:
    """``(start, duration)`` of each run of True samples in ``mask`` (T,) over the times ``t`` (T,)."""
    if not mask.any():
        return []
    d = np.diff(np.r_[0, mask.astype(np.int8), 0])
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    return [(float(t[a]), float(t[b] - t[a]) + dt) for a, b in zip(starts, ends, strict=True)]


def moving_mean(t: Array, y: Array, window: float) -> Array:
    """The centred mean of ``y`` (T,) over ``window`` seconds of the times ``t`` (T,, evenly
    spaced), its non-finite samples left out (NaN where a window holds none)."""
    y = np.asarray(y, float)
    n = max(1, int(round(window / float(np.median(np.diff(t))))) if t.size > 1 else 1)
    ok = np.isfinite(y)
    kernel = np.ones(n)
    total = np.convolve(np.where(ok, y, 0.0), kernel, mode="same")
    count = np.convolve(ok.astype(float), kernel, mode="same")
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / count, np.nan)


def ground_under(x: Array, terrain: Any, length: float) -> Array:
    """The ground height (T,) under a body at ``x`` (T,): the terrain (both tracks) averaged
    over the body's ``length`` (m) centred on it; zero for flat ground (None)."""
    if terrain is None:
        return np.zeros_like(np.asarray(x, float))
    tracks = Tracks.of(terrain)
    u = length * ((np.arange(21) + 0.5) / 21 - 0.5)  # midpoints of 21 equal parts
    xs = np.asarray(x, float)[:, None] + u[None, :]
    return 0.5 * np.mean(tracks.left.height(xs) + tracks.right.height(xs), axis=1)


def _scale_after(ax: Any, values: list[Array], late: list[NDArray[np.bool_]], extra: Sequence[float] = ()) -> None:
    """y limits from the samples after the start-up (and the reference lines ``extra``)."""
    v = np.concatenate([y[m][np.isfinite(y[m])] for y, m in zip(values, late, strict=True)] + [np.asarray(extra, float)])
    if v.size:
        lo, hi = float(v.min()), float(v.max())
        pad = 0.08 * (hi - lo) if hi > lo else max(abs(hi), 1.0) * 0.1
        ax.set_ylim(lo - pad, hi + pad)


def walk_series(walks: list[Any], labels: list[str], *, title: str, terrains: Sequence[Any] | None = None,
                walker: Any = None, settle: float = 1.0, support: float | None = None, smooth: float = 0.2) -> Any:
    """The machine walking, one line style per walk (they survive greyscale): body height
    above the local ground (:func:`ground_under`) and pitch, the total normal force against
    ``m g``, the stability margin (a ``smooth`` s moving mean, with its zero line), crank
    speed, motor torque, electrical and mechanical power against time, and a footfall
    diagram per walk (a row per leg, a bar while the foot supports: :func:`supporting`).

    The first ``settle`` s (the start-up, left out of the walk's summary) are shaded and
    do not set the scales. ``terrains``: the profile each walk walked (None: flat);
    ``walker``: the machine (its body length for the local ground, its gravity for ``m g``)."""
    _check_walks(walks, labels, terrains)
    length = 0.1 if walker is None else float(walker.chassis.size[0])
    fig, outer, axes = _walk_axes()
    names = ["body height above the ground (mm)", "body pitch (deg, + nose down)", "total normal force (N)",
             f"stability margin (mm), {smooth:g} s mean", "crank speed (rpm)", "motor torque at the crank (N·mm)",
             "electrical power (W)", "mechanical power at the crank (W)"]
    series: list[list[Array]] = [[] for _ in names]
    late: list[NDArray[np.bool_]] = []
    for i, (r, lab) in enumerate(zip(walks, labels, strict=True)):
        t = r.series["t"]
        late.append(t >= min(settle, 0.5 * t[-1]))
        ys = _walk_panels(r, None if terrains is None else terrains[i], length, smooth)
        for k, (ax, y) in enumerate(zip(axes, ys, strict=True)):
            series[k].append(y)
            ax.plot(t, y, lw=1.1, label=lab, **_style(i))
    mg = weight(walks[0], walker)
    refs = [axes[2].axhline(mg, color="k", lw=1.2, ls=(0, (8, 3)), label=f"m g = {mg:.2f} N"),
            axes[3].axhline(0.0, color="k", lw=1.0, label="zero (tipping)")]
    lows = np.array([_smallest_margin(axes[3], r, late[i], i) for i, r in enumerate(walks)])
    extras: dict[int, list[float]] = {2: [mg], 3: [0.0, *lows[np.isfinite(lows)]]}
    t0 = walks[0].series["t"]
    start_up = (float(t0[0]), min(settle, 0.5 * float(t0[-1])))
    for k, (ax, name) in enumerate(zip(axes, names, strict=True)):
        _scale_after(ax, series[k], late, extras.get(k, ()))
        ax.set_ylabel(name, fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.axvspan(*start_up, color="0.5", alpha=0.15, lw=0)
    axes[0].patches[-1].set_label("start-up (not in the summary)")
    axes[2].legend(handles=refs[:1], fontsize=8, loc="lower right")
    axes[3].legend(handles=refs[1:] + [ln for ln in axes[3].lines if ln.get_marker() == "v"], fontsize=8, loc="best")
    _footfalls(fig, outer[1], walks, labels, walker, support)
    handles, labs = axes[0].get_legend_handles_labels()
    fig.legend(handles, labs, loc="upper center", ncol=min(6, len(labs)), fontsize=10, bbox_to_anchor=(0.5, 0.96))
    fig.suptitle(title, fontsize=12, y=0.98)
    return fig


def _smallest_margin(ax: Any, r: Any, late: NDArray[np.bool_], i: int) -> float:
    """Mark the smallest stability margin after the start-up (the raw one, not the mean); mm."""
    y = np.where(late, np.asarray(r.series["stability_margin"], float), np.nan)
    y = np.where(np.isfinite(y), y, np.nan)
    if not np.isfinite(y).any():
        return float("nan")
    k = int(np.nanargmin(y))
    ax.plot([r.series["t"][k]], [1000 * y[k]], "v", color=_style(i)["color"], ms=7, ls="none",
            label=f"smallest: {1000 * y[k]:.1f} mm at {r.series['t'][k]:.2f} s")
    return 1000 * float(y[k])


def _check_walks(walks: list[Any], labels: list[str], terrains: Sequence[Any] | None) -> None:
    if not walks or len(labels) != len(walks) or (terrains is not None and len(terrains) != len(walks)):
        raise ModelError(f"walk_series: at least one walk, and a label (and a terrain, if given) for each; got {len(walks)}"
                         f" walks, {len(labels)} labels, {'no' if terrains is None else len(terrains)} terrains")


def _walk_axes() -> tuple[Any, Any, list[Any]]:
    """walk.png's figure: eight time panels (4 x 2, one time axis) over a row for the footfall diagrams."""
    fig = plt.figure(figsize=(13, 14))
    outer = fig.add_gridspec(2, 1, height_ratios=[4, 1.4], hspace=0.14, top=0.92, bottom=0.06, left=0.07, right=0.98)
    gs = outer[0].subgridspec(4, 2, hspace=0.12, wspace=0.26)
    axes = [fig.add_subplot(gs[r, c]) for r in range(4) for c in range(2)]
    for ax in axes[1:]:
        ax.sharex(axes[0])
    for ax in axes[:-2]:
        ax.tick_params(labelbottom=False)
    for ax in axes[-2:]:
        ax.set_xlabel("time (s)")
    return fig, outer, axes


def _walk_panels(r: Any, terrain: Any, length: float, smooth: float) -> list[Array]:
    """A walk's eight series as :func:`walk_series` draws them (display units, NaN where not finite)."""
    s = r.series
    t = s["t"]
    h = s["z"] - ground_under(s["x"], terrain, length)
    ys = [1000 * h, np.degrees(s["pitch"]), np.nansum(r.feet["normal_force"], axis=1),
          1000 * moving_mean(t, s["stability_margin"], smooth), rad_s_to_rpm(s["crank_speed"]),
          1000 * s["motor_torque"], s["electrical_power"], s["mechanical_power"]]
    return [np.where(np.isfinite(y), y, np.nan) for y in ys]


def _footfalls(fig: Any, cell: Any, walks: list[Any], labels: list[str], walker: Any, support: float | None) -> None:
    """One footfall diagram per walk in ``cell``: a row per leg, a bar while its foot supports."""
    if not walks:
        return
    sub = cell.subgridspec(1, len(walks), wspace=0.1)
    for i, (r, lab) in enumerate(zip(walks, labels, strict=True)):
        ax = fig.add_subplot(sub[0, i])
        ax.set_label(f"footfall: {lab}")
        on = supporting(r, walker=walker, fraction=support)
        t = r.series["t"]
        K = on.shape[1]
        for k in range(K):
            ax.broken_barh(_intervals(on[:, k], t), (K - 1 - k + 0.1, 0.8), facecolors=_COLOURS[i % len(_COLOURS)],
                           edgecolor="none")
        ax.set_yticks(np.arange(K), labels=list(reversed(r.foot_names)), fontsize=8)
        ax.tick_params(labelleft=i == 0)
        ax.set_ylim(-0.2, K)
        ax.set_xlim(float(t[0]), float(t[-1]))
        ax.set_xlabel("time (s)")
        ax.set_title(f"{lab}: footfall", fontsize=9)
        ax.grid(True, axis="x", alpha=0.3)
    fig.text(0.5, 0.005, f"footfall: a row per leg, a bar while its foot supports ({_support_rule(support)})",
             ha="center", va="bottom", fontsize=9)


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
