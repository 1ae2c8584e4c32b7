"""The fuzzy elevation map: elevation ``H``, reliability ``V``, the masked elevation and any extra
layers (see :mod:`fuzzyterrain.mapping.layers`), in a declared frame."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzyterrain._checks import integer, real
from fuzzyterrain._coordinates import xy_arrays
from fuzzyterrain._limits import DEFAULT_V_MIN
from fuzzyterrain.fuzzy.partition import UnevenPartition
from fuzzyterrain.fuzzy.sugeno import CellLocation, SugenoSurface, locate_cells
from fuzzyterrain.mapping.frame import MapFrame
from fuzzyterrain.mapping.layers import FunctionLayer, Layer, SurfaceLayer, check_layer_name

__all__ = ["DEFAULT_V_MIN", "FuzzyElevationMap"]


@dataclass(frozen=True, slots=True, eq=False)
class FuzzyElevationMap:
    """A fitted fuzzy elevation map ``z = H(x, y)`` with reliability mask ``v = V(x, y)``.

    Parameters
    ----------
    elevation_surface : SugenoSurface
        ``H``; consequents in metres.
    reliability_surface : SugenoSurface
        ``V``; consequents in ``[0, 1]``, on ``H``'s partition (the paper's ``V``) or on its own
        over the same universe (the seen ``V``, see :mod:`~fuzzyterrain.mapping.reliability`).
    v_min : float, default 0.1
        ``H`` is reported by :meth:`masked_elevation` where ``V >= v_min``.
    training_points : int
        Number of training points inside the universe (metadata).
    cell_m : float
        Occupancy cell size used for ``V`` (metadata).
    elevation_limits_m : (float, float), optional
        Plausible elevations ``(low, high)``: :meth:`masked_elevation` also hides ``H`` outside
        them. :func:`~fuzzyterrain.mapping.pipeline.build_map` sets them to the training
        elevations widened by 10 % of their span (at least 0.1 m) on both sides, which hides the
        wild extrapolation of rules that only a few points touch (an exact but ill-posed
        least-squares solution).
        ``None``: no limit.
    extra_layers : tuple of SurfaceLayer or FunctionLayer, optional
        Layers after ``"elevation_m"`` and ``"reliability"`` (distinct names; surfaces on the same
        partition); see :meth:`with_layer`.
    frame : MapFrame, optional
        The map's frame; default: the paper's axes with the origin at the scanner.
    """

    elevation_surface: SugenoSurface
    reliability_surface: SugenoSurface
    v_min: float = DEFAULT_V_MIN
    training_points: int = 0
    cell_m: float = 0.1
    elevation_limits_m: tuple[float, float] | None = None
    extra_layers: tuple[Layer, ...] = ()
    frame: MapFrame = field(default_factory=MapFrame)

    def __post_init__(self) -> None:
        for name in ("elevation_surface", "reliability_surface"):
            if not isinstance(getattr(self, name), SugenoSurface):
                msg = f"{name} must be a SugenoSurface, got {type(getattr(self, name)).__name__}."
                raise TypeError(msg)
        h_box = self.elevation_surface.partition.bounds_m
        v_box = self.reliability_surface.partition.bounds_m
        if h_box != v_box:
            msg = (
                "elevation and reliability surfaces must span one universe, got "
                f"{h_box} and {v_box}."
            )
            raise ValueError(msg)
        self._check_extra_layers()
        if not isinstance(self.frame, MapFrame):
            msg = f"frame must be a MapFrame, got {type(self.frame).__name__}."
            raise TypeError(msg)
        a = self.reliability_surface.consequents
        if a.min() < 0 or a.max() > 1:
            msg = f"reliability consequents must lie in [0, 1], got [{a.min():g}, {a.max():g}]."
            raise ValueError(msg)
        object.__setattr__(self, "v_min", real("v_min", self.v_min, lo=0.0, hi=1.0))
        object.__setattr__(self, "cell_m", real("cell_m", self.cell_m, lo=0.0, lo_open=True))
        object.__setattr__(
            self, "training_points", integer("training_points", self.training_points, lo=0)
        )
        if self.elevation_limits_m is not None:
            limits = self.elevation_limits_m
            if not isinstance(limits, tuple | list) or len(limits) != 2:
                msg = f"elevation_limits_m must be (low, high), got {limits!r}."
                raise ValueError(msg)
            low = real("elevation_limits_m[0]", limits[0])
            high = real(f"elevation_limits_m[1] (> {low:g})", limits[1], lo=low, lo_open=True)
            object.__setattr__(self, "elevation_limits_m", (low, high))

    def _check_extra_layers(self) -> None:
        if not isinstance(self.extra_layers, tuple):
            msg = f"extra_layers must be a tuple of layers, got {type(self.extra_layers).__name__}."
            raise TypeError(msg)
        names = set()
        for layer in self.extra_layers:
            if not isinstance(layer, SurfaceLayer | FunctionLayer):
                msg = f"extra layers must be SurfaceLayer or FunctionLayer, got {layer!r}."
                raise TypeError(msg)
            check_layer_name(layer.name)
            if layer.name in names:
                msg = f"layer names must be distinct, got {layer.name!r} twice."
                raise ValueError(msg)
            names.add(layer.name)
            if isinstance(layer, SurfaceLayer) and not self.partition.same_peaks(
                layer.surface.partition
            ):
                msg = f"layer {layer.name!r} must be on the partition of the map."
                raise ValueError(msg)

    @property
    def layers(self) -> Mapping[str, Layer]:
        """All layers by name, in order: ``"elevation_m"``, ``"reliability"``, the extra ones."""
        main = (
            SurfaceLayer("elevation_m", self.elevation_surface, "m", "fuzzy elevation H"),
            SurfaceLayer("reliability", self.reliability_surface, "", "reliability V in [0, 1]"),
        )
        return MappingProxyType({layer.name: layer for layer in (*main, *self.extra_layers)})

    def with_layer(
        self,
        name: str,
        values: SugenoSurface | Callable[[NDArray[np.float64], NDArray[np.float64]], ArrayLike],
        *,
        unit: str,
        description: str = "",
    ) -> FuzzyElevationMap:
        """This map with one more layer (after the others).

        Parameters
        ----------
        name : str
            A new name (see :func:`~fuzzyterrain.mapping.layers.check_layer_name`).
        values : SugenoSurface or callable ``(x, y) -> values``
            A surface on this map's partition (a :class:`SurfaceLayer`, saved in ``map.json``) or
            a function evaluated where the map is sampled (a :class:`FunctionLayer`).
        unit : str
            Unit of the values (``"m"``, ``"deg"``, ``""``).
        description : str
            One line, for file metadata.

        Raises
        ------
        TypeError, ValueError
            For a bad or taken name, a surface on another partition, a bad unit.
        """
        layer: Layer = (
            SurfaceLayer(name, values, unit, description)
            if isinstance(values, SugenoSurface)
            else FunctionLayer(name, values, unit, description)
        )
        return replace(self, extra_layers=(*self.extra_layers, layer))

    def with_frame(self, frame: MapFrame) -> FuzzyElevationMap:
        """This map in ``frame`` (the same values; only the record of the frame changes)."""
        return replace(self, frame=frame)

    def sample(self, x: ArrayLike, y: ArrayLike) -> dict[str, NDArray[np.float64]]:
        """Every layer at ``(x, y)`` and ``"masked_elevation_m"`` after ``"reliability"``
        (broadcast shape; surfaces share one membership evaluation)."""
        xx, yy = xy_arrays(x, y)
        loc = locate_cells(self.partition, xx, yy)
        z = self.elevation_surface.at_cells(loc).reshape(xx.shape)
        v = self._reliability_at(loc, xx, yy)
        out = {"elevation_m": z, "reliability": v}
        out["masked_elevation_m"] = np.where(self.trusted(z, v), z, np.nan)
        for layer in self.extra_layers:
            if isinstance(layer, SurfaceLayer):
                out[layer.name] = layer.surface.at_cells(loc).reshape(xx.shape)
            else:
                out[layer.name] = layer(xx, yy)
        return out

    def trusted(self, z: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.bool_]:
        """Where ``H = z`` may be used: ``V = v >= v_min`` and ``z`` within the elevation limits
        (``z`` and ``v``: elevations and reliabilities of one broadcast shape)."""
        z, v = xy_arrays(z, v, names=("z", "v"))
        ok = v >= self.v_min
        if self.elevation_limits_m is not None:
            low, high = self.elevation_limits_m
            ok &= (z >= low) & (z <= high)
        return np.asarray(ok)

    @property
    def partition(self) -> UnevenPartition:
        """The shared rule structure."""
        return self.elevation_surface.partition

    @property
    def n_parameters(self) -> int:
        """Parameters of ``H`` as the paper counts them (one per rule and one per MF)."""
        return self.partition.n_parameters

    def elevation(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """``H(x, y)`` in metres (broadcast shape; NaN outside the universe)."""
        return self.elevation_surface(x, y)

    def reliability(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """``V(x, y)`` in ``[0, 1]`` (broadcast shape; NaN outside the universe)."""
        return np.asarray(np.clip(self.reliability_surface(x, y), 0.0, 1.0))  # 0-d stays an array

    def elevation_std(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """The standard deviation of the ground about ``H`` at ``(x, y)``, metres: the layer
        ``"elevation_std_m"`` (broadcast shape; NaN outside the universe). It is the error of
        predicting a ground return, ``σ(x, y) · sqrt(1 + q(x, y))``: the local residual scale
        with the posterior variance of ``H`` (``q``, at unit noise) on top
        (:func:`~fuzzyterrain.mapping.ground_layers.with_ground_layers`); compare it with the
        ground's errors, not with ``H``'s alone.

        Raises
        ------
        LookupError
            If the map has no such layer: only the robust ground fit (the default
            ``MapConfig``, :func:`~fuzzyterrain.mapping.ground_layers.with_ground_layers`) gives
            it, not ``MapConfig.paper()`` nor a map read back from ``map.json``.
        """
        layer = self.layers.get("elevation_std_m")
        if layer is None:
            msg = (
                "this map has no layer 'elevation_std_m' (only the robust ground fit, "
                "train='robust', gives it; map.json does not keep it), got layers "
                f"{list(self.layers)}."
            )
            raise LookupError(msg)
        return layer(x, y)

    def elevation_and_reliability(
        self, x: ArrayLike, y: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(H(x, y), V(x, y))`` sharing one membership evaluation (broadcast shape)."""
        xx, yy = xy_arrays(x, y)
        loc = locate_cells(self.partition, xx, yy)
        z = self.elevation_surface.at_cells(loc).reshape(xx.shape)
        return z, self._reliability_at(loc, xx, yy)

    def _reliability_at(
        self, loc: CellLocation, x: NDArray[np.float64], y: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """``V`` at broadcast ``(x, y)`` located in ``H``'s partition as ``loc``."""
        surface = self.reliability_surface
        if not self.partition.same_peaks(surface.partition):
            loc = locate_cells(surface.partition, x, y)
        return np.clip(surface.at_cells(loc), 0.0, 1.0).reshape(x.shape)

    def masked_elevation(self, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """``H(x, y)`` where :meth:`trusted`, NaN elsewhere and outside the universe."""
        z, v = self.elevation_and_reliability(x, y)
        z[~self.trusted(z, v)] = np.nan
        return z

    def gradient(
        self, x: ArrayLike, y: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Analytic ``(∂H/∂x, ∂H/∂y)`` (dimensionless slopes; NaN outside the universe)."""
        return self.elevation_surface.gradient(x, y)
