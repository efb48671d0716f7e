"""Every command line of the README runs as written, from a clone, on the inputs in examples/.

The commands are read from README.md itself (every line of a ``sh`` block that starts with
``.venv/bin/leglab`` or ``leglab``, a trailing ``\\`` joining the next line), so a command added
to the README is tested without a change here. Each runs in a fresh folder holding a link to
the clone's ``examples/`` (where the README's commands find their inputs), in this process
through :func:`leglab.cli.main` (the console script's entry point), and must exit 0. A long
command runs in a short form: :data:`SHORT` lists, for a part of a README command, what the
test runs instead (fewer seconds, seeds, samples or evaluations, the same options otherwise).
``leglab view MODEL`` serves until stopped: it runs as a process that must print its URL.

The slow ones (:data:`SLOW`: the main job, Dask, the hip-dragging study, symbolic derivation,
the comparison of machines, whose short forms still take 10 to 50 s of CPU each) are marked: by default their command
lines are parsed by the command they name (every option must exist and take its value) and
not run; ``LEGLAB_README_SLOW=1`` runs them too (about 2 min more on a 2-core machine).
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from leglab.cli import main

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def readme_commands(text: str) -> list[str]:
    """The leglab command lines of the ``sh`` blocks of ``text``, continuation lines joined."""
    cmds, fence, buf = [], None, ""
    for line in text.splitlines():
        m = re.match(r"\s*```(\w*)", line)
        if m:
            fence = None if fence is not None else m.group(1)
            continue
        if fence not in ("sh", "bash", "console", "shell"):
            continue
        if buf:
            buf += " " + line.strip()
        elif re.match(r"\s*(\$ )?(\.venv/bin/)?leglab ", line):
            buf = line.strip()
        else:
            continue
        if buf.endswith("\\"):
            buf = buf[:-1].rstrip()
            continue
        cmds.append(buf)
        buf = ""
    return cmds


# the long examples' short forms: (a part of a README command, what the test runs instead)
SHORT: list[tuple[str, str]] = [
    ("leglab analyze  ", "leglab analyze mini_beest --seconds 2.4 --settle 0.2 --seeds 2"),  # the smaller machine
    ("--rough sinusoid:3:80 --seconds 4", "--rough sinusoid:3:80 --seconds 2.4 --settle 0.2 --seeds 2"),
    ("--seconds 10 --out walk", "--seconds 0.5 --out walk"),
    ("--seeds 8 --seconds 4 --dask", "--seeds 2 --seconds 0.5 --dask"),
    ("--ground grass --json", "--ground grass --seconds 0.5 --json"),
    ("my_beest.yaml --seconds 2", "my_beest.yaml --seconds 0.5"),
    ("compare strandbeest mini_beest --terrain flat --terrain iso8608:C --seeds 4 --seconds 4",
     "compare mini_beest examples/my_beest.yaml --terrain flat --terrain iso8608:C --seeds 2 --seconds 1.2 --settle 0.2"),
    ("compare strandbeest klann_walker trotbot_walker strider_walker --sensitivity --yes",
     "compare mini_beest examples/my_beest.yaml --terrain flat --seeds 2 --seconds 1.2 --settle 0.2 --sensitivity "
     "--sensitivity-seeds 2"),
    ("--cycles 10", "--cycles 1"),
    ("animate jansen -o leg.mp4", "animate jansen -o leg.mp4 --frames 8"),
    ("-o puma.gif", "-o puma.gif --frames 4"),
    ("--latex --simplify", "--latex"),
    ("--budget 5000 -o best.yaml", "--budget 600 -o best.yaml"),
    ("--budget 20000 -o path.yaml", "--budget 1500 -o path.yaml"),
    ("--method nsga2 -o front.yaml", "--method nsga2 --budget 300 -o front.yaml"),
    ("synth strandbeest --vary BC=40mm:43mm", "synth mini_beest --vary BC=40mm:43mm"),  # the smaller machine
    ("--seeds 8 --budget 32 --seconds 4 -o beest.yaml",
     "--seeds 2 --held-out 2 --budget 1 --seconds 0.4 --settle 0.1 --screen 16 --workers 1 -o beest.yaml"),
    ("--samples 1000000", "--samples 2000"),
    ("--samples 4096", "--samples 256"),
    ("--samples 2000 --metrics", "--samples 40 --metrics"),
    ("--samples 100000 --dask", "--samples 2000 --dask"),
]
COMMANDS = readme_commands(README)
SLOW = ("leglab analyze ", "--dask", "leglab drag-leg ", "leglab derive ", "leglab compare ")  # a part of a slow command
RUN_SLOW = os.environ.get("LEGLAB_README_SLOW") == "1"


def short_form(cmd: str) -> list[str]:
    """The arguments the test gives leglab for the README command ``cmd`` (comment dropped)."""
    line = shlex.split(cmd, comments=True)
    text = " ".join(line) + "  "  # two spaces: a part may match a command's end
    for part, instead in SHORT:
        if part in text:
            text = text.replace(part.rstrip(), instead)
    args = shlex.split(text)
    assert args[0].endswith("leglab"), cmd
    return args[1:]


def test_the_readme_has_its_commands():
    """The parser finds the README's command lines (the block of the section "Command line"
    and the walker's), each SHORT part matches one, and none names an input that is not shipped."""
    assert len(COMMANDS) >= 35
    assert any(c.startswith(".venv/bin/leglab synth fourbar --through examples/points.csv") for c in COMMANDS)
    joined = "\n".join(" ".join(shlex.split(c, comments=True)) + "  " for c in COMMANDS)
    for part, _ in SHORT:
        assert part in joined, f"SHORT names {part!r}, which no README command has"
    for c in COMMANDS:
        for word in shlex.split(c, comments=True)[1:]:
            for name in re.findall(r"examples/[\w.\-]+", word):
                assert (ROOT / name).is_file(), f"{c}: {name} is not shipped"


def test_readme_yaml_blocks_are_the_shipped_files():
    """Each YAML block of "Mechanism files" is the file in examples/ the README names, byte for
    byte, and loads."""
    import leglab

    blocks = re.findall(r"```yaml\n(.*?)```", README, re.S)
    assert len(blocks) == 3
    for block in blocks:
        name = re.search(r"^name: (\w+)", block, re.M).group(1)
        path = ROOT / "examples" / f"{name}.yaml"
        assert path.read_text(encoding="utf-8") == block, name
        assert leglab.load(path).name == name


@pytest.fixture
def clone(tmp_path, monkeypatch):
    """A folder where the README's commands run: the clone's examples/ beside what they write."""
    (tmp_path / "examples").symlink_to(ROOT / "examples", target_is_directory=True)
    monkeypatch.chdir(tmp_path)
    return tmp_path


SERVED = [c for c in COMMANDS if re.match(r"\S*leglab view \S+\s*(#|$)", c)]
LONG = [c for c in COMMANDS if c not in SERVED and any(part in c + " " for part in SLOW)]
RUN = [c for c in COMMANDS if c not in SERVED and c not in LONG]


def _ids(cmds: list[str]) -> list[str]:
    return [" ".join(shlex.split(c, comments=True)[1:4]) for c in cmds]


def _run(cmd: str, capsys: pytest.CaptureFixture[str]) -> None:
    args = short_form(cmd)
    code = main(args)
    cap = capsys.readouterr()
    assert code == 0, f"{cmd}\n  ran as: leglab {shlex.join(args)}\n  exit {code}\n{cap.err[-2000:]}"
    assert "Traceback" not in cap.out + cap.err


@pytest.mark.parametrize("cmd", RUN, ids=_ids(RUN))
def test_readme_command(cmd, clone, capsys):
    _run(cmd, capsys)


@pytest.mark.parametrize("cmd", LONG, ids=_ids(LONG))
def test_readme_slow_command(cmd, clone, capsys):
    """A slow command: run with LEGLAB_README_SLOW=1; otherwise its README line as written is
    parsed by the command it names (a misspelt or removed option, a value of the wrong type or
    a command that no longer exists fails here)."""
    if RUN_SLOW:
        _run(cmd, capsys)
        return
    import typer.main

    from leglab.cli import app

    args = shlex.split(cmd, comments=True)[1:]
    if "--dask" in args and (args.index("--dask") + 1 == len(args) or args[args.index("--dask") + 1].startswith("-")):
        args.insert(args.index("--dask") + 1, "local")  # as leglab.cli.main reads a bare --dask
    group = typer.main.get_command(app)  # typer's own click: its context class, not click's
    ctx = group.context_class(group, info_name="leglab")
    command = group.get_command(ctx, args[0])
    assert command is not None, f"{cmd}: no command {args[0]!r}"
    with command.make_context(args[0], args[1:], parent=ctx) as sub:
        assert not sub.args, f"{cmd}: unexpected arguments {sub.args}"


@pytest.mark.parametrize("cmd", SERVED)
def test_readme_view_serves(cmd, clone):
    """``leglab view MODEL`` serves until stopped: it must print its URL, then stop on SIGINT."""
    exe = Path(sys.executable).with_name("leglab")
    args = [str(exe) if exe.is_file() else "leglab", *short_form(cmd), "--port", str(20000 + os.getpid() % 20000)]
    env = dict(os.environ, COLUMNS="200", PYTHONUNBUFFERED="1")
    p = subprocess.Popen(args, cwd=clone, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    seen = []
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            line = p.stdout.readline()
            if not line:
                break
            seen.append(line)
            if "http://" in line:
                break
        assert any("http://" in s for s in seen), "".join(seen)[-2000:]
    finally:
        p.terminate()
        p.wait(timeout=30)


def _gait_json(model: str, capsys: pytest.CaptureFixture[str]) -> dict:
    import json

    assert main(["gait", model, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def _lengths_written(text: str) -> list[str]:
    """The dyads' lengths as a design file spells them."""
    return [v.strip() for n in re.findall(r"lengths: \[([^\]]*)\]", text) for v in n.split(",")]


def test_synth_and_gait_report_one_stroke(clone, capsys):
    """The README's gait synthesis (short form): its 'before' figures are `leglab gait`'s for the
    zoo design, and its 'after' ones `leglab gait`'s for the saved file."""
    import json

    cmd = next(c for c in COMMANDS if "--target stroke=60mm" in c)
    assert main([*short_form(cmd), "--json"]) == 0
    synth = json.loads(capsys.readouterr().out)
    keys = ("stroke_m", "step_height_m", "duty_factor")
    for model, figures in (("jansen", synth["start"]), ("best.yaml", synth["metrics"])):
        gait = _gait_json(model, capsys)
        assert [figures[k] for k in keys] == pytest.approx([gait[k] for k in keys], rel=1e-12, abs=1e-15), model
    assert synth["met"] == {"stroke": True, "step_height": True}
    text = (clone / "best.yaml").read_text()
    assert re.search(r"^name: jansen_synth$", text, re.M)
    values = _lengths_written(text)
    assert len(values) == 10 and all(re.fullmatch(r"-?\d+(\.\d{1,6})?", v) for v in values), values  # to 1e-6 mm


def test_synth_refuses_an_existing_file_and_a_missed_target(clone, capsys):
    """An existing output is never replaced without --force (even one synth wrote); a target
    not met exits 1, the design saved all the same."""
    base = ["synth", "jansen", "--vary", "BC=38mm:45mm", "--target", "stroke=60mm", "--budget", "200"]
    code = main([*base, "-o", "a.yaml"])
    err = capsys.readouterr().err
    assert code == 1 and "not met: stroke" in err  # 60 mm is out of reach by BC alone
    assert (clone / "a.yaml").is_file() and (clone / "a.png").is_file()
    before = (clone / "a.yaml").read_bytes()
    assert main([*base, "-o", "a.yaml"]) == 2
    assert "exists" in capsys.readouterr().err and (clone / "a.yaml").read_bytes() == before
    assert main([*base, "-o", "b.yaml", "--plot", "a.png"]) == 2  # the figure too
    capsys.readouterr()
    assert main([*base, "-o", "a.yaml", "--force"]) == 1
    capsys.readouterr()


def test_synth_through_clockwise_round_trip(clone, capsys):
    """examples/points.csv is passed clockwise: the answer's crank turns cw, the file says so,
    and the saved design, loaded and evaluated again at the matched angles, has the error
    reported (issue 24)."""
    import json

    import leglab
    from leglab.linkage import assemble

    cmd = next(c for c in COMMANDS if "--through examples/points.csv" in c)
    assert main([*short_form(cmd), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["crank_sense"] == -1
    saved = leglab.load("path.yaml")
    assert saved.sense == -1.0 and "sense: cw" in (clone / "path.yaml").read_text()
    th = np.radians(rep["matched_crank_angles_deg"])
    feet = assemble(saved, th).point(saved.names[saved.foot]) * 1000  # mm
    error = float(np.sum((feet - np.array(rep["targets_mm"])) ** 2))
    assert error == pytest.approx(rep["error_mm2"], rel=1e-6, abs=1e-12)
    assert all(rep["met"])
    # the angles advance clockwise (decrease, modulo a turn) along the points
    steps = np.diff(np.unwrap(th))
    assert np.all(steps < 0)


def test_save_refuses_a_design_that_does_not_read_back(tmp_path, monkeypatch):
    """io.save reads the text and the file back: a design that would load as another is never
    placed, and the error names the difference (crank sense, a length, the phase)."""
    from dataclasses import replace

    import leglab
    import leglab.io
    from leglab.errors import ModelError
    from leglab.io import _same_design, save

    four = leglab.load("fourbar")
    p = save(four, tmp_path / "f.yaml", length="mm")
    assert leglab.load(p).params == pytest.approx(four.params, rel=1e-12)
    real = leglab.io.dumps
    monkeypatch.setattr(leglab.io, "dumps", lambda m, length="m": real(replace(m, sense=-1.0), length=length))
    with pytest.raises(ModelError, match="crank sense cw, ccw written"):
        save(four, tmp_path / "g.yaml", length="mm")
    assert not (tmp_path / "g.yaml").exists()
    with pytest.raises(ModelError, match="AC = "):
        P = four.params.copy()
        P[four.param_index("AC")] *= 1 + 1e-9
        _same_design(four, four.with_params(P), "x.yaml")
    with pytest.raises(ModelError, match="crank phase"):
        _same_design(four, replace(four, phase=1e-6), "x.yaml")


def test_examples_urdf_is_the_ur5():
    """examples/robot.urdf against the UR5's standard DH parameters (Universal Robots), put
    into leglab's own DH chain: the tool pose agrees at random joint angles."""
    import leglab
    from leglab.chain import forward_kinematics

    urdf = leglab.load(f"{ROOT / 'examples' / 'robot.urdf'}:base_link:tool0")
    dh = leglab.io.loads("""
kind: serial
name: ur5_dh
convention: standard
joints:
  - {type: revolute, d: 0.089159, alpha: 1.5707963267948966}
  - {type: revolute, a: -0.425}
  - {type: revolute, a: -0.39225}
  - {type: revolute, d: 0.10915, alpha: 1.5707963267948966}
  - {type: revolute, d: 0.09465, alpha: -1.5707963267948966}
  - {type: revolute, d: 0.0823}
""")
    q = np.random.default_rng(3).uniform(-np.pi, np.pi, (20, 6))
    np.testing.assert_allclose(forward_kinematics(urdf, q), forward_kinematics(dh, q), atol=1e-12)
