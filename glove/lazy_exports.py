"""``lazy_exports``: a package's public names, each imported from its submodule on first use.

A package ``__init__`` that re-exports names from heavy submodules (mujoco, mink, rerun, numba)
would load them all on ``import``; with PEP 562's module ``__getattr__`` it loads a submodule only
when one of its names is first asked for, so the command line builds its parser fast. The pair
this returns is that ``__getattr__`` and the matching ``__dir__``; a package keeps its names under
``if TYPE_CHECKING:`` imports too, so that type checkers see them.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Mapping
from importlib import import_module
from typing import Any

__all__ = ["lazy_exports"]


def lazy_exports(
    package: str, names: Mapping[str, str]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``(__getattr__, __dir__)`` for ``package``, whose public name ``n`` lives in the module
    ``names[n]``; a name once imported becomes a plain attribute of the package.

    Use, at the end of the package's ``__init__``::

        __getattr__, __dir__ = lazy_exports(__name__, _LAZY)
    """
    namespace = sys.modules[package].__dict__

    def __getattr__(name: str) -> Any:
        if name not in names:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(import_module(names[name]), name)
        namespace[name] = value  # once imported, a plain attribute
        return value

    def __dir__() -> list[str]:
        return sorted({*namespace, *names})

    return __getattr__, __dir__
