"""plenillum: relightable rendered scenes (the plenoptic illumination function, Wong et al. 2002).

Render a scene once per light direction on a sphere grid, project every pixel's samples onto real
spherical harmonics, store the coefficient maps in a .pif file, and relight instantly under any
lights. This package is a thin layer over the C++ core in ``plenillum._core``: numpy arrays in and
out (views of the core's buffers where the layout allows), the GIL released during heavy work.

Conventions (docs/conventions.md): core frame y up, theta from +y, phi from +x towards +z,
V = (sin t cos p, cos t, sin t sin p); real SH in the seed's form at index l*l + l + m; a light
direction points from the scene towards the light; radiance is linear.

Errors in the input raise ``PlenillumError`` (a ValueError) whose message names the file and the
field; a progress callback ``(done, total, what) -> bool|None`` that returns False stops the work
with ``Cancelled`` (a KeyboardInterrupt).
"""

from ._core import *  # noqa: F401,F403  (the public API is the core's)
from ._core import __version__, PlenillumError, Cancelled  # noqa: F401
