"""Dimensional synthesis for the machine, not just the leg: tune two of the Jansen leg's
lengths so that the eight-legged mini_beest is statically more stable (its smallest stability
margin over a turn) while the stride keeps at least 55 mm."""

import leglab
from leglab.synthesis import optimize
from leglab.walker import walker_metrics

machine = leglab.load("mini_beest")
res = optimize(machine, vary={"BC": (0.040, 0.043), "BE": (0.037, 0.041)},
               targets={"stability_margin": "max", "stroke": (">=", 0.055)}, budget=200, seed=1)
before = walker_metrics(machine).stability_margin
print(f"stability margin {before * 1000:.2f} mm -> {res.metrics['stability_margin'] * 1000:.2f} mm, "
      f"stroke {res.metrics['stroke'] * 1000:.1f} mm ({res.nfev} designs evaluated)")
print({k: round(res.model.param(k) * 1000, 2) for k in ("BC", "BE")}, "mm")
