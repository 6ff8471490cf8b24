"""Draw both robots with hexa_sym.draw (what `hexa evaluate --plot` writes) into docs/figures/:
hexa_drawing.png and gough_stewart_drawing.png.

Run from the repository root:  python docs/figures/make_robot_drawings.py
The designs are the registry's examples (designs that reach the paper grid), at a tilted pose near the
centre of the task workspace.
"""
from pathlib import Path

import numpy as np

from hexa_sym.draw import robot_figure
from hexa_sym.robots import get_robot

HERE = Path(__file__).parent
POSE = np.array([0.02, -0.01, 0.30, np.radians(6.0), np.radians(-4.0), np.radians(10.0)])

for name, file in (("hexa", "hexa_drawing.png"), ("gough-stewart", "gough_stewart_drawing.png")):
    entry = get_robot(name)
    fig = robot_figure(entry.design.parse(entry.example), POSE)
    fig.set_size_inches(5.0, 4.6)
    fig.savefig(HERE / file, dpi=90)
    print("wrote", HERE / file)
