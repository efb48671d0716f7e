"""Mechanisms the tests share (YAML texts and builders), one definition each."""

import numpy as np

from leglab.io import loads

SLIDER = """
kind: linkage
name: slider_crank
units: {length: mm}
ground: {O: [0, 0], L: [100, -10], R: [200, -10]}
crank: {name: A, pivot: O, length: 20}
joints:
  - {name: S, slider: {from: A, length: 70, line: [L, R]}, side: ahead}
  - {name: P, frame: [A, S], at: [35, 15]}
foot: P
links:
  - {name: rod, points: [A, S, P]}
"""


DOUBLE_ROCKER = """
kind: linkage
name: chebyshev_straight_line
units: {length: mm}
ground: {O: [0, 0], B: [40, 0]}
crank: {name: A, pivot: O, length: 50}
joints:
  - {name: C, from: [A, B], lengths: [20, 50], side: left}
  - {name: P, frame: [A, C], at: [10, 0]}
foot: P
"""


def fourbar_text(r, c, k, g, side="left"):
    return f"""
kind: linkage
name: fb
ground: {{O: [0, 0], B: [{g}, 0]}}
crank: {{name: A, pivot: O, length: {r}}}
joints:
  - {{name: C, from: [A, B], lengths: [{c}, {k}], side: {side}}}
  - {{name: P, frame: [A, C], at: [0.5, 0.3]}}
foot: P
"""


G, R, R1 = 0.06, 0.02, 0.055
BETA = float(np.radians(17.55))  # the ground line's direction: the window is centred at 197.55 deg, off the grids


def window_fourbar(width_deg: float):
    """A crank-rocker whose coupler + rocker is just short of the farthest pin-pivot distance:
    it locks in a window of ``width_deg`` centred on the crank pointing away from B."""
    w = np.radians(width_deg) / 2
    hi = float(np.sqrt(G * G + R * R + 2 * R * G * np.cos(w)))
    bx, by = float(G * np.cos(BETA)), float(G * np.sin(BETA))
    text = f"""
kind: linkage
name: window
ground: {{O: [0, 0], B: [{bx!r}, {by!r}]}}
crank: {{name: A, pivot: O, length: {R!r}}}
joints:
  - {{name: C, from: [A, B], lengths: [{R1!r}, {hi - R1!r}], side: left}}
  - {{name: P, frame: [A, C], at: [0.03, 0.01]}}
foot: P
"""
    return loads(text), hi
