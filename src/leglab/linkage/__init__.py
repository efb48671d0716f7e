"""Closed-loop planar leg linkages driven by one crank."""

from .assemble import Assembly, assemble, assemble_numpy
from .dynamics import (
    CrankMotion,
    EquivalentInertia,
    JointForces,
    MassProperties,
    crank_torque,
    equivalent_inertia,
    forward_dynamics,
    joint_forces,
    mass_properties,
    simulate_crank,
)
from .gait import GaitMetrics, gait_metrics
from .kinematics import FootPath, Kinematics, foot_path, kinematics, kinematics_numpy
from .locks import check_full_rotation, lock_ranges  # exact: lock windows of any width and change points
from .model import Body, Linkage, Step, StepKind

__all__ = [
    "Linkage",
    "Body",
    "Step",
    "StepKind",
    "Assembly",
    "assemble",
    "check_full_rotation",
    "lock_ranges",
    "Kinematics",
    "kinematics",
    "assemble_numpy",
    "kinematics_numpy",
    "FootPath",
    "foot_path",
    "crank_torque",
    "joint_forces",
    "JointForces",
    "equivalent_inertia",
    "EquivalentInertia",
    "mass_properties",
    "MassProperties",
    "simulate_crank",
    "forward_dynamics",
    "CrankMotion",
    "GaitMetrics",
    "gait_metrics",
]
