"""The motion-analysis core (no plotting, no files): 10 crank cycles at 3600 steps per
cycle of the Jansen leg, flat and rough ground, ideal and DC motor."""

from __future__ import annotations

import time

from common import table

import leglab
from leglab.drive import DCMotor, IdealMotor
from leglab.rig import analyze
from leglab.terrain import parse


def main() -> None:
    jansen = leglab.load("jansen")
    analyze(jansen, terrain=parse("rough"), motor=DCMotor(), cycles=1, steps_per_cycle=360)  # warm the compiled kernels
    rows = []
    total = 0.0
    for terrain in ("flat", "rough"):
        prof = parse(terrain)
        for name, motor in (("ideal", IdealMotor(60)), ("dc", DCMotor())):
            best = float("inf")
            for _ in range(3):
                t0 = time.perf_counter()
                r = analyze(jansen, terrain=prof, motor=motor, cycles=10, steps_per_cycle=3600)
                best = min(best, time.perf_counter() - t0)
            total += best
            s = r.summary
            rows.append([f"{terrain}_{name}", f"{best:.3f} s", f"{r.series['t'].size:,}", f"{1000 * s['torque_peak_Nm']:.1f}",
                         f"{s['crank_speed_mean_rpm']:.2f}"])
    rows.append(["all four", f"{total:.3f} s", "", "", ""])
    table("Motion analysis core, Jansen leg, 10 cycles x 3600 steps (target < 0.5 s each)",
          ["scenario", "time", "samples", "peak torque (N mm)", "mean crank rpm"], rows)


if __name__ == "__main__":
    main()
