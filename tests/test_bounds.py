"""Bounds before work and file-system refusals as one line (issue 22, items 8, 12, 16, 17)."""

from __future__ import annotations

from pathlib import Path

import pytest

from leglab.io import MODELS_DIR

from .cli_helpers import run


def _one_line(code: int, err: str) -> str:
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


@pytest.mark.parametrize(("args", "words"), [
    (["--seconds", "0.001", "--dt", "0.005"], "a walk needs at least 10"),        # item 17: zero steps reported ok
    (["--seconds", "3600", "--dt", "1e-6"], "steps"),                              # item 8: hours of work accepted
])
def test_a_walk_too_short_or_too_long_is_refused(capsys, args, words):
    code, _, err = run(capsys, "walk", "mini_beest", *args)
    assert words in _one_line(code, err)


def test_a_file_name_too_long_is_one_line(capsys, tmp_path, monkeypatch):
    """Item 12: 'File name too long' was an OSError traceback."""
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, "export", "jansen", "-o", "a" * 300 + ".dxf")
    assert "at most 200" in _one_line(code, err)
    assert list(tmp_path.iterdir()) == []


def test_an_mjcf_mujoco_refuses_is_not_written(capsys, tmp_path, monkeypatch):
    """Item 16: a zero-size foot geom gave a file MuJoCo refuses, with exit 0."""
    monkeypatch.chdir(tmp_path)
    text = (Path(MODELS_DIR) / "mini_beest.yaml").read_text(encoding="utf-8").replace("foot_radius: 3\n", "foot_radius: 1.0e-300\n")
    assert "1.0e-300" in text
    (tmp_path / "tiny.yaml").write_text(text, encoding="utf-8")
    code, _, err = run(capsys, "export", "tiny.yaml", "-o", "t.xml")
    assert "MuJoCo cannot read" in _one_line(code, err)
    assert not (tmp_path / "t.xml").exists()


def test_a_name_with_a_control_character_is_refused(capsys, tmp_path, monkeypatch):
    """Item 10: a leg name with a control character broke the MJCF writer (lxml's XMLSyntaxError)."""
    monkeypatch.chdir(tmp_path)
    text = (Path(MODELS_DIR) / "mini_beest.yaml").read_text(encoding="utf-8").replace("{name: L1,", '{name: "L1\\x01",', 1)
    (tmp_path / "ctl.yaml").write_text(text, encoding="utf-8")
    code, _, err = run(capsys, "export", "ctl.yaml", "-o", "x.xml")
    assert "control character" in _one_line(code, err) and "legs[0]" in err
    assert not (tmp_path / "x.xml").exists()


@pytest.mark.parametrize(("args", "words"), [
    (["--samples", "50000000"], "h on this machine (more than 1 h)"),   # item 8: hours of work accepted
    (["--samples", "64", "--steps", "10000000"], "steps a whole number from 16 to 36,000"),   # item 11: MemoryError
])
def test_a_sweep_too_big_is_refused_with_its_estimate(capsys, tmp_path, monkeypatch, args, words):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, "sweep", "jansen", "--vary", "BC=38mm:45mm", *args, "-o", "s.csv")
    assert words in _one_line(code, err)


def test_a_sweep_in_small_batches_gives_the_same_table():
    """A long crank-angle resolution shrinks the batches (memory), never the results."""
    import leglab
    from leglab import sweep

    j = leglab.load("jansen")
    kw = dict(vary={"BC": (0.040, 0.043)}, samples=12, seed=3, metrics=["stroke", "duty_factor"], steps=720)
    a, b = sweep.run(j, chunk_size=5, **kw), sweep.run(j, chunk_size=20_000, **kw)
    assert a.equals(b)
