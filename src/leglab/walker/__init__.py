"""Walking machines: several legs on one crankshaft, one motor, a free body.

:mod:`.model` holds the frozen :class:`Walker`; :mod:`.quasistatic` the fast batched layer
(resting pose, support polygon, stability margin); :mod:`.mujoco` the dynamic walk on
MuJoCo (imported on first use: ``from leglab.walker.mujoco import simulate``), whose parts
are :mod:`.leg_tree` (a leg's spanning tree and loop closures, pure), :mod:`.build` and
:mod:`.ground` (the model), :mod:`.simulate` with :mod:`.record` and :mod:`.ledger` (the run
loop), :mod:`.summary` and :mod:`.result` (the outcome).
"""

from .model import Chassis, Leg, Walker, walker
from .quasistatic import QuasiStatic, WalkerMetrics, quasi_static, walker_metrics

__all__ = ["Walker", "Leg", "Chassis", "walker", "QuasiStatic", "quasi_static", "WalkerMetrics", "walker_metrics"]
