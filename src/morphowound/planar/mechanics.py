r"""Constitutive evaluation of the planar model at the quadrature points.

The dermis is a sheet in generalized plane strain: F = diag(F_p, lambda) with F_p the
2x2 in-plane gradient and lambda the uniform axial stretch relative to S0. Growth is
G = diag(G_p, gamma_z), G_p = gamma_r e_R e_R^T + gamma_theta e_T e_T^T in a local
orthonormal frame (e_R, e_T) fixed in S0, and the elastic part A = F G^{-1} is
incompressible (det A = 1, paper Eqs 5-6). The weak form comes from the Lagrangian
(per unit reference volume)

.. math:: \mathcal L = \det G\,[\,W(A) - p\,(\det A - 1)\,]

so that the first Piola stress and the constraint are

.. math:: P = (g\,\tau - p\,J)\,F^{-T},\qquad J - g = 0,

with g = det G, J = det F and tau = 2 W_1 B + 2 W_2 (I_1 B - B^2) (B = A A^T): the
Kirchhoff-like stress of the law, whose principal values are the alpha_i W_{alpha_i}
of paper Eq 9 (:mod:`morphowound.materials`). At J = g the Cauchy stress is
T = tau - p I.

W(I1, I2) is the law's own formula (:class:`~morphowound.materials.InvariantEnergy`),
evaluated symbolically once with SymPy and differentiated there; the derivatives are
compiled to NumPy functions that also accept complex numbers, so the consistent tangent
of P with respect to (F_p, lambda, p) is taken by the complex step (exact to round-off,
no re-typed formula).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError
from ..materials import InvariantEnergy, StrainEnergy

__all__ = ["Constitutive", "invariant_derivatives_numpy"]

Array = npt.NDArray[Any]
_H = 1e-30  # complex step


@lru_cache(maxsize=32)
def invariant_derivatives_numpy(material: StrainEnergy) -> Any:
    """(W_1, W_2)(I1, I2) [MPa] of ``material`` as one NumPy function (complex-safe),
    differentiated symbolically from the law's ``W``."""
    if not isinstance(material, InvariantEnergy):
        raise ParameterError(
            f"material {type(material).__name__} is not an energy of the invariants W(I1, I2); "
            "the planar model takes the laws of morphowound.materials.InvariantEnergy",
            name="material", value=type(material).__name__, valid="an InvariantEnergy law")
    import sympy as sp

    i1, i2 = sp.Symbol("I1", positive=True), sp.Symbol("I2", positive=True)
    w = sp.sympify(material.W(i1, i2))
    fn = sp.lambdify((i1, i2), [sp.diff(w, i1), sp.diff(w, i2)], "numpy")

    def derivs(I1: Array, I2: Array) -> tuple[Array, Array]:
        w1, w2 = fn(I1, I2)
        return w1 + 0 * I1, w2 + 0 * I1

    return derivs


class Constitutive:
    """Stress and tangent of the law at quadrature points.

    ``material``: an :class:`~morphowound.materials.InvariantEnergy`.
    """

    def __init__(self, material: StrainEnergy, stabilisation: float = 10.0) -> None:
        self.material = material
        self.dW = invariant_derivatives_numpy(material)
        w1, w2 = self.dW(np.array(3.0), np.array(3.0))
        #: small-strain shear modulus 2 (W1 + W2) at the undeformed state [MPa]
        self.mu0 = float(2.0 * (w1 + w2))
        #: kappa [MPa] of the term g kappa/2 (det A - 1)^2 added to the Lagrangian: zero on
        #: every incompressible state (so the model is unchanged), it controls the
        #: discrete modes in which det A departs from 1 between the P1 pressure nodes
        self.kappa = stabilisation * self.mu0

    def kirchhoff(self, A11: Array, A12: Array, A21: Array, A22: Array, Azz: Array
                  ) -> tuple[Array, Array, Array, Array]:
        """tau = 2 W1 B + 2 W2 (I1 B - B^2) [MPa] for elastic A (plane block and zz):
        returns (tau11, tau12, tau22, tauzz)."""
        B11 = A11 * A11 + A12 * A12
        B12 = A11 * A21 + A12 * A22
        B22 = A21 * A21 + A22 * A22
        Bzz = Azz * Azz
        I1 = B11 + B22 + Bzz
        trb2 = B11 * B11 + 2 * B12 * B12 + B22 * B22 + Bzz * Bzz
        I2 = 0.5 * (I1 * I1 - trb2)
        w1, w2 = self.dW(I1, I2)
        c1, c2 = 2 * w1 + 2 * w2 * I1, 2 * w2
        t11 = c1 * B11 - c2 * (B11 * B11 + B12 * B12)
        t12 = c1 * B12 - c2 * B12 * (B11 + B22)
        t22 = c1 * B22 - c2 * (B12 * B12 + B22 * B22)
        tzz = c1 * Bzz - c2 * Bzz * Bzz
        return t11, t12, t22, tzz

    def piola(self, F: Array, lam: Any, p: Array, Gi: Array, gz: Array, g: Array
              ) -> tuple[Array, Array, Array]:
        """First Piola stress and J.

        ``F`` (2, 2, ...) in-plane gradient, ``lam`` axial stretch, ``p`` pressure [MPa],
        ``Gi`` (2, 2, ...) inverse in-plane growth, ``gz`` axial growth, ``g`` = det G.
        Returns P_p (2, 2, ...) [MPa], P_zz [MPa], J [-].
        """
        A = np.einsum("ik...,kj...->ij...", F, Gi)
        azz = lam / gz
        t11, t12, t22, tzz = self.kirchhoff(A[0, 0], A[0, 1], A[1, 0], A[1, 1], azz)
        det2 = F[0, 0] * F[1, 1] - F[0, 1] * F[1, 0]
        J = det2 * lam
        pj = (p - self.kappa * (J / g - 1.0)) * J
        s11, s12, s22, szz = g * t11 - pj, g * t12, g * t22 - pj, g * tzz - pj
        # F^{-T} = [[F22, -F21], [-F12, F11]] / det2
        i11, i12, i21, i22 = F[1, 1] / det2, -F[1, 0] / det2, -F[0, 1] / det2, F[0, 0] / det2
        P = np.stack([np.stack([s11 * i11 + s12 * i21, s11 * i12 + s12 * i22]),
                      np.stack([s12 * i11 + s22 * i21, s12 * i12 + s22 * i22])])
        return P, szz / lam, J

    def tangent(self, F: Array, lam: Any, p: Array, Gi: Array, gz: Array, g: Array
                ) -> tuple[Array, Array, Array, Array, Array, Array]:
        """P, P_zz, J and their derivatives by the complex step.

        Returns (P, Pzz, J, dP, dPzz, dJ): dP (2, 2, 6, ...) with the last-but-one axis
        the inputs (F11, F12, F21, F22, lambda, p); dPzz and dJ (6, ...).
        """
        P, Pzz, J = self.piola(F, lam, p, Gi, gz, g)
        shape = P.shape[2:]
        dP = np.empty((2, 2, 6, *shape))
        dPzz = np.empty((6, *shape))
        dJ = np.empty((6, *shape))
        Fc = F.astype(complex)
        for k in range(6):
            Fk, lk, pk = Fc.copy(), lam + 0j, p + 0j
            if k < 4:
                Fk[k // 2, k % 2] += 1j * _H
            elif k == 4:
                lk = lk + 1j * _H
            else:
                pk = pk + 1j * _H
            Pc, Pzc, Jc = self.piola(Fk, lk, pk, Gi, gz, g)
            dP[:, :, k] = Pc.imag / _H
            dPzz[k] = Pzc.imag / _H
            dJ[k] = Jc.imag / _H
        return P, Pzz, J, dP, dPzz, dJ
