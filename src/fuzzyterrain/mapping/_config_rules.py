"""The rules between the fields of :class:`~fuzzyterrain.mapping.config.MapConfig` (each field
alone is checked by its constraint): options that need another, exclude each other, or must fit
a fixed box."""

from __future__ import annotations

from typing import Protocol

__all__ = ["check_combinations"]


class _Fields(Protocol):
    """The fields of ``MapConfig`` the rules read (no import of it: it imports this module)."""

    @property
    def k(self) -> int: ...
    @property
    def r(self) -> float: ...
    @property
    def universe(self) -> str: ...
    @property
    def u_max_m(self) -> float | None: ...
    @property
    def cell_m(self) -> float | None: ...
    @property
    def structure(self) -> str: ...
    @property
    def max_parameters(self) -> int | None: ...
    @property
    def target_rmse_m(self) -> float | None: ...


def check_combinations(config: _Fields) -> None:
    """Raise ``ValueError`` for fields that contradict each other: ``max_parameters`` or
    ``target_rmse_m`` without ``structure="auto"`` or together, ``u_max_m`` with an extent
    universe, an occupancy cell that does not fit a fixed front box."""
    from fuzzyterrain.fuzzy.partition import UnevenPartition
    from fuzzyterrain.mapping.reliability import check_cell_m

    given = [
        name
        for name, value in (
            ("max_parameters", config.max_parameters),
            ("target_rmse_m", config.target_rmse_m),
        )
        if value is not None
    ]
    if config.structure == "fixed" and given:
        msg = (
            f"MapConfig.{given[0]} needs structure='auto' (the fixed structure has "
            f"(2k+1) x (k+1) MFs), got structure='fixed' with {given[0]}="
            f"{getattr(config, given[0])!r}."
        )
        raise ValueError(msg)
    if len(given) == 2:
        msg = (
            "MapConfig.max_parameters and MapConfig.target_rmse_m exclude each other (a "
            f"budget or a target), got {config.max_parameters!r} and {config.target_rmse_m!r}."
        )
        raise ValueError(msg)
    if config.universe == "extent" and config.u_max_m is not None:
        msg = (
            "MapConfig.u_max_m is the half-width of a front or around box; "
            "universe='extent' takes the data's bounding box, got u_max_m="
            f"{config.u_max_m:g}."
        )
        raise ValueError(msg)
    u_max_m = 10.0 if config.u_max_m is None else config.u_max_m
    part = UnevenPartition.geometric(k=config.k, r=config.r, u_max_m=u_max_m)  # r with k
    if config.universe == "front" and config.u_max_m is not None and config.cell_m is not None:
        check_cell_m(part, config.cell_m)  # the cells of a fixed box
