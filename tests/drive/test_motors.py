"""Motor parameters are bounded before any work (issue 22, items 9 and 15): values that would
overflow the integration or turn every figure into NaN are one clear error."""

from __future__ import annotations

import pytest

from leglab.drive import DCMotor, IdealMotor
from leglab.drive.motors import RANGES
from leglab.errors import ModelError

from ..cli_helpers import run


@pytest.mark.parametrize(("kw", "key"), [
    ({"gear_ratio": 1e300}, "gear_ratio"),
    ({"stall_torque": 1e300}, "stall_torque"),
    ({"no_load_rpm": 1e-300}, "no_load_rpm"),
    ({"voltage": 1e-300}, "voltage"),
    ({"rotor_inertia": 1e300}, "rotor_inertia"),
])
def test_a_dc_motor_out_of_range_is_refused(kw: dict[str, float], key: str) -> None:
    with pytest.raises(ModelError, match=rf"DC motor: {key} must be within"):
        DCMotor(**kw)


def test_the_ranges_hold_the_zoo_and_the_defaults() -> None:
    DCMotor()
    IdealMotor()
    for key, (lo, hi) in RANGES.items():
        assert 0 <= lo < hi < 1e12, key
    with pytest.raises(ModelError, match="rpm must be within"):
        IdealMotor(rpm=1e9)


@pytest.mark.parametrize("motor", ["dc:1e300:1e300:1e300", "dc:0.004:1e-300:100"])
def test_walk_with_an_absurd_motor_is_one_line(motor: str, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "walk", "mini_beest", "--motor", motor, "--seconds", "0.5")
    assert code == 2 and len(err.strip().splitlines()) == 1 and "must be within" in err
