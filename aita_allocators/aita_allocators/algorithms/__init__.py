"""One module per allocator. Each defines an :class:`~aita_allocators.core.interface.Allocator`
subclass with a ``name``; :func:`available` finds them all, so adding an allocator means
adding a module here and a section in the config, and touches no packaging file."""
from __future__ import annotations

import functools
import importlib
import pkgutil
from collections.abc import Mapping
from typing import Any

from aita_allocators.core.interface import Allocator, Context
from aita_allocators.core.typed_config import ConfigError, build


def available() -> dict[str, type[Allocator[Any, Any]]]:
    """Every allocator class of this package, by name."""
    return dict(_registry())


@functools.cache
def _registry() -> dict[str, type[Allocator[Any, Any]]]:
    """The package's allocator modules, looked up once (a process asks for every node it makes)."""
    found: dict[str, type[Allocator[Any, Any]]] = {}
    for info in pkgutil.iter_modules(__path__):
        module = importlib.import_module(f"{__name__}.{info.name}")
        for value in vars(module).values():
            if (isinstance(value, type) and issubclass(value, Allocator) and value is not Allocator
                    and "name" in vars(value) and value.__module__ == module.__name__):
                found[value.name] = value
    return found


def make_params(name: str, section: Mapping[str, Any], aita: Mapping[str, Any] | None = None) -> object:
    """The parameter dataclass of allocator ``name`` from its config section; allocators built
    on AITA also get the shared ``aita`` section."""
    classes = available()
    if name not in classes:
        raise ConfigError("allocator", f"unknown allocator {name!r} (known: {', '.join(sorted(classes))})")
    params_cls = classes[name].Params
    # ``gone_after`` in an allocator's section sets run.gone_after for it (run_config reads it).
    data = {k: v for k, v in section.items() if k != "gone_after"}
    if "aita" in getattr(params_cls, "__dataclass_fields__", {}) and aita is not None:
        # An allocator's own ``aita:`` entries override the shared section (its variants).
        data["aita"] = _merged(aita, section.get("aita") or {})
    return build(params_cls, data, f"allocators.{name}")


def create(name: str, params: object, context: Context) -> Allocator[Any, Any]:
    """An allocator instance for one run."""
    return available()[name](params, context)


def uses_nest(name: str) -> bool:
    """Whether the robots of allocator ``name`` report to the nest."""
    return available()[name].information_centre is not None


def create_information_centre(name: str, params: object, context: Context) -> Any:
    """The nest-side logic of allocator ``name`` (see :attr:`Allocator.centre`)."""
    path = available()[name].information_centre
    if path is None:
        raise ValueError(f"allocator {name!r} has no nest side")
    module, _, cls = path.partition(":")
    return getattr(importlib.import_module(module), cls)(params, context)


def _merged(base: Mapping[str, Any], override: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for key, value in override.items():
        out[key] = _merged(base[key], value) if isinstance(value, Mapping) and isinstance(base.get(key), Mapping) \
            else value
    return out
