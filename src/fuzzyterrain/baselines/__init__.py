"""Baselines of the paper: grid-max + first-order Gaussian ANFIS [23], QSlim mesh.

``pymeshlab`` (the ``mesh`` extra) is imported only when a QSlim mesh is built.
"""

from fuzzyterrain.baselines.anfis_first_order import FirstOrderAnfis, fit_first_order_anfis
from fuzzyterrain.baselines.planar_mesh import (
    FoldOverReport,
    TriangleLocator,
    xy_fold_overs,
    xy_signed_areas,
)
from fuzzyterrain.baselines.qslim import QSlimMesh, fit_qslim

__all__ = [
    "FirstOrderAnfis",
    "FoldOverReport",
    "QSlimMesh",
    "TriangleLocator",
    "fit_first_order_anfis",
    "fit_qslim",
    "xy_fold_overs",
    "xy_signed_areas",
]
