"""The dynamic layer: a walking machine (or one leg on a fixed hip) as a MuJoCo model and its walk.

This module is the public face of the walker's simulation, kept for its import path; the
parts live in their own modules:

- :mod:`.leg_tree`: a leg's spanning tree of bodies and its loop closures (pure graph code);
- :mod:`.build`: the :class:`mujoco.MjSpec` model: chassis, crankshafts, legs, feet, motor
  (:func:`build`, :class:`Built`, :func:`to_xml`, :func:`loop_errors`);
- :mod:`.ground`: contact presets (:class:`Ground`, :data:`GROUNDS`) and the floor;
- :mod:`.simulate`: the run loop over a controller, a recorder (:mod:`.record`), an energy
  ledger (:mod:`.ledger`) and a termination check (:func:`simulate`, :func:`rig`);
- :mod:`.summary` and :mod:`.result`: :class:`WalkSummary` and :class:`WalkResult`.

Solver: Newton, implicit-fast integration, equality constraints with ``solref = (2 dt, 1)``
and ``solimp = (0.99, 0.999, 0.001)``. The soft constraints stretch under load in proportion
to dt squared: at the default ``dt = 0.25 ms`` the loop-closure error stays below 1e-4 of the
leg size during a walk on flat and on ISO 8608 class C ground (5e-5 measured on the
Strandbeest; at 0.5 ms it reaches 2.6e-4 over rough ground); ``summary["loop_error_max_rel"]``
reports it for every run.

Energy: every step adds the power of the actuator, of the contacts, of the loop-closure
constraints and of the joint damping (trapezoidal in velocity, which is exact for
MuJoCo's semi-implicit step up to O(dt)), and the electrical side ``V i = R i^2 + k i G omega``.
"""

from __future__ import annotations

from .build import Built, build, loop_errors, to_xml
from .ground import GROUNDS, Ground, ground
from .result import WalkResult
from .simulate import rig, simulate
from .summary import EnergySummary, WalkSummary

__all__ = ["Ground", "GROUNDS", "ground", "Built", "build", "WalkResult", "WalkSummary", "EnergySummary", "simulate",
           "rig", "to_xml", "loop_errors"]
