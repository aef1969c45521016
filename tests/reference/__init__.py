"""Independent reference implementations used to test pushsense.

Nothing here imports pushsense.  The formulations are deliberately different
from the seed paper's closed forms (eqs 7-10 and the polar closed form of
(18)):

* :mod:`reference.friction` -- adaptive two-dimensional Gauss quadrature of
  the support-friction integrals I1, I2 (brute force, ~1e-14).
* :mod:`reference.fastfriction` -- cheaper fixed rules for the simulator,
  checked against the brute force.
* :mod:`reference.geometry` -- shapes, support functions, contact set-up.
* :mod:`reference.simulator` -- Newton-Euler with a Lagrange multiplier on a
  support-function gap constraint, integrated by scipy's DOP853.
* :mod:`reference.contact_friction` -- the same with Coulomb friction at the
  finger contact: a no-slip multiplier while rolling, T = +-mu_c N while
  sliding, mode changes as solve_ivp events.
* :mod:`reference.handover` -- pushes through hand-overs: gap constraints of
  corners (material points in world coordinates) and edges on the finger,
  the active set switched by events, plastic impacts.
"""
