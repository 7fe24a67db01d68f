"""Finite elements and model reduction for the ``cms`` fidelity.

* :mod:`.model` — DOF maps, full models (:class:`FEModel`), reduced :class:`Superelement`\\ s, rigid
  links and grounded springs;
* :mod:`.beam` — shaft lines of Timoshenko beams with rigid disks;
* :mod:`.casing` — a solid gearbox housing on rubber pads (scikit-fem);
* :mod:`.reduction` — Guyan and Craig-Bampton reduction, interior-DOF recovery, MAC;
* :mod:`.matrices_io` — superelements from Matrix Market, ``.npz`` and ``.mat`` matrices;
* :mod:`.frf` — modal models of full structures, accelerances and force responses (Approach B);
* :mod:`.cache` — reduced models cached on disk, keyed by a hash of their settings.

The casing needs scikit-fem and is imported on its own (``from datagen.fe.casing import ...``).
"""
from .model import (
           COMPONENTS,
           DofMap,
           FEModel,
           Superelement,
           restrict,
           rigid_links,
           with_springs,
)
from .reduction import Reduction, craig_bampton, guyan, mac, reduce

__all__ = [
           "COMPONENTS",
           "DofMap",
           "FEModel",
           "Reduction",
           "Superelement",
           "craig_bampton",
           "guyan",
           "mac",
           "reduce",
           "restrict",
           "rigid_links",
           "with_springs",
]
