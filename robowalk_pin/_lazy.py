"""Lazy re-exports for the package ``__init__`` files (PEP 562): a name's module is imported at first use.

``import robowalk_pin`` then costs only this module and ``_version``; ``rw.compare`` imports the comparison
and what it needs, nothing else (``robowalk --help`` needs no numpy, no Pinocchio, no SciPy). Each
``__init__`` keeps its ``__all__`` and, under ``TYPE_CHECKING``, the plain imports for type checkers.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from types import ModuleType

__all__ = ["lazy_exports"]


def lazy_exports(package: str, exports: dict[str, str]) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """``(__getattr__, __dir__)`` for package ``package`` whose public ``name`` lives in module ``exports[name]``.

    ``exports`` maps a name to the module it is taken from, relative to ``package`` (``".comparison"``,
    ``".dynamics"``). The value is cached in the package's namespace at first access. A name that is also
    a submodule's name resolves to the attribute, not the submodule. Other names that are submodules are
    imported as submodules (as an eager ``__init__`` would have made them available); anything else raises
    AttributeError.
    """

    def __getattr__(name: str) -> object:
        module_name = exports.get(name)
        pkg = importlib.import_module(package)
        if module_name is None:
            try:
                return importlib.import_module(f"{package}.{name}")
            except ModuleNotFoundError as exc:
                if exc.name != f"{package}.{name}":
                    raise
                raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        value = getattr(importlib.import_module(module_name, package), name)
        if isinstance(value, ModuleType) and hasattr(value, name):  # the name of a function and of its module
            value = getattr(value, name)
        setattr(pkg, name, value)
        return value

    def __dir__() -> list[str]:
        return sorted(set(exports) | set(vars(importlib.import_module(package))))

    return __getattr__, __dir__
