"""softwave-cad: from traveling-wave parameters to a buildable fluid-driven soft robot.

Units: millimetres, seconds and millibar at every interface; radians for angles.
"""

__version__ = "0.1.0"
