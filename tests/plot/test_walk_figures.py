"""The walk's GIF, walk.png and the rig's Figure 4 show what they must: every leg's linkage
(its bars, where MuJoCo had the feet), slide-sized frames, footfall rows per leg, the m g
line, line styles that survive greyscale, and the force input beside the torque."""

import numpy as np
import pytest
from PIL import Image

import leglab
from leglab.drive import PrescribedLoad
from leglab.errors import ModelError
from leglab.plot import figures as F
from leglab.terrain import iso8608, sinusoid
from leglab.walker.simulate import simulate

JANSEN_BARS = 11
"""Theo Jansen's leg: eleven link lengths (b to k and m of the holy numbers; a and l place the
frame's pivots), two of the links triangles: five bars and two triangles' three sides each."""


@pytest.fixture(scope="module")
def walk(mini):
    return simulate(mini, seconds=0.4)


@pytest.fixture(scope="module")
def rough_walk(mini):
    return simulate(mini, seconds=0.4, terrain=iso8608("C", length=2.0, seed=2))


def test_the_gif_has_the_frames_asked_for_at_slide_width(tmp_path, mini, walk):
    out = tmp_path / "w.gif"
    F.animate_walk(walk, None, out, walker=mini, frames=7)
    with Image.open(out) as im:
        assert im.n_frames == 7
        assert im.size[0] >= 1280 and im.size[1] >= 600


def test_every_leg_is_drawn_bar_by_bar_where_the_walk_had_its_foot(mini, walk):
    """Each leg's slice of its side's collection holds its 11 bars; the bars keep their
    lengths from frame to frame (rigid links), and the foot end of a leg lies where MuJoCo's
    independent simulation had that foot (to its soft loop closure, under 1 mm)."""
    scene = F.walk_scene(walk, None, walker=mini, frames=5)
    try:
        assert len(scene.legs) == len(mini.legs)
        lengths = []
        for f, i in enumerate(scene.index):
            scene.update(f)
            xb = walk.series["x"][i]
            per_frame = []
            for k, (lc, sl) in enumerate(scene.legs):
                bars = np.asarray(lc.get_segments()[sl])  # (11, 2, 2) mm, x relative to the body
                assert bars.shape == (JANSEN_BARS, 2, 2)
                per_frame.append(np.hypot(*(bars[:, 1] - bars[:, 0]).T))
                foot = 1000 * np.array([walk.feet["x"][i, k] - xb, walk.feet["z"][i, k]])
                assert np.min(np.hypot(*(bars.reshape(-1, 2) - foot).T)) < 1.0
            lengths.append(np.concatenate(per_frame))
        np.testing.assert_allclose(lengths, np.broadcast_to(lengths[0], np.shape(lengths)), rtol=1e-9)
        near = [lc for lc, _ in scene.legs if lc.get_alpha() == 1.0]
        assert len(near) == sum(leg.y <= 0 for leg in mini.legs)  # the right legs face the camera
    finally:
        F.plt.close(scene.fig)


def test_the_view_starts_at_the_walk_s_start(mini, rough_walk):
    """The distance shown is from where this walk began, whatever x the terrain starts it at."""
    scene = F.walk_scene(rough_walk, iso8608("C", length=2.0, seed=2), walker=mini, frames=3)
    try:
        scene.update(0)
        assert scene.readout[1] == "0 mm"
    finally:
        F.plt.close(scene.fig)


def test_supporting_feet_are_the_walk_s_own_or_a_threshold(mini, walk):
    """By default the recorder's supporting rule (the feet's contact column); with a fraction,
    the plain rule on the normal force against m g = mass x the walker's gravity."""
    np.testing.assert_array_equal(F.supporting(walk), walk.feet["contact"] > 0)
    fn = walk.feet["normal_force"]
    mg = walk.summary["mass_kg"] * mini.gravity
    on = F.supporting(walk, walker=mini, fraction=0.05)
    np.testing.assert_array_equal(on, np.nan_to_num(fn) > 0.05 * mg)
    assert F.supporting(walk, walker=mini, fraction=0.0).sum() >= on.sum() >= F.supporting(walk, walker=mini,
                                                                                           fraction=0.5).sum()
    with pytest.raises(ModelError, match="between 0 and 1"):
        F.supporting(walk, fraction=1.5)


def test_walk_png_has_footfall_rows_per_leg_an_mg_line_and_greyscale_styles(mini, walk, rough_walk):
    rough = iso8608("C", length=2.0, seed=2)
    fig = F.walk_series([walk, rough_walk], ["flat", "rough"], title="t", terrains=[None, rough], walker=mini)
    try:
        axes = {ax.get_label(): ax for ax in fig.axes}
        for lab in ("flat", "rough"):  # a row per leg, each with its bars of support
            foot = axes[f"footfall: {lab}"]
            assert len(foot.get_yticks()) == len(mini.legs)
            rows = {round(c.get_paths()[0].vertices[:, 1].min()) for c in foot.collections if len(c.get_paths())}
            assert rows <= set(range(len(mini.legs))) and len(rows) >= len(mini.legs) // 2
        names = [t.get_text() for t in axes["footfall: flat"].get_yticklabels()]
        assert names == [leg.name for leg in reversed(mini.legs)]  # named on the first, shared by the others
        normal = next(ax for ax in fig.axes if ax.get_ylabel() == "total normal force (N)")
        mg = walk.summary["mass_kg"] * mini.gravity
        mg_lines = [ln for ln in normal.lines if ln.get_label().startswith("m g")]
        assert len(mg_lines) == 1 and np.allclose(mg_lines[0].get_ydata(), mg)
        margin = next(ax for ax in fig.axes if ax.get_ylabel().startswith("stability margin"))
        assert any(ln.get_label().startswith("zero") and np.allclose(ln.get_ydata(), 0.0) for ln in margin.lines)
        smallest = [ln.get_ydata()[0] for ln in margin.lines if ln.get_marker() == "v"]  # the raw margin's, marked
        for y, r in zip(smallest, (walk, rough_walk), strict=True):
            m = r.series["stability_margin"][r.series["t"] >= 0.5 * r.series["t"][-1]]  # after the start-up
            assert y == pytest.approx(1000 * np.min(m[np.isfinite(m)]))
        for ax in fig.axes[:8]:
            styles = {ln.get_label(): ln.get_linestyle() for ln in ax.lines if ln.get_label() in ("flat", "rough")}
            assert len(styles) == 2 and styles["flat"] != styles["rough"]
    finally:
        F.plt.close(fig)
    with pytest.raises(ModelError, match="a label"):
        F.walk_series([walk], ["a", "b"], title="t")


def test_the_ground_under_the_body_averages_the_terrain_over_its_length():
    """Over one wavelength a sinusoid averages to zero; over a tiny length it is its own height."""
    wave = sinusoid(0.004, 0.1)
    x = np.linspace(0.0, 0.3, 17)
    np.testing.assert_allclose(F.ground_under(x, wave, 0.1), 0.0, atol=1e-12)
    np.testing.assert_allclose(F.ground_under(x, wave, 1e-6), wave.height(x), atol=1e-9)
    np.testing.assert_array_equal(F.ground_under(x, None, 0.1), 0.0)


def test_the_moving_mean_leaves_out_missing_samples():
    t = np.arange(0.0, 1.0, 0.01)
    y = 2.0 * t
    y[40] = -np.inf
    m = F.moving_mean(t, y, 0.05)  # 5 samples
    np.testing.assert_allclose(m[10:30], y[10:30], rtol=1e-12)  # a ramp is its own centred mean
    np.testing.assert_allclose(m[40], np.mean(y[[38, 39, 41, 42]]))


def test_fig4_compares_the_torque_and_draws_the_force_input(jansen):
    flat = leglab.rig.analyze(jansen, load=PrescribedLoad(mean=0.0), cycles=1, steps_per_cycle=180)
    rough = leglab.rig.analyze(jansen, terrain=iso8608("C", length=2.0, seed=1), cycles=1, steps_per_cycle=180)
    fig = F.response([flat, rough], ["flat", "rough"], styles=["-", "--"], title="Figure 4")
    try:
        axes = {ax.get_label(): ax for ax in fig.axes}
        for q in ("x", "y"):
            lines = axes[f"force input {q}"].lines
            assert len(lines) == 2
            for ln, r in zip(lines, (flat, rough), strict=True):
                np.testing.assert_array_equal(ln.get_ydata(), r.series[f"ground_force_{q}"])
        bars = next(ax for ax in fig.axes if ax.get_title().startswith("peak and RMS"))
        heights = sorted(round(p.get_height(), 9) for p in bars.patches)
        expected = sorted(round(1000 * r.summary[k], 9) for r in (flat, rough) for k in ("torque_peak_Nm", "torque_rms_Nm"))
        np.testing.assert_allclose(heights, expected, rtol=1e-6)
        fig.canvas.draw()  # the legend hides no bar's value label
        box = bars.get_legend().get_window_extent()
        assert len(bars.texts) == 4 and not any(box.overlaps(t.get_window_extent()) for t in bars.texts)
    finally:
        F.plt.close(fig)


def test_a_walk_that_ends_in_nan_is_drawn_up_to_there_and_one_with_no_pose_is_refused(tmp_path, mini, walk):
    from dataclasses import replace

    series = {k: v.copy() for k, v in walk.series.items()}
    series["x"][-10:] = np.nan
    F.animate_walk(replace(walk, series=series), None, tmp_path / "w.gif", walker=mini, frames=200)
    with Image.open(tmp_path / "w.gif") as im:
        assert im.n_frames == walk.series["t"].size - 10
    series["pitch"][:] = np.nan
    with pytest.raises(ModelError, match="no record with a finite pose"):
        F.animate_walk(replace(walk, series=series), None, tmp_path / "x.gif", walker=mini)
    assert not (tmp_path / "x.gif").exists()
