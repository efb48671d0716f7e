import json

import numpy as np

from ..cli_helpers import run


def test_fk_json(capsys):
    code, out, _ = run(capsys, "fk", "puma560", "--q", "0,0,0,0,0,0", "--json")
    assert code == 0
    T = np.array(json.loads(out)["T_world_tool"])
    np.testing.assert_allclose(T[:3, 3], [0.4521, -0.15005, 1.10363], atol=1e-9)


def test_fk_degrees(capsys):
    _, a, _ = run(capsys, "fk", "planar_3r_leg", "--q", "90,0,0", "--deg", "--json")
    np.testing.assert_allclose(json.loads(a)["position"], [0, 0.45, 0], atol=1e-12)


def test_ik_round_trip_and_unreachable(capsys):
    code, out, _ = run(capsys, "ik", "planar_3r_leg", "--target", "0.1,-0.3,0", "--json")
    assert code == 0 and json.loads(out)["converged"]
    code, out, err = run(capsys, "ik", "planar_3r_leg", "--target", "3,0,0")
    assert code != 0 and "unreachable" in err and "Traceback" not in err


def test_errors_are_one_line(capsys):
    for args in (("fk", "puma560", "--q", "1,2"), ("show", "nonesuch"), ("fk", "puma560", "--q", "a,b")):
        code, _, err = run(capsys, *args)
        assert code == 2
        assert err.startswith("error: ") and len(err.strip().splitlines()) == 1


def test_listing_and_show(capsys):
    code, out, _ = run(capsys, "mechanisms", "--json")
    assert code == 0 and "puma560" in {r["name"] for r in json.loads(out)}
    code, out, _ = run(capsys, "dof", "paper_leg_dh", "--json")
    assert json.loads(out)["mobility"] == 6
    code, out, _ = run(capsys, "show", "puma560")
    assert code == 0 and "mobility 6" in out
    code, out, _ = run(capsys, "jacobian", "paper_leg_dh", "--q", "0.1,0.2,0.3,0.4,0.5,0.01", "--json")
    assert json.loads(out)["rank"] == 4


def test_readme_python_example_runs():
    """The README's Python example is what a new user copies first: it must run."""
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    code = re.search(r"## Python\n\n```python\n(.*?)```", text, re.S).group(1)
    exec(compile(code, "README.md", "exec"), {})


def test_usage_errors_are_clean(capsys):
    for args in (("fk", "puma560"), ("nosuchcommand",), ("gait", "jansen", "--stance")):
        code, out, err = run(capsys, *args)
        assert code == 2, args
        assert "Traceback" not in out + err
