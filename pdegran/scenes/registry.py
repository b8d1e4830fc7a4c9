"""The registry of scenes: every scene by its name, for the API and the command line."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .base import SceneBase

_SCENES: dict[str, SceneBase] = {}


def register_scene(scene: SceneBase, *, replace: bool = False) -> SceneBase:
    """Add `scene` to the registry, so :func:`get_scene` and the CLI find it.

    Args:
        scene (:class:`SceneBase`): The preset
        replace (bool): Whether an existing scene of that name may be replaced

    Returns:
        :class:`SceneBase`: the scene
    """
    if scene.name in _SCENES and not replace:
        msg = f"A scene named {scene.name!r} exists; pass replace=True to replace it"
        raise ValueError(msg)
    _SCENES[scene.name] = scene
    return scene


def get_scene(name: str) -> SceneBase:
    """The registered scene called `name`."""
    try:
        return _SCENES[name]
    except KeyError:
        msg = f"Unknown scene {name!r}; registered scenes: {', '.join(sorted(_SCENES))}"
        raise ValueError(msg) from None


def registered_scenes() -> dict[str, SceneBase]:
    """All registered scenes by name."""
    return dict(_SCENES)


__all__ = ["get_scene", "register_scene", "registered_scenes"]
