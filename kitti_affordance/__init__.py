"""kitti_affordance: DeepDriving-style direct perception of driving affordances on KITTI.

Subpackages: ``kitti`` (the KITTI format and its frames), ``sim`` (the bundled highway
simulator), ``models`` (ConvNets), ``baselines`` (detector + ground projection), ``eval``
(the one scorer of SPEC §3), ``viz`` (pictures).
"""

__version__ = "0.1.0"
