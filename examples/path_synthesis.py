"""Path generation as the literature poses it: six points at given crank angles (taken from a
four-bar whose dimensions we then forget), and the link lengths and foot point recovered by
differential evolution within a hard budget of design evaluations."""

import numpy as np

import leglab
from leglab.linkage import assemble
from leglab.synthesis import synthesize_path

four = leglab.load("fourbar")
theta = np.radians([0, 60, 120, 180, 240, 300])
targets = assemble(four, theta).point(four.names[four.foot])  # (6, 2) m

res = synthesize_path(four, targets, timing=theta, budget=4000, seed=1,
                      vary={"AC": (0.040, 0.070), "BC": (0.040, 0.060), "P.u": (0.090, 0.150)})
print(f"{res.nfev} designs evaluated; error (sum of squared distances) {res.error:.2e} m^2; "
      f"{int(res.met.sum())} of {len(res.met)} points met")
for name in ("AC", "BC", "P.u"):
    print(f"  {name}: {1000 * four.param(name):.3f} mm given, {1000 * res.model.param(name):.3f} mm found")
