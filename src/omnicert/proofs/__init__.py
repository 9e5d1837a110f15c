"""The exact proofs behind the word CERTIFIED, apart from the float searches that find them.

Every certificate an analysis reports, and every certificate file ``omnicert verify`` accepts,
is proved here in exact rational (and rigorous ball) arithmetic from the spec's decimals:

- :mod:`omnicert.proofs.velocity_set`: the set S of reference velocities a common P quantifies
  over is bounded, has the vertices it claims, and holds every reference velocity;
- :mod:`omnicert.proofs.common`: a common P decreases on every piece of S ⊕ [−b, b]ê3, Ω lies in
  the e23 interval and holds the initial error;
- :mod:`omnicert.proofs.periodic`: a periodic P(t) on a phase grid, with chord data rebuilt
  rigorously from the spec;
- :mod:`omnicert.proofs.closed_form`: a V2 certificate of the corrected closed-form test
  (conditions C0–C2, the region, the rate);
- :mod:`omnicert.proofs.requirements`: a proved claim meets every requirement a spec declares.

Nothing here imports a solver: these modules sit below :mod:`omnicert.analyses` and above
:mod:`omnicert.numeric.exact` (the import-layer contract in ``pyproject.toml``).
"""
