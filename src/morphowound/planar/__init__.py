"""The planar finite-element morphoelastic model: wounds that are not circles.

:func:`simulate_planar` heals a circle, an ellipse or a slash on a mesh of the dermis
(generalized plane strain, incompressible, F = A G, mixed P2/P1 elements on scikit-fem);
on a circle it reproduces the axisymmetric model (docs/planar.md).

* :mod:`.geometry` - wound shapes and the graded isoparametric mesh;
* :mod:`.mechanics` - the law's stress and tangent at the quadrature points;
* :mod:`.solver` - assembly, Newton, BDF time stepping;
* :mod:`.model` - :func:`simulate_planar` and :class:`PlanarResult`;
* :mod:`.linear` - growth rates of perturbations of a state (frozen or active growth);
* :mod:`.figures` - the outline and a stress field.
"""

from __future__ import annotations

from .geometry import Circle, Ellipse, Slash, WoundShape, build_mesh, parse_wound
from .model import DEFAULT_MESH_SIZE, PlanarResult, simulate_planar

__all__ = ["DEFAULT_MESH_SIZE", "Circle", "Ellipse", "PlanarResult", "Slash", "WoundShape",
           "build_mesh", "parse_wound", "simulate_planar"]
