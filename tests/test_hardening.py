"""Bad input gets one clear line: hostile and malformed mechanism files, non-finite and
absurd numbers through the Python API, and a bounded fuzz of the zoo's own files."""

import dataclasses
import functools
import json
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import leglab
from leglab.chain import inverse_dynamics, inverse_kinematics
from leglab.chain.model import serial_chain
from leglab.errors import LeglabError, ModelError
from leglab.io import list_models, loads, zoo_path
from leglab.linkage import crank_torque, kinematics
from leglab.linkage.gait import gait_metrics

from .cli_helpers import run

CHAIN = "kind: serial\nname: a\njoints: [{{type: revolute, {field}}}]\n"
BOMB = "a: &a [x,x,x,x,x,x,x,x,x,x]\n" + "".join(
    f"{c}: &{c} [{', '.join(['*' + p] * 10)}]\n" for p, c in zip("abcdef", "bcdefg", strict=True)) + "kind: serial\n"


@pytest.mark.parametrize("text, msg", [
    ("kind: serial\nname: a\nname: b\njoints: [{type: revolute}]\n", "given twice"),
    (CHAIN.format(field="a: 1:20"), "valid number"),  # YAML 1.1 read this as 80 (base 60)
    (CHAIN.format(field="d: true"), "not true/false"),  # and this as 1
    (CHAIN.format(field="a: " + "9" * 100_000), "finite number"),
    (BOMB, "aliases are expanded"),
    ("kind: serial\nname: " + "[" * 5000 + "]" * 5000 + "\n", "nested"),
    ("kind: !!python/object/apply:os.system [ls]\n", "constructor"),
    ("kind: serial\0\n", "NUL"),
    ("x: " + "y" * 5_000_000 + "\n", "too large"),
    ("kind: alias\nname: x\nof: x\n", "not a built-in model"),
    ("kind: alias\nname: x\nof: ../../etc/passwd\n", "not a built-in model"),
    ("kind: alias\nname: x\nof: paper_leg\n", "an alias itself"),
])
def test_hostile_files_are_one_short_line(text, msg):
    t0 = time.process_time()
    with pytest.raises(ModelError, match=msg) as exc:
        loads(text, "f.yaml")
    assert time.process_time() - t0 < 2.0
    assert "\n" not in str(exc.value) and len(str(exc.value)) < 500 and str(exc.value).startswith("f.yaml")


def test_an_alias_of_a_serial_chain_loads():
    m = loads("kind: alias\nname: arm\nof: puma560\n", "f.yaml")
    assert m.name == "arm" and m.n == 6


@pytest.mark.parametrize("text, msg", [
    # 5e-324 mm is 0 m once converted: checked after the conversion
    ("kind: linkage\nname: t\nunits: {length: mm}\nground: {O: [0, 0], B: [40, 0]}\ncrank: {name: A, pivot: O, "
     "length: 5e-324}\njoints: [{name: C, from: [A, B], lengths: [50, 50], side: left}]\nfoot: C\n", "must be positive"),
    ("kind: serial\nname: a\njoints: [{type: revolute, a: 1e308}, {type: revolute, a: 1e308}]\n", "check the units"),
    ("kind: linkage\nname: t\nground: {O: [0, 0], B: [1e300, 0]}\ncrank: {name: A, pivot: O, length: 1}\n"
     "joints: [{name: C, from: [A, B], lengths: [5, 5], side: left}]\nfoot: C\n", "check the units"),
])
def test_lengths_are_checked_in_si(text, msg):
    with pytest.raises(ModelError, match=msg):
        loads(text, "f.yaml")


def test_python_api_refuses_non_finite_and_malformed_input():
    j, puma = leglab.load("jansen"), leglab.load("puma560")
    cases = [
        (lambda: serial_chain(a=[np.nan, 1.0]), "a: contains NaN"),
        (lambda: serial_chain(a=[1.0, 1.0], com=[[np.nan, 0, 0], [0, 0, 0]]), "com: contains NaN"),
        (lambda: kinematics(j, [0.1], crank_speed=np.nan), "crank_speed"),
        (lambda: kinematics(j, [0.1, 0.2], crank_speed=[1.0, 2.0, 3.0]), "crank_speed"),
        (lambda: crank_torque(j, [0.1], crank_speed=np.nan), "crank_speed"),
        (lambda: gait_metrics(j, band=np.nan), "band"),
        (lambda: gait_metrics(j, samples=16.5), "samples"),
        (lambda: inverse_kinematics(puma, np.zeros((0, 4, 4))), "empty batch"),
        (lambda: inverse_dynamics(puma, np.zeros((3, 6)), np.zeros((2, 6)), np.zeros((3, 6))), "do not broadcast"),
    ]
    for f, msg in cases:
        with pytest.raises(ModelError, match=msg):
            f()


def test_cli_version_and_did_you_mean(capsys):
    code, out, _ = run(capsys, "--version")
    assert code == 0 and out.strip() == f"leglab {leglab.__version__}"
    code, _, err = run(capsys, "show", "janssen")
    assert code == 2 and "did you mean 'jansen'" in err


def _mutate(text: str, rng: np.random.Generator) -> str:
    """One to three edits of a zoo file: delete or duplicate a line, replace a number or a
    name with something hostile, or cut the text."""
    lines = text.splitlines()
    hostile = ["nan", ".inf", "-1e308", "1e-320", "0", "-5", "true", "null", "[]", "{}", "''", "*x", "&x [1]",
               "!!python/name:os.system", "1:20", "9" * 400, "[" * 60, "\x00", "ü", "x" * 3000]
    for _ in range(int(rng.integers(1, 4))):
        if not lines:
            break
        k = int(rng.integers(len(lines)))
        op = int(rng.integers(5))
        if op == 0:
            del lines[k]
        elif op == 1:
            lines.insert(k, lines[k])
        elif op == 2:
            lines[k] = lines[k].replace(lines[k].split(":")[-1].strip(" ,}]") or "x", str(rng.choice(hostile)), 1)
        elif op == 3:
            words = [w for w in lines[k].replace(",", " ").split() if w.isidentifier()]
            if words:
                lines[k] = lines[k].replace(str(rng.choice(words)), str(rng.choice(hostile)), 1)
        else:
            lines = lines[:k]
    return "\n".join(lines) + "\n"


ZOO = {name: zoo_path(name).read_text(encoding="utf-8") for name in list_models()}


@functools.lru_cache(maxsize=1)
def _compiled() -> bool:
    """Compile the kernels the fuzz calls once, outside its timings (a first run compiles)."""
    gait_metrics(leglab.load("jansen"), samples=72)
    leglab.chain.forward_kinematics(leglab.load("puma560"), np.zeros(6))
    mini = leglab.load("mini_beest")
    lopsided = dataclasses.replace(mini, legs=mini.legs[:-1])  # no longer symmetric: the spatial solver
    for w in (leglab.load("strandbeest"), mini, lopsided):
        leglab.walker.quasi_static(w, np.linspace(0, 2 * np.pi, 24, endpoint=False))
    return True


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(sorted(ZOO)), seed=st.integers(0, 2**32 - 1))
def test_fuzzed_zoo_files_give_a_model_or_one_leglab_line(name, seed):
    """Every outcome of a mutated zoo file is a model or one LeglabError line under 500
    characters, within 2 s, never another exception or a silent NaN in what it computes."""
    assert _compiled()
    text = _mutate(ZOO[name], np.random.default_rng(seed))
    t0 = time.process_time()
    try:
        m = loads(text, f"{name}.yaml")
    except LeglabError as exc:
        msg = str(exc)
        assert "\n" not in msg and len(msg) < 500, msg[:600]
        return
    assert time.process_time() - t0 < 2.0
    # the cheap computations on what loaded
    try:
        if isinstance(m, leglab.linkage.Linkage):
            g = gait_metrics(m, samples=72)
            if bool(g.ok):
                assert np.isfinite(g.stroke) and np.isfinite(g.step_height)
        elif isinstance(m, leglab.chain.SerialChain):
            T = leglab.chain.forward_kinematics(m, np.zeros(m.n))
            assert np.all(np.isfinite(T))
        else:  # a walker: its resting pose over a turn
            qs = leglab.walker.quasi_static(m, np.linspace(0, 2 * np.pi, 24, endpoint=False))
            assert np.all(np.isfinite(qs.height)) and np.all(np.isfinite(qs.margin))
    except LeglabError as exc:
        assert "\n" not in str(exc) and len(str(exc)) < 500
    assert time.process_time() - t0 < 4.0


@pytest.mark.parametrize("args, msg", [
    (("sweep", "jansen", "--vary", "BC=38mm:45mm", "--samples", "1000000000"), "too many"),
    (("sweep", "jansen", "--vary", "BC=38mm:45mm", "--vary", "BE=35mm:42mm", "--grid", "100000"), "too many"),
    (("sweep", "jansen", "--vary", "BC=38mm:45mm", "--samples", "10", "-o", "s.xlsx"), ".csv or .parquet"),
    (("sweep", "jansen", "--vary", "BC=38mm:45mm", "--samples", "10", "--dask", "not a url"), "host:port"),
    (("ik", "puma560", "--target", "0.5,0.2,0.6", "--mask", "2,1,1,0,0,0"), "each 0 or 1"),
    (("fk", "puma560", "--q", "1,,2,3,4,5,6"), "empty value"),
])
def test_cli_refuses_before_any_work(capsys, args, msg):
    t0 = time.process_time()
    code, _, err = run(capsys, *args)
    assert code == 2 and msg in err and "Traceback" not in err and time.process_time() - t0 < 5.0


def _serve(port_box, reply: bytes, seconds: float) -> None:
    import socket

    s = socket.socket()
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.bind(("127.0.0.1", 0))
    s.listen(4)
    s.settimeout(0.5)
    port_box.append(s.getsockname()[1])
    held, t0 = [], time.time()
    while time.time() - t0 < seconds:
        try:
            c, _ = s.accept()
        except OSError:
            continue
        if reply:
            c.sendall(reply)
        held.append(c)
    for c in held:
        c.close()
    s.close()


@pytest.mark.parametrize("reply, seconds", [(b"\xff" * 64 + b"garbage" * 100, 10.0), (b"", 25.0)])
def test_a_dask_address_that_answers_garbage_or_nothing_is_one_line_in_bounded_time(capsys, tmp_path, monkeypatch, reply,
                                                                                    seconds):
    """The waits shortened (10 s and 15 s by default) so that the bound is tested in seconds: a
    peer that never answers is given up at the bound, not when it hangs up (25 s)."""
    import threading

    import leglab.sweep

    monkeypatch.setattr(leglab.sweep, "CONNECT_TIMEOUT_S", 1.0)
    monkeypatch.setattr(leglab.sweep, "CONNECT_WAIT_S", 3.0)

    port: list[int] = []
    server = threading.Thread(target=_serve, args=(port, reply, seconds), daemon=True)
    server.start()
    while not port:
        time.sleep(0.01)
    t0 = time.perf_counter()
    code, _, err = run(capsys, "sweep", "jansen", "--vary", "BC=38mm:45mm", "--samples", "10", "--dask", f"127.0.0.1:{port[0]}",
                       "-o", str(tmp_path / "s.csv"))
    assert code == 2 and "cannot reach the Dask scheduler" in err and time.perf_counter() - t0 < 6.0, err
    assert not (tmp_path / "s.csv").exists()


def test_a_foot_on_the_frame_is_refused_and_degenerate_gaits_are_not_ok():
    text = ("kind: linkage\nname: t\nunits: {length: mm}\nground: {O: [0, 0], B: [60, 0]}\ncrank: {name: A, pivot: O, length: 20}\n"
            "joints: [{name: C, from: [A, B], lengths: [55, 50], side: left}]\nfoot: B\n")
    with pytest.raises(ModelError, match="ground point"):
        loads(text, "f.yaml")
    g = gait_metrics(leglab.load("jansen"), params=np.array([leglab.load("jansen").params, leglab.load("jansen").params * 50]))
    fields = [getattr(g, f) for f in ("stroke", "foot_speed_ratio", "stance_speed_cv")]
    for k in range(2):  # never NaN with ok
        assert not bool(g.ok[k]) or all(np.isfinite(f[k]) for f in fields)


@pytest.mark.parametrize("args, msg", [
    (("synth", "jansen", "--vary", "BC=38mm:45mm", "--target", "stroke=60N", "--budget", "60"), "is a force; expected a length"),
    (("sweep", "jansen", "--vary", "BC=38N:45N", "--samples", "10"), "is a force; expected a length"),
    (("synth", "jansen", "--vary", "BC=38mm:45mm", "--target", "torque_peak=60mm", "--budget", "60"), "expected a torque"),
    (("synth", "jansen", "--vary", "BC=38mm:45mm", "--target", "duty_factor=0.5m", "--budget", "60"), "plain number"),
    (("synth", "jansen", "--vary", "BC=38mm:45mm", "--target", "stroke=60mm", "--constraint", "min_transmission_angle=3mm",
      "--budget", "60"), "expected an angle"),
])
def test_command_line_quantities_have_dimensions(capsys, tmp_path, args, msg):
    code, _, err = run(capsys, *args, "-o", str(tmp_path / ("o.yaml" if args[0] == "synth" else "o.csv")))
    assert code == 2 and msg in err and not list(tmp_path.iterdir())


def test_inches_are_lengths():
    from leglab.units import quantity

    assert quantity("1.5in", "length", "x") == pytest.approx(0.0381)
    assert quantity("60nm", "length", "x") == pytest.approx(6e-8)  # nanometres, never newton metres
    assert quantity("30Nmm", "torque", "x") == pytest.approx(0.03)


@pytest.mark.parametrize("args, msg", [
    (("fk", "puma560", "--qq", "1"), "No such option: --qq"),
    (("fk",), "Missing argument"),
    (("walk", "mini_beest", "--seconds", "abc"), "--seconds: expected a number with an optional unit"),
    (("nonesuch",), "No such command"),
])
def test_usage_errors_are_one_line(capsys, args, msg):
    code, _, err = run(capsys, *args)
    assert code == 2 and msg in err and len(err.strip().splitlines()) == 1 and "╭" not in err


WINDOW = ("kind: linkage\nname: win\nunits: {length: mm}\nground: {O: [0, 0], B: [60, 0]}\ncrank: {name: A, pivot: O, length: 20}\n"
          "joints: [{name: C, from: [A, B], lengths: [30, 15], side: left}]\nfoot: C\n")


def test_locking_linkages_are_described_and_drawn_where_they_assemble(capsys, tmp_path):
    f = tmp_path / "win.yaml"
    f.write_text(WINDOW)
    code, out, _ = run(capsys, "show", str(f), "--json")
    assert code == 0 and json.loads(out)["four_bar_loops"][0]["kind"]
    code, _, _ = run(capsys, "draw", str(f), "--angle", "10", "-o", str(tmp_path / "w.png"))
    assert code == 0 and (tmp_path / "w.png").read_bytes()[:4] == b"\x89PNG"
    code, _, err = run(capsys, "draw", str(f), "--angle", "180", "-o", str(tmp_path / "x.png"))
    assert code == 2 and "does not assemble at crank 180 deg" in err
    never = WINDOW.replace("lengths: [30, 15]", "lengths: [5, 5]")
    with pytest.raises(LeglabError, match="cannot close at any crank angle"):
        leglab.linkage.check_full_rotation(loads(never, "n.yaml"))


def test_ambiguous_parameter_names_and_all_errors_are_reported():
    clash = ("kind: linkage\nname: t\nground: {O: [0, 0], AB: [60, 0]}\ncrank: {name: A, pivot: O, length: 20}\n"
             "joints: [{name: BC, from: [A, AB], lengths: [55, 50], side: left}, {name: C, from: [AB, BC], lengths: [55, 50], "
             "side: left}]\nfoot: C\n")
    with pytest.raises(ModelError, match="share this name"):
        loads(clash, "f.yaml")
    both = WINDOW.replace("length: 20}", "length: -20}").replace("lengths: [30, 15]", "lengths: [30, -15]")
    with pytest.raises(ModelError, match=r"crank\.length.*joints\[0\]\.lengths"):
        loads(both, "f.yaml")


def test_sweep_tables_say_their_units_and_where_they_come_from(capsys, tmp_path):
    out = tmp_path / "s.csv"
    code, _, err = run(capsys, "sweep", "jansen", "--vary", "BC=38mm:45mm", "--samples", "4", "--metrics",
                       "stroke,min_transmission_angle,duty_factor", "--seed", "3", "-o", str(out))
    assert code == 0, err
    assert out.read_text().splitlines()[0] == "BC_m,ok,stroke_m,min_transmission_angle_rad,duty_factor"
    meta = json.loads((tmp_path / "s.csv.meta.json").read_text())
    assert meta["model"] == "jansen" and meta["seed"] == 3 and meta["vary_m"] == {"BC": [0.038, 0.045]}


def test_joint_values_carry_units_and_limits_are_warned_about(capsys, tmp_path):
    f = tmp_path / "leg.yaml"
    f.write_text("kind: serial\nname: my_leg\nunits: {length: mm, angle: deg}\njoints:\n  - {type: revolute, a: 200, limits: [-180, 30]}\n"
                 "  - {type: revolute, a: 200, limits: [0, 150]}\n  - {type: prismatic, d: 30, limits: [0, 50]}\n")
    code, a, err = run(capsys, "fk", str(f), "--q", "10deg,20deg,5mm", "--json")
    assert code == 0 and "warning" not in err
    code, b, err = run(capsys, "fk", str(f), "--q", "10,20,5", "--deg", "--json")  # 5 is metres for a slider: warned
    assert code == 0 and "joint 3 at 5 m is outside its limits" in err
    code, _, err = run(capsys, "fk", str(f), "--q", "10deg,20N,5mm")
    assert code == 2 and "is a force; expected an angle" in err


def test_derived_latex_has_no_round_off_and_dotted_rates(capsys):
    code, out, _ = run(capsys, "derive", "planar_3r_leg", "--latex", "--simplify")
    assert code == 0 and r"\dot{q}_{2}" in out and "qd_{" not in out
    assert "10^{-2" not in out  # no 6.8e-21 left over from float cancellation


def test_a_users_file_beside_the_sweep_table_is_never_replaced(capsys, tmp_path):
    (tmp_path / "s.csv.meta.json").write_text("my notes")
    code, _, err = run(capsys, "sweep", "jansen", "--vary", "BC=38mm:45mm", "--samples", "4", "-o", str(tmp_path / "s.csv"))
    assert code == 2 and "not written by leglab" in err
    assert (tmp_path / "s.csv.meta.json").read_text() == "my notes" and not (tmp_path / "s.csv").exists()


def test_a_list_of_a_million_and_a_half_is_refused_before_it_is_parsed():
    text = ZOO["jansen"] + "extra: [" + ",".join(["1"] * 1_500_000) + "]\n"  # 3 MB: under the size limit
    t0 = time.process_time()
    with pytest.raises(LeglabError, match="too many for a mechanism file"):
        loads(text, "jansen.yaml")
    assert time.process_time() - t0 < 1.0  # refused from the text, not after parsing 3 million values


def test_a_name_too_long_for_the_file_system_is_one_line():
    """Found by the 12,000-file campaign: a 3,000-character leg name reached the file system."""
    text = ZOO["mini_beest"].replace("leg: jansen", "leg: " + "x" * 3000, 1)
    for load_it in (lambda: loads(text, "w.yaml"), lambda: leglab.load("y" * 5000)):
        with pytest.raises(LeglabError, match="File name too long") as exc:
            load_it()
        assert len(str(exc.value)) < 500


def test_json_output_is_strict_json_without_nan(capsys):
    """A metric that is not a number (a design that does not turn) is null in --json, never NaN."""
    import json

    from leglab.cli._common import _dump

    _dump({"stroke_m": float("nan"), "xy_m": np.array([1.0, np.inf]), "n": np.int64(3), "ok": np.bool_(False)})
    data = json.loads(capsys.readouterr().out, parse_constant=lambda c: pytest.fail(f"non-standard JSON constant {c}"))
    assert data == {"stroke_m": None, "xy_m": [1.0, None], "n": 3, "ok": False}
