"""The paper's four scenes (section 3.1): one terrain and sensor pose, a person at three places.

========== ============================================ ===================
name       what                                         person XY (m)
========== ============================================ ===================
none       no obstacle                                  -
close-front person 2.94 m in front of the sensor         (0.05, 2.94)
close-side person 3.94 m away, to the right             (3.49, 1.83)
far        person 7.26 m in front                       (-0.14, 7.26)
========== ============================================ ===================
"""

from __future__ import annotations

from dataclasses import dataclass

from fuzzyterrain.simulate.obstacles import Obstacle, Person, Rock, TreeTrunk

__all__ = ["Scene", "get_scene", "list_scenes"]


@dataclass(frozen=True, slots=True, kw_only=True)
class Scene:
    """A named set of obstacles placed on the shared terrain.

    Parameters
    ----------
    name : str
        Short identifier (used on the command line).
    description : str
        One line for listings.
    obstacles : tuple of Obstacle
        The obstacles (usually with ``base_z_m=None``, i.e. standing on the terrain).
    """

    name: str
    description: str = ""
    obstacles: tuple[Obstacle, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            msg = f"Scene.name must be a non-empty str, got {self.name!r}."
            raise ValueError(msg)
        obstacles = tuple(self.obstacles)
        for ob in obstacles:
            if not isinstance(ob, Person | Rock | TreeTrunk):
                msg = f"Scene.obstacles must hold Person, Rock or TreeTrunk values, got {ob!r}."
                raise TypeError(msg)
        object.__setattr__(self, "obstacles", obstacles)


_SCENES: dict[str, Scene] = {
    s.name: s
    for s in (
        Scene(name="none", description="natural terrain without obstacles"),
        Scene(
            name="close-front",
            description="person at 2.94 m in front, XY (0.05, 2.94) m",
            obstacles=(Person(x_m=0.05, y_m=2.94),),
        ),
        Scene(
            name="close-side",
            description="person at 3.94 m to the side, XY (3.49, 1.83) m",
            obstacles=(Person(x_m=3.49, y_m=1.83),),
        ),
        Scene(
            name="far",
            description="person at 7.26 m in front, XY (-0.14, 7.26) m",
            obstacles=(Person(x_m=-0.14, y_m=7.26),),
        ),
    )
}


def list_scenes() -> tuple[str, ...]:
    """Names of the built-in scenes, in the paper's order: none, close-front, close-side, far."""
    return tuple(_SCENES)


def get_scene(name: str) -> Scene:
    """The built-in scene called ``name``.

    Raises
    ------
    ValueError
        If there is no such scene (the message lists the valid names).
    """
    try:
        return _SCENES[name]
    except (KeyError, TypeError):
        msg = f"unknown scene {name!r}. Must be one of: {list(_SCENES)}."
        raise ValueError(msg) from None
