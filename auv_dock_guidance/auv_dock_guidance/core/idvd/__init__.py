"""Inverse Dynamics in the Virtual Domain (IDVD), thesis chapter 5.

The path is a polynomial-plus-trigonometric reference function of the scaled virtual arc
tau_bar = tau / tau_f in [0, 1] per coordinate, (5-25) (or (5-2)), whose coefficients follow from the
boundary conditions (5-3)-(5-6) and the free jerks at both ends, (5-29). A speed factor
lambda = dtau/dt (5-11) maps it to time, and inverse dynamics (5-20)-(5-22) give the states and the
thrusts. An NLP over a handful of parameters (tau_f and the jerks; u_f when it is free) minimises
the cost (5-23) subject to the bounds behind the penalties (5-24).

Modules, by concept (none imports a later one at run time):

* :mod:`.ops` -- the numpy and CasADi operations the formulas are written against;
* :mod:`.basis` -- reference functions (5-25)/(5-2), coefficients from the BCs (5-3)-(5-6) by
  (5-9)/(5-29), end jerks (Table 5.1);
* :mod:`.speed` -- speed factor and time map (5-11)-(5-15);
* :mod:`.inverse_dynamics` -- states and thrusts of a path (5-12), (5-20)-(5-22);
* :mod:`.checks` -- dense exchange checks of the bounds (3-42) and no-fly zones (3-43);
* :mod:`.nlp` -- the CasADi NLP, cost (5-23)/(4-9), penalty (5-24), its parameter vector;
* :mod:`.warm_start` -- a previous plan as the start of a re-plan (Fig. 5.29);
* :mod:`.generator` -- :class:`IdvdGenerator` and :class:`IdvdSettings`.

Choices where the thesis is silent or inconsistent are documented in README.md and in the module
that makes them (final velocity with the current: :mod:`.basis`; the smooth speed factor:
:mod:`.speed`; analytic time derivatives: :mod:`.inverse_dynamics`; quadrature and hard bounds:
:mod:`.nlp`; sagitta-inflated zone checks: :mod:`.checks`).
"""

from .basis import BasisName, basis_matrix, boundary_matrix, jerk_orientation
from .generator import IdvdGenerator, IdvdSettings
from .nlp import SolverName
from .speed import speed_factor_kappa, virtual_arc_of_time

__all__ = [
    "BasisName",
    "IdvdGenerator",
    "IdvdSettings",
    "SolverName",
    "basis_matrix",
    "boundary_matrix",
    "jerk_orientation",
    "speed_factor_kappa",
    "virtual_arc_of_time",
]
