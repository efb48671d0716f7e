"""The rooms of the test rig and its drive: ``leglab.drive`` (motors, loads) and ``leglab.rig``
(the analysis), the deprecated ``leglab.motion`` that re-exports them, and drive's place in
the import order (below the rig and the walker)."""

import importlib
import json
import subprocess
import sys
import warnings

import pytest

import leglab.drive
import leglab.rig

OLD_NAMES = {
    "IdealMotor": leglab.drive, "DCMotor": leglab.drive, "Motor": leglab.drive,
    "ContactLoad": leglab.drive, "PrescribedLoad": leglab.drive, "RecordedLoad": leglab.drive, "Load": leglab.drive,
    "MotionResult": leglab.rig, "analyze": leglab.rig, "SERIES_UNITS": leglab.rig,
}


def _import_motion():
    """leglab.motion imported afresh (its warning fires once per import)."""
    sys.modules.pop("leglab.motion", None)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mod = importlib.import_module("leglab.motion")
    return mod, caught


def test_motion_import_warns_deprecation():
    _, caught = _import_motion()
    dep = [w for w in caught if issubclass(w.category, DeprecationWarning)]
    assert len(dep) == 1
    assert "leglab.motion is deprecated; use leglab.rig (analyze, MotionResult) and leglab.drive (motors, loads)" in str(
        dep[0].message)


def test_motion_names_are_the_new_objects():
    motion, _ = _import_motion()
    for name, home in OLD_NAMES.items():
        assert getattr(motion, name) is getattr(home, name), name
    # every name the old module exported is still there
    for name in ("IdealMotor", "DCMotor", "ContactLoad", "PrescribedLoad", "RecordedLoad", "MotionResult", "analyze"):
        assert name in motion.__all__


@pytest.mark.parametrize("mod", ["leglab.drive", "leglab.rig"])
def test_new_rooms_export_their_names(mod):
    m = importlib.import_module(mod)
    for name in m.__all__:
        assert hasattr(m, name), name


def _modules_after(stmt):
    code = f"import json, sys\n{stmt}\n" \
           "print(json.dumps(sorted(m for m in sys.modules if m.startswith('leglab'))))"
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return set(json.loads(res.stdout.strip().splitlines()[-1]))


def test_drive_imports_nothing_above_it():
    mods = _modules_after("import leglab.drive")
    above = ("leglab.rig", "leglab.walker", "leglab.motion", "leglab.studies", "leglab.cli", "leglab.io", "leglab.export",
             "leglab.plot", "leglab.report", "leglab.view", "leglab.synthesis", "leglab.sweep")
    bad = sorted(m for m in mods if any(m == a or m.startswith(a + ".") for a in above))
    assert not bad, bad


def test_rig_imports_no_walker_and_no_deprecated_path():
    mods = _modules_after("import leglab.rig")
    assert not any(m == "leglab.walker" or m.startswith("leglab.walker.") for m in mods)
    assert "leglab.motion" not in mods
