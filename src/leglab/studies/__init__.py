"""Studies: what users run, as Python functions returning results (no folders, no printing).

- :mod:`.synthesis`: the syntheses ``leglab synth`` runs (gait and torque targets, a foot path).
"""

from .synthesis import SynthesisStudyResult, gait_synthesis, path_synthesis

__all__ = ["SynthesisStudyResult", "gait_synthesis", "path_synthesis"]
