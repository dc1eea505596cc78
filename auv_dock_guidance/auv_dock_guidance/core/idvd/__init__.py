"""Inverse Dynamics in the Virtual Domain (IDVD), thesis chapter 5, as a package.

``from auv_dock_guidance.core.idvd import IdvdGenerator, IdvdSettings`` is the public entry; the
implementation lives in :mod:`.generator`.
"""

from .generator import (
    BasisName,
    IdvdGenerator,
    IdvdSettings,
    SolverName,
    basis_matrix,
    boundary_matrix,
    jerk_orientation,
    speed_factor_kappa,
    virtual_arc_of_time,
)

__all__ = ["BasisName", "IdvdGenerator", "IdvdSettings", "SolverName", "basis_matrix",
           "boundary_matrix", "jerk_orientation", "speed_factor_kappa", "virtual_arc_of_time"]
