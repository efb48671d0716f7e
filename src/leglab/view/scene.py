"""Deprecated: the drawing geometry lives in :mod:`leglab.plot.scene` (below both the Plotly
figures and the viewer). This module re-exports it for one release."""

from __future__ import annotations

import warnings

from ..plot.scene import (
    ChainPose,
    FailingDyad,
    LinkageState,
    WalkFrames,
    bar_segments,
    chain_pose,
    convex_hull,
    failing_dyad,
    linkage_state,
    lock_message,
    path_segments,
    rotation_rpy,
    walk_frames,
)

warnings.warn("leglab.view.scene is deprecated; use leglab.plot.scene", DeprecationWarning, stacklevel=2)

__all__ = ["LinkageState", "linkage_state", "bar_segments", "path_segments", "lock_message", "failing_dyad",
           "FailingDyad", "ChainPose", "chain_pose", "WalkFrames", "walk_frames", "convex_hull", "rotation_rpy"]
