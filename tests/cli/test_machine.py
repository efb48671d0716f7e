"""The walking machine through the command line: the main job, walk, show, export, and the
report folder's safety (a folder leglab did not write is never replaced)."""

import json
import os
import stat

import mujoco
import numpy as np
import pytest

from ..cli_helpers import run


def test_analyze_refuses_a_users_folder_before_any_work(capsys, tmp_path):
    """The data-loss case: `analyze --out d` on a folder holding the user's notes."""
    d = tmp_path / "d"
    d.mkdir()
    (d / "notes.txt").write_text("my notes")
    code, _, err = run(capsys, "analyze", "--out", str(d))
    assert code == 2 and "not written by leglab" in err and "Traceback" not in err
    assert (d / "notes.txt").read_text() == "my notes" and [p.name for p in d.iterdir()] == ["notes.txt"]
    assert [p.name for p in tmp_path.iterdir()] == ["d"]  # no temporary left behind


def test_analyze_refuses_the_current_folder_and_a_missing_parent(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "keep.txt").write_text("x")
    for out, msg in ((".", "not written by leglab"), (str(tmp_path / "no" / "rep"), "no such directory")):
        code, _, err = run(capsys, "analyze", "--out", out)
        assert code == 2 and msg in err and "Traceback" not in err
    assert (tmp_path / "keep.txt").read_text() == "x"


def test_the_main_job_writes_both_parts_and_replaces_its_own_report(capsys, tmp_path, monkeypatch, mini_job):
    """The command parses, calls the study and writes its report: the study is the session's
    (the same arguments, checked here; its physics is tests/studies/test_main_job.py's and the
    whole command's, in a fresh install, tests/test_default_install.py's)."""
    import leglab.studies

    asked = []

    def study(w, **kw):
        asked.append(kw)
        return mini_job

    monkeypatch.setattr(leglab.studies, "main_job", study)
    rep = tmp_path / "rep"
    for _ in range(2):  # the second run replaces the report leglab wrote
        code, text, err = run(capsys, "analyze", "mini_beest", "--seconds", "2.4", "--settle", "0.2", "--seeds", "2", "--out", str(rep))
        assert code == 0, err
    assert all(a["seconds"] == 2.4 and a["settle"] == 0.2 and a["seeds"] == 2 and a["rough"] == "iso8608:C" for a in asked)
    assert len(asked) == 2
    assert "report:" in text
    names = {p.name for p in rep.iterdir()}
    assert {"rig_fig2_flat_replay.png", "rig_fig3_iso8608-C_replay.png", "rig_fig4_iso8608-C_replay.png", "walk.png",
            "walk_flat.csv", "walk_iso8608-C-seed1.csv", "walk_iso8608-C-seed2.csv", "walk_flat.gif",
            "walk_iso8608-C-seed1.gif", "summary.json"} <= names
    assert "walk_iso8608-C-seed2.gif" not in names  # GIFs of the flat walk and the first rough one only
    s = json.loads((rep / "summary.json").read_text())
    assert set(s) == {"rig", "machine", "flat_against_rough"}
    assert set(s["machine"]) == {"flat", "iso8608-C-seed1", "iso8608-C-seed2"}
    assert all(m["status"] in ("ok", "tipping") for m in s["machine"].values())
    far = s["flat_against_rough"]
    row = far["figures"]["torque_peak_Nm"]
    rough = [s["machine"][k]["torque_peak_Nm"] for k in ("iso8608-C-seed1", "iso8608-C-seed2")]
    assert row["flat"] == s["machine"]["flat"]["torque_peak_Nm"] and row["rough_mean"] == pytest.approx(sum(rough) / 2)
    assert row["n_seeds"] == 2 and isinstance(row["holds"], bool) and "holds_across_range" not in row
    # the printed table and conclusions are the stats', with their verdict
    assert "rough ± 95 %" in text and "holds" in text and "rough ground" in text and "torque peak" in text
    # like with like: both rig runs replay the force the foot felt walking; each loads the crank
    # well beyond the leg in the air, and says the replayed force's net work per turn
    assert "rig_unloaded_ideal.csv" in names and "rig_fig3_unloaded_ideal.png" not in names
    for k in ("flat_replay", "iso8608-C_replay"):
        assert s["rig"][k]["torque_peak_Nm"] > 2 * s["rig"]["unloaded_ideal"]["torque_peak_Nm"]
        assert np.isfinite(s["rig"][k]["load_work_per_cycle_J"])
    mode = stat.S_IMODE(os.stat(rep / "summary.json").st_mode)
    umask = os.umask(0)
    os.umask(umask)
    assert mode == 0o666 & ~umask  # the user's normal permissions
    assert not [p for p in tmp_path.iterdir() if p.name != "rep"]


def test_walk_json_show_and_export(capsys, tmp_path):
    code, out, err = run(capsys, "walk", "mini_beest", "--seconds", "0.6", "--json")
    assert code == 0, err
    s = json.loads(out)
    assert s["status"] in ("ok", "tipping") and s["mean_forward_speed_mps"] > 0 and s["loop_error_max_rel"] < 1e-4
    code, out, _ = run(capsys, "show", "strandbeest", "--json")
    info = json.loads(out)
    assert code == 0 and info["mobility"] == 1 and len(info["legs"]) == 12 and info["walks_towards"] == "+x"
    xml = tmp_path / "beest.xml"
    code, _, _ = run(capsys, "export", "mini_beest", "-o", str(xml))
    m = mujoco.MjModel.from_xml_path(str(xml))
    assert code == 0 and m.neq > 0 and m.nu == 1
    code, _, err = run(capsys, "export", "mini_beest", "-o", str(tmp_path / "beest.txt"))
    assert code == 2 and ".xml" in err and not (tmp_path / "beest.txt").exists()


@pytest.mark.parametrize("args, msg", [
    (("walk", "jansen"), "needs a walking machine"),
    (("walk", "mini_beest", "--terrain", "lava"), "unknown terrain"),
    (("walk", "mini_beest", "--seeds", "0"), "--seeds"),
    (("walk", "mini_beest", "--dt", "0.5"), "dt: expected a time step"),
    (("walk", "mini_beest", "--ground", "ice"), "unknown ground"),
    (("walk", "mini_beest", "--rpm", "30", "--motor", "dc"), "--rpm"),
    (("analyze", "jansen"), "needs a walking machine"),
    (("analyze", "mini_beest", "--seeds", "0"), "--seeds: expected 1 to 1000"),
    (("analyze", "mini_beest", "--sensitivity-seeds", "0"), "--sensitivity-seeds"),
])
def test_walk_bad_input_is_one_line(capsys, args, msg):
    code, _, err = run(capsys, *args)
    assert code == 2 and msg in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_synth_refuses_an_output_that_is_not_yaml(capsys, tmp_path):
    """The synthesised design used to be written to design.png and then overwritten by the figure."""
    code, _, err = run(capsys, "synth", "jansen", "--vary", "BC=40mm:43mm", "--target", "stroke=58mm", "--budget", "60",
                       "-o", str(tmp_path / "design.png"))
    assert code == 2 and ".yaml" in err and not list(tmp_path.iterdir())


def test_derive_to_a_directory_is_a_clear_error(capsys, tmp_path):
    code, _, err = run(capsys, "derive", "planar_3r_leg", "--latex", "-o", str(tmp_path))
    assert code == 2 and "is a directory" in err and "Traceback" not in err


def test_walk_right_track_and_custom_ground(capsys):
    code, out, err = run(capsys, "walk", "mini_beest", "--terrain", "flat", "--right", "iso8608:C", "--ground", "0.6:0.01",
                         "--seconds", "0.6", "--json")
    assert code == 0, err
    s = json.loads(out)
    assert s["status"] in ("ok", "tipping")
    code, _, err = run(capsys, "walk", "mini_beest", "--ground", "0.6:-1", "--seconds", "0.6")
    assert code == 2 and "timeconst" in err


def test_walk_out_writes_its_folder_for_one_walk_and_for_seeds(capsys, tmp_path):
    one, many = tmp_path / "one", tmp_path / "many"
    code, _, err = run(capsys, "walk", "mini_beest", "--terrain", "flat", "--right", "iso8608:C", "--seconds", "0.6",
                       "--out", str(one))
    assert code == 0, err
    names = {p.name for p in one.iterdir()}
    assert {"walk.csv", "walk.png", "walk.gif", "summary.json"} <= names and not any("walk_walk" in n for n in names)
    code, text, err = run(capsys, "walk", "mini_beest", "--terrain", "iso8608:C", "--seeds", "2", "--seconds", "0.6",
                          "--out", str(many))
    assert code == 0, err
    assert "torque peak: " in text and "± " in text and "(mean ± 95 % interval over 2 seeds" in text
    s = json.loads((many / "summary.json").read_text())
    assert set(s) == {"seed1", "seed2"} and (many / "seeds.png").exists() and (many / "walk_seed2.csv").exists()


def test_walks_that_did_not_end_ok_are_one_warning_line_per_status(capsys):
    """Nine tipping walks are one line (how many, which, the first's detail), not nine; a single
    one keeps its own line; ok walks say nothing."""
    from leglab.cli.machine import _warn_walks

    walks = {"flat": {"status": "tipping", "status_detail": "margin -49 mm at 1.9 s"}}
    walks |= {f"iso8608-C-seed{k}": {"status": "tipping", "status_detail": f"margin -6{k} mm"} for k in range(1, 9)}
    walks |= {"extra": {"status": "ok", "status_detail": ""}, "last": {"status": "stalled", "status_detail": "at 2 s"}}
    _warn_walks(walks, "details in summary.json")
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines == ["warning: 9 of 11 walks tipping (flat, iso8608-C-seed1, iso8608-C-seed2, ... iso8608-C-seed8); "
                     "flat: margin -49 mm at 1.9 s; details in summary.json", "warning: last: stalled: at 2 s"]
