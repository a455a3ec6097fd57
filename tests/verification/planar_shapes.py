"""A wound shape turned by 90 degrees, for the rotation checks of the planar model
(tests/verification/test_planar_model.py and test_planar_join_model.py)."""

from __future__ import annotations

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
