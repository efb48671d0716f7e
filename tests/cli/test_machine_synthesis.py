"""``leglab synth WALKER --objective ...``: the machine synthesis from the command line (the
study itself is tested in tests/studies/test_machine_synthesis.py): the walker file and its leg
saved, loaded and walked; bad input one line, before any walk."""

import json

import numpy as np
import pytest

import leglab
from leglab.studies.machine_synthesis import HELD_OUT_FROM, WALKED
from leglab.walker import Walker
from leglab.walker.simulate import simulate

from ..cli_helpers import run

SMALL = ["--seeds", "2", "--held-out", "2", "--budget", "1", "--seconds", "0.4", "--settle", "0.1", "--screen", "16",
         "--workers", "1"]


def test_synth_machine_saves_a_walker_that_loads_and_walks(capsys, tmp_path, monkeypatch):
    """The saved walker names the saved leg beside it, loads with the chosen dimensions on every
    leg, and walks (in MuJoCo, here; the synthesis's own walks are replaced by known figures, the
    study's tests walk them); the seeds reported are disjoint; a second run never replaces the files."""
    from leglab.studies import machine_synthesis as ms

    def fake(job):  # cost lowest at BC = 42 mm: the design chosen is not the stock
        bc = job.machine.legs[0].linkage.param("BC")
        return {"status": "ok", "cost_of_transport": 1.0 + 1e5 * (bc - 0.042) ** 2, "min_stability_margin_m": -0.01}

    monkeypatch.setattr(ms, "_walk_job", fake)
    best = tmp_path / "best.yaml"
    code, out, err = run(capsys, "synth", "mini_beest", "--vary", "BC=40.5mm:42.5mm", "--vary", "BE=38.5mm:40mm",
                         "--objective", "cost_of_transport", "--constraint", "stability_margin>=-1m", *SMALL[:5], "4",
                         *SMALL[6:], "--out", str(best), "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["training_seeds"] == [1, 2] and d["held_out_seeds"] == [HELD_OUT_FROM, HELD_OUT_FROM + 1]
    assert d["walks"]["total_walks"] == 2 + 2 * d["walks"]["designs"] + 4 and d["walks"]["designs"] == 4
    assert d["design_m"]["BC"] != d["stock_m"]["BC"] and not d["is_stock"]
    assert d["constraints"] == {"min_stability_margin_m": [">=", -1.0]} and d["met"] == {"min_stability_margin_m": True}
    w = leglab.load(best)
    assert isinstance(w, Walker) and w.name == "mini_beest_synth" and (tmp_path / "best_leg.yaml").is_file()
    leg = w.legs[0].linkage
    assert all(lg.linkage is leg for lg in w.legs)
    for name, v in d["design_m"].items():
        assert leg.param(name) == pytest.approx(v, rel=1e-12)
    stock = leglab.load("mini_beest")
    assert [lg.name for lg in w.legs] == [lg.name for lg in stock.legs] and w.chassis == stock.chassis
    assert simulate(w, terrain=leglab.terrain.parse("iso8608:C", seed=1), seconds=0.3, settle=0.1).summary["status"] in WALKED
    code, _, err = run(capsys, "synth", "mini_beest", "--vary", "BC=40.5mm:42.5mm", "--objective", "cost_of_transport",
                       *SMALL, "--out", str(best))
    assert code == 2 and "exists" in err


@pytest.mark.parametrize(("args", "msg"), [
    (["--vary", "XY=40mm:43mm", "--objective", "cost_of_transport"], "unknown parameter 'XY'"),
    (["--vary", "BC=42mm:42mm", "--objective", "cost_of_transport"], "lower < upper"),
    (["--vary", "BC=43mm:40mm", "--objective", "cost_of_transport"], "reversed"),
    (["--vary", "BC=40mm:43mm", "--objective", "joy"], "objective 'joy'"),
    (["--vary", "BC=40mm:43mm", "--objective", "cost_of_transport", "--constraint", "joy>=1"], "constraint 'joy'"),
    (["--vary", "BC=40mm:43mm", "--objective", "cost_of_transport", "--constraint", "stability_margin=1mm"],
     "NAME>=VALUE"),
    (["--vary", "BC=40mm:43mm", "--objective", "cost_of_transport", "--target", "stroke=60mm"], "neither --target"),
    (["--vary", "BC=40mm:43mm", "--objective", "cost_of_transport", "--seeds", "2000"], "from 1 to 1000"),
])
def test_synth_machine_bad_input_is_one_line(capsys, tmp_path, args, msg):
    code, _, err = run(capsys, "synth", "mini_beest", *args, "--out", str(tmp_path / "b.yaml"))
    assert code == 2 and msg in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not list(tmp_path.iterdir())


def test_synth_objective_needs_a_walker(capsys, tmp_path):
    code, _, err = run(capsys, "synth", "jansen", "--vary", "BC=40mm:43mm", "--objective", "cost_of_transport",
                       "--out", str(tmp_path / "b.yaml"))
    assert code == 2 and "needs a walking machine" in err


def test_walker_text_keeps_the_file_and_renames(tmp_path):
    """The walker file is the start's text with its name, description and leg references replaced."""
    from leglab.io import zoo_path
    from leglab.io.walker import dumps_walker_in_place

    text = zoo_path("mini_beest").read_text(encoding="utf-8")
    new = dumps_walker_in_place(text, name="m2", description="a \"quoted\" note", leg="m2_leg.yaml")
    assert new.splitlines()[0] == text.splitlines()[0] and new.count("\n") == text.count("\n")
    (tmp_path / "m2_leg.yaml").write_text(zoo_path("jansen").read_text(encoding="utf-8"), encoding="utf-8")
    (tmp_path / "m2.yaml").write_text(new, encoding="utf-8")
    w = leglab.load(tmp_path / "m2.yaml")
    assert w.name == "m2" and w.description == 'a "quoted" note'
    np.testing.assert_array_equal(w.legs[0].linkage.params, leglab.load("jansen").params)


def test_synth_machine_table_and_the_exit_code_of_a_constraint_not_met(capsys, tmp_path, monkeypatch):
    """A constraint no design meets (walks replaced by known figures: 0.1 m/s, asked for >= 1):
    the table says so, the design chosen is saved all the same, and the exit code is 1."""
    from leglab.cli.synthesis import NOT_MET
    from leglab.studies import machine_synthesis as ms

    monkeypatch.setattr(ms, "_walk_job", lambda job: {"status": "ok", "cost_of_transport": 1.0 + 0.01 * job.seed,
                                                      "mean_forward_speed_mps": 0.1})
    best = tmp_path / "best.yaml"
    code, out, err = run(capsys, "synth", "mini_beest", "--vary", "BC=40.5mm:42.5mm", "--objective", "cost_of_transport",
                         "--constraint", "mean_forward_speed>=1", *SMALL, "--out", str(best))
    assert code == NOT_MET and "not met: mean_forward_speed_mps" in err
    assert ">= 1000 mm/s: not met" in out and "cost of transport" in out and "wrote" in out
    assert isinstance(leglab.load(best), Walker)
