"""The base of the second stage's methods: a registry by name and checked options."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Iterable, Mapping
from typing import Any, ClassVar

import numpy as np

from ....core.validation import OptionCheck, check_dtype


class DiffusionMethod(ABC):
    """How the second stage solves the diffusion equation over one map step (base).

    The equation is :math:`\\partial_t \\sigma = D \\nabla^2 \\sigma` over the time
    :math:`t_d`.

    Subclasses register under their :attr:`name` (as py-pde's solvers do), declare
    their keyword options in :attr:`option_checks` with defaults in
    :attr:`default_options`, and update a density in place when called. They keep the
    density's data type (float64 or float32).
    """

    name: ClassVar[str] = ""
    """str: the name of the method, the value of ``diffusion_method``"""
    default_options: ClassVar[dict[str, Any]] = {}
    """dict: the method's options and their defaults"""
    option_checks: ClassVar[dict[str, OptionCheck]] = {}
    """dict: for each option a function ``check(value, name) -> value``"""
    uses_steps: ClassVar[bool] = False
    """bool: whether the method takes `diffusion_steps` substeps"""
    in_container: ClassVar[bool] = False
    """bool: whether the method can diffuse in a container (no flux to cells outside)"""

    _methods: ClassVar[dict[str, type[DiffusionMethod]]] = {}

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if cls.name:
            DiffusionMethod._methods[cls.name] = cls

    def __init__(
        self,
        shape: tuple[int, int],
        dx: float,
        diffusion: float,
        *,
        steps: int | None = None,
        options: Mapping[str, Any] | None = None,
        dtype: Any = np.float64,
        periodic: tuple[bool, bool] = (True, True),
        inside: np.ndarray | None = None,
    ):
        """
        Args:
            shape (tuple): Number of grid points (ny, nx)
            dx (float): Grid spacing (the same on both axes)
            diffusion (float): The product D t_d (>= 0)
            steps (int, optional): Number of substeps of one map step, for the
                methods that take substeps
            options (dict, optional): The method's options (see
                :attr:`default_options`)
            dtype: Data type of the densities, float64 or float32
            periodic (tuple): Whether each axis is periodic; an axis that is not has
                walls at both ends, through which no grains flow
            inside (:class:`~numpy.ndarray`, optional): The container, a boolean
                mask of `shape` (True = inside): no flux to the cells outside
        """
        self.shape = tuple(shape)
        self.dx = dx
        self.diffusion = diffusion
        self.steps = steps
        self.options = self.check_options(options or {})
        self.dtype = check_dtype(dtype)
        self.periodic = tuple(bool(wraps) for wraps in periodic)
        self.inside = inside
        self.check_domain()

    def kernel_args(self) -> tuple | None:
        """The arrays with which the map's compiled loop over steps diffuses, as
        ``diffuse_spectral`` takes them; None where the method runs in Python."""
        return None

    @property
    def walls(self) -> bool:
        """bool: whether an axis has walls (is not periodic)"""
        return not all(self.periodic)

    def check_domain(self) -> None:
        """Refuse a domain the method cannot handle (a container, unless it can)."""
        if self.inside is not None and not self.in_container:
            names = ", ".join(
                repr(name)
                for name, cls in DiffusionMethod._methods.items()
                if cls.in_container
            )
            msg = (
                f"diffusion_method={self.name!r} cannot diffuse in a container (it "
                f"knows only walls and periodic axes, not the cells outside): use "
                f"{names}"
            )
            raise ValueError(msg)

    @classmethod
    def check_options(cls, options: Mapping[str, Any]) -> dict[str, Any]:
        """The options with their defaults, each checked.

        Args:
            options (dict): Options given by the user; all must belong to the method

        Returns:
            dict: every option of the method
        """
        unknown = sorted(set(options) - set(cls.default_options))
        if unknown:
            known = ", ".join(sorted(cls.default_options)) or "none"
            msg = (
                f"diffusion_method={cls.name!r} takes no option {unknown[0]!r} "
                f"(its options: {known})"
            )
            raise ValueError(msg)
        checked = dict(cls.default_options)
        for key, value in options.items():
            if value is None and cls.default_options[key] is None:
                continue  # None selects the documented automatic choice
            checked[key] = cls.option_checks[key](value, key)
        return checked

    def check_state(self, density: np.ndarray) -> None:  # noqa: B027 (optional)
        """Refuse, before running, a state that this method is known to fail on.

        Args:
            density (:class:`~numpy.ndarray`): An example of the density
        """

    @abstractmethod
    def __call__(self, density: np.ndarray) -> None:
        """Diffuse `density` in place over one map step (D t_d > 0)."""

    def __repr__(self) -> str:
        args = [f"diffusion={self.diffusion:g}"]
        if self.steps is not None:
            args.append(f"steps={self.steps}")
        changed = {
            key: value
            for key, value in self.options.items()
            if value != self.default_options[key]
        }
        if changed:
            args.append(f"options={changed!r}")
        return f"{self.__class__.__name__}({', '.join(args)})"


def method_class(name: str) -> type[DiffusionMethod]:
    """The class of the diffusion method called `name`."""
    try:
        return DiffusionMethod._methods[name]
    except (KeyError, TypeError):
        names = ", ".join(repr(method) for method in sorted(DiffusionMethod._methods))
        msg = f"diffusion_method must be one of {names}, not {name!r}"
        raise ValueError(msg) from None


def registered_methods() -> list[str]:
    """The names of all diffusion methods, in the order they were defined."""
    return list(DiffusionMethod._methods)


def check_method_options(
    options: Mapping[str, Any] | None, methods: Iterable[str]
) -> dict[str, Any]:
    """Check options given once for several methods (a model's conditions).

    Each option must belong to at least one of the methods, which checks its value.

    Args:
        options (dict, optional): The options
        methods (iterable of str): The methods in use

    Returns:
        dict: a copy of the options with checked values
    """
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        msg = f"diffusion_options must be a dict, not {options!r}"
        raise ValueError(msg)
    classes = [method_class(name) for name in dict.fromkeys(methods)]
    checked = {}
    for key, value in options.items():
        owners = [cls for cls in classes if key in cls.default_options]
        if not owners:
            names = ", ".join(repr(cls.name) for cls in classes)
            known = sorted({k for cls in classes for k in cls.default_options})
            msg = (
                f"No diffusion method in use ({names}) takes the option {key!r}; "
                f"their options: {', '.join(known) or 'none'}"
            )
            raise ValueError(msg)
        for cls in owners:
            checked[key] = cls.check_options({key: value})[key]
    return checked


def options_for(name: str, options: Mapping[str, Any]) -> dict[str, Any]:
    """The part of `options` that the method called `name` takes."""
    own = method_class(name).default_options
    return {key: value for key, value in options.items() if key in own}


def smallest_count(limit: float, value: float) -> int:
    """The smallest whole n >= 1 with value / n <= limit, allowing for round-off."""
    return max(1, math.ceil(value / limit * (1 - 1e-12)))
