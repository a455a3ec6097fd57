"""The planar finite-element model of a wound shape on a coarse mesh, as the unit tests of
the planar model build it (tests/unit/test_planar_join.py and test_planar_parts.py)."""

from __future__ import annotations

import morphowound as mw
from morphowound.growth import growth_from_parameters
from morphowound.materials import material_from_parameters
from morphowound.planar.geometry import WoundShape, build_mesh
from morphowound.planar.mechanics import Constitutive
from morphowound.planar.solver import PlanarFE
from morphowound.reference_state import ReferenceState


def planar_fe(shape: WoundShape, mesh_size: float) -> tuple[PlanarFE, ReferenceState]:
    """The model of ``shape`` (in the intact skin S1) on a mesh of edge ``mesh_size`` [mm]
    with the default parameters, and their reference state."""
    p = mw.parameters()
    ref = mw.solve_reference_state(p)
    pm = build_mesh(shape, ref.B0, mesh_size, stretch=ref.stretch)
    fe = PlanarFE(pm, Constitutive(material_from_parameters(p)),
                  growth_from_parameters(p, ref.T_res), q=p.q, f=p.f, T_res=ref.T_res,
                  eta=p.eta, lambda_1=ref.lambda_1)
    return fe, ref
