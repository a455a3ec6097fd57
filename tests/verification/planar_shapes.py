"""A wound shape turned by 90 degrees, for the rotation checks of the planar model
(tests/verification/test_planar_model.py and test_planar_join_model.py)."""

from __future__ import annotations

from typing import Any

import numpy as np

from morphowound.planar.geometry import WoundShape


class Rotated(WoundShape):
    """A shape turned by 90 degrees (for the growth frame of a rotated mesh)."""

    def __init__(self, inner: WoundShape) -> None:
        self.inner = inner

    def nearest(self, X):  # type: ignore[no-untyped-def]
        q, n = self.inner.nearest(np.stack([X[1], -X[0]]))
        return np.stack([-q[1], q[0]]), np.stack([-n[1], n[0]])

    def quadrant_angles(self, n):  # type: ignore[no-untyped-def]
        raise NotImplementedError

    def points(self, theta):  # type: ignore[no-untyped-def]
        raise NotImplementedError

    area = property(lambda self: self.inner.area)
    half_extents = property(lambda self: self.inner.half_extents[::-1])

    def scaled(self, factor):  # type: ignore[no-untyped-def]
        raise NotImplementedError

    def spec(self) -> str:
        return "rotated " + self.inner.spec()


def ellipse_disc_and_rotated(ref: Any, mesh_size: float) -> tuple[Any, Any]:
    """The whole-disc mesh of the ellipse 4 x 2 for the reference state ``ref`` and the
    same mesh turned by 90 degrees (its nodes rotated, its shape :class:`Rotated`)."""
    from dataclasses import replace

    from morphowound.planar.geometry import Ellipse, build_mesh

    full = build_mesh(Ellipse(4.0, 2.0), ref.B0, mesh_size, quarter=False, stretch=ref.stretch)
    m = full.mesh
    rot = replace(m, doflocs=np.ascontiguousarray(np.stack([-m.doflocs[1], m.doflocs[0]])))
    return full, replace(full, mesh=rot, wound_shape=Rotated(full.wound_shape))
