"""Files for other tools: DXF/SVG cut sheets, foot paths as CSV, URDF and MJCF.

Each format lives in its own module and loads its library (ezdxf, shapely, lxml,
mujoco) only when used.
"""
