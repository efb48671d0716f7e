"""``leglab compare`` end to end (two small machines from YAML files, short walks) and its
refusals of bad input (each a one-line error, exit 2, before any walk)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ..cli_helpers import run

ROOT = Path(__file__).resolve().parents[2]


def _machine(folder: Path, name: str, body_kg: float) -> str:
    """The README's my_beest geared for 150 rpm (a crank turn in 0.4 s), with its body's mass."""
    text = (ROOT / "examples" / "my_beest.yaml").read_text(encoding="utf-8")
    text = text.replace("name: my_beest", f"name: {name}").replace("gear_ratio: 100", "gear_ratio: 40")
    text = text.replace("body: {mass: 0.15,", f"body: {{mass: {body_kg},")
    assert f"name: {name}" in text and "gear_ratio: 40" in text and f"mass: {body_kg}," in text
    path = folder / f"{name}.yaml"
    path.write_text(text, encoding="utf-8")
    return str(path)


def test_compare_two_machines_on_flat_and_rough_ground(capsys, tmp_path, monkeypatch):
    # the walks one after the other here: six short walks cost less than starting a worker process
    # (the workers' results are the same: tests/studies/test_studies.py)
    monkeypatch.setattr("leglab.studies.compare.default_workers", lambda: 1)
    light, heavy = _machine(tmp_path, "light", 0.15), _machine(tmp_path, "heavy", 0.6)
    rep = tmp_path / "rep"
    code, text, err = run(capsys, "compare", light, heavy, "--terrain", "flat", "--terrain", "iso8608:C", "--seeds", "2",
                          "--seconds", "600ms", "--settle", "0.2", "--out", str(rep))
    assert code == 0, err
    assert "Traceback" not in err
    # the table: a row per machine x terrain, every figure; one walk on flat ground has no ±
    for word in ("light", "heavy", "flat", "iso8608-C", "speed", "cost of transport", "torque continuous (RMS)",
                 "torque peak (band-limited)", "stability margin min", "body heave RMS", "body pitch RMS", "±"):
        assert word in text, word
    assert "on flat, heavy's torque continuous (RMS) is higher than light's" in text  # exact on flat: separated
    assert text.count("on iso8608-C, ") == 7 and text.count("on flat, ") == 7  # a verdict per figure and terrain
    assert f"report: {rep}" in text
    names = {p.name for p in rep.iterdir()}
    assert {"summary.json", "compare.csv", "compare.png"} <= names
    s = json.loads((rep / "summary.json").read_text())
    assert [(r["machine"], r["terrain"]) for r in s["rows"]] == [("light", "flat"), ("light", "iso8608-C"),
                                                                 ("heavy", "flat"), ("heavy", "iso8608-C")]
    rough = s["rows"][1]["figures"]["torque_rms_Nm"]
    assert rough["n"] == 2 and rough["mean"] == pytest.approx(sum(rough["values"]) / 2) and rough["low"] < rough["high"]
    assert s["rows"][0]["figures"]["torque_rms_Nm"]["n"] == 1 and s["rows"][0]["seeds"] == []
    assert s["seeds"] == [1, 2] and len(s["pairs"]) == 14 and len(s["verdicts"]) == 14
    assert {p["verdict"] for p in s["pairs"]} <= {"separated", "not separated", "undefined"}
    assert set(s["walks"]) == {"light/flat", "light/iso8608-C", "heavy/flat", "heavy/iso8608-C"}
    csv = (rep / "compare.csv").read_text().splitlines()
    assert len(csv) == 5 and csv[0].startswith("machine,terrain,walks,mean_forward_speed_mps_mean")


def test_compare_with_the_sensitivity_check(capsys, tmp_path, monkeypatch):
    """--sensitivity: every verdict line says whether it holds across the ground's range, and
    summary.json carries each setting's pairs (flat ground: one exact walk per setting)."""
    monkeypatch.setattr("leglab.studies.compare.default_workers", lambda: 1)
    light, heavy = _machine(tmp_path, "light", 0.15), _machine(tmp_path, "heavy", 0.6)
    rep = tmp_path / "rep"
    code, text, err = run(capsys, "compare", light, heavy, "--terrain", "flat", "--seconds", "0.6", "--settle", "0.2",
                          "--sensitivity", "--sensitivity-seeds", "2", "--out", str(rep))
    assert code == 0, err
    verdicts = [ln for ln in text.splitlines() if ln.startswith("on flat, ")]
    assert len(verdicts) == 7 and all("across the ground's range" in ln for ln in verdicts)
    torque = next(ln for ln in verdicts if "torque continuous (RMS)" in ln)
    assert "holds across the ground's range (timeconst=0.0005, timeconst=0.0125, mu=0.3, mu=0.6" in torque
    s = json.loads((rep / "summary.json").read_text())
    assert set(s["sensitivity"]["settings"]) == {"default", "timeconst=0.0005", "timeconst=0.0125", "mu=0.3", "mu=0.6"}
    assert all(len(v) == 7 for v in s["sensitivity"]["pairs"].values())
    assert next(p for p in s["pairs"] if p["metric"] == "torque_rms_Nm")["holds_across_range"] is True


def test_sensitivity_seeds_without_the_check_is_a_warning(capsys, tmp_path, monkeypatch):
    monkeypatch.setattr("leglab.studies.compare.default_workers", lambda: 1)
    light, heavy = _machine(tmp_path, "light", 0.15), _machine(tmp_path, "heavy", 0.6)
    code, _, err = run(capsys, "compare", light, heavy, "--terrain", "flat", "--seconds", "0.6", "--settle", "0.2",
                       "--sensitivity-seeds", "2", "--out", str(tmp_path / "rep"))
    assert code == 0 and "warning: --sensitivity-seeds does nothing without --sensitivity" in err


@pytest.mark.parametrize(("args", "message"), [
    (["mini_beest", "no_such_walker"], "not a file and not a built-in model"),
    (["mini_beest"], "give at least two machines"),
    (["mini_beest", "mini_beest"], "is given twice"),
    (["mini_beest", "jansen"], "needs a walking machine"),
    (["mini_beest", "paper_walker", "--seeds", "1"], "needs at least 2 seeds"),
    (["mini_beest", "paper_walker", "--terrain", "iso8608:C", "--seeds", "1"], "iso8608:C is random"),
    (["mini_beest", "paper_walker", "--terrain", "bumpy"], "unknown terrain"),
    (["mini_beest", "paper_walker", "--seconds", "5kg"], "--seconds"),
    (["mini_beest", "paper_walker", "--seeds", "0"], "--seeds: expected 1 to 1000"),
    (["mini_beest", "paper_walker", "--seconds", "-1"], "--seconds: expected a positive time"),
    (["mini_beest", "paper_walker", "--seconds", "1", "--settle", "0.8"], "at most half a walk"),
    (["mini_beest", "paper_walker", "--figures", "bmp"], "--figures"),
    (["mini_beest", "paper_walker", "--sensitivity", "--sensitivity-seeds", "9"], "must not exceed seeds"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(capsys, "compare", *args)
    assert code == 2 and message in err and "Traceback" not in err, err
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())  # nothing written


def test_compare_refuses_a_users_folder_before_any_work(capsys, tmp_path):
    d = tmp_path / "d"
    d.mkdir()
    (d / "notes.txt").write_text("mine")
    code, _, err = run(capsys, "compare", "mini_beest", "paper_walker", "--out", str(d))
    assert code == 2 and "not written by leglab" in err
    assert [p.name for p in d.iterdir()] == ["notes.txt"]
