"""Modal analysis of the linearized model at the mean mesh stiffness.

For the symmetric balances (``classical``, ``pin_compliant``) the undamped problem
``K v = omega^2 M v`` is a symmetric-definite generalized eigenproblem. The ``paper`` balance
is not symmetric; its eigenvalues ``omega^2`` may be complex (flutter), and the frequencies
reported are ``sqrt(|omega^2|)`` with the largest growth rate of the damped system beside them.
The translational-torsional model with its rotating-frame terms (``gyroscopic``) adds the
Coriolis matrix ``Omega_c G`` to the damping: its undamped modes are then those of the
gyroscopic system ``M q'' + Omega_c G q' + K q = 0`` (purely imaginary state eigenvalues
``+-i omega``; complex mode shapes, reported by their real part after turning each so that
its largest entry is real).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .dynamics import PlanetaryModel

__all__ = ["ModalAnalysis", "modal_analysis"]

_RIGID_TOLERANCE = 1e-6


@dataclass(frozen=True)
class ModalAnalysis:
    """Natural frequencies and mode shapes.

    Attributes
    ----------
    natural_frequencies_hz : ndarray
        Undamped natural frequencies, ascending [Hz]; rigid-body modes are exactly 0.
    mode_shapes : ndarray (n, n)
        Columns are mode shapes in the model's coordinates, each scaled to unit max modulus.
    dofs : tuple of str
        Coordinate names (rows of ``mode_shapes``).
    eigenvalues : ndarray
        Undamped ``omega^2`` [rad^2/s^2] (complex for flutter of the paper's balance).
    damped_growth_rate : float
        Largest real part of the damped system's eigenvalues [1/s]; positive means the
        constant-stiffness system is unstable.
    """

    natural_frequencies_hz: np.ndarray
    mode_shapes: np.ndarray
    dofs: tuple[str, ...]
    eigenvalues: np.ndarray
    damped_growth_rate: float

    @property
    def flutter(self) -> bool:
        """True when an undamped eigenvalue is complex (non-symmetric equations)."""
        scale = np.max(np.abs(self.eigenvalues))
        return bool(np.any(np.abs(self.eigenvalues.imag) > 1e-9 * scale))


def modal_analysis(model: PlanetaryModel, mesh_damping_ratio: float | None = None) -> ModalAnalysis:
    """Natural frequencies and mode shapes at the mean mesh stiffness.

    Parameters
    ----------
    model : PlanetaryModel
        The model.
    mesh_damping_ratio : float, optional
        xi_m for the damped growth rate (default: the scenario's).
    """
    b = model.balance
    k = model.mean_stiffness_matrix()
    m = b.mass
    n = b.size
    m_inv = np.linalg.inv(m)
    coriolis = np.zeros((n, n)) if b.gyroscopic is None else model.carrier_speed * b.gyroscopic
    if b.gyroscopic is not None:
        freqs, vec = _gyroscopic_modes(m_inv, k, coriolis)
        eig = (2.0 * np.pi * freqs) ** 2 + 0j
    elif b.symmetric:
        eig, vec = scipy.linalg.eigh(k, m)
        eig = eig.astype(complex)
    else:
        eig, vec = scipy.linalg.eig(k, m)
    if b.gyroscopic is None:
        order = np.argsort(np.abs(eig))
        eig, vec = eig[order], vec[:, order]
        scale = max(float(np.max(np.abs(eig))), 1e-300)
        eig = np.where(np.abs(eig) < _RIGID_TOLERANCE * scale, 0.0, eig)
        freqs = np.sqrt(np.abs(eig)) / (2.0 * np.pi)
    norms = np.max(np.abs(vec), axis=0)
    vec = vec / np.where(norms > 0, norms, 1.0)
    xi = model.params.damping.mesh if mesh_damping_ratio is None else mesh_damping_ratio
    c = b.damping + b.mesh_damping_matrix(xi) + coriolis
    state = np.block([[np.zeros((n, n)), np.eye(n)], [-m_inv @ k, -m_inv @ c]])
    growth = float(np.max(np.linalg.eigvals(state).real))
    return ModalAnalysis(freqs, vec, b.dofs, eig, growth)


def _gyroscopic_modes(m_inv, k, coriolis):
    """Frequencies [Hz] and real mode shapes of ``M q'' + G q' + K q = 0`` (G skew)."""
    n = k.shape[0]
    state = np.block([[np.zeros((n, n)), np.eye(n)], [-m_inv @ k, -m_inv @ coriolis]])
    lam, vec = np.linalg.eig(state)
    upper = lam.imag > 0  # one of each +-i omega pair (rigid-body modes: both 0)
    rigid = np.abs(lam) < np.sqrt(_RIGID_TOLERANCE) * np.max(np.abs(lam))
    pick = np.flatnonzero(upper & ~rigid)
    zeros = np.flatnonzero(rigid)[: n - pick.size]
    chosen = np.concatenate([zeros, pick])
    freqs = np.where(np.isin(chosen, zeros), 0.0, np.abs(lam[chosen].imag)) / (2.0 * np.pi)
    shapes = vec[:n, chosen]
    turn = shapes[np.argmax(np.abs(shapes), axis=0), np.arange(chosen.size)]
    shapes = (shapes / np.where(turn != 0, turn / np.abs(turn), 1.0)).real
    order = np.argsort(freqs)
    return freqs[order], shapes[:, order]
