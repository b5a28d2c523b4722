"""Lazy forwards: old import paths of names that moved to another module.

When a name moves (to a layer above, or to the one package of its concept), its old module
keeps a top-level ``__getattr__`` (PEP 562) that imports the new module and returns
:func:`forwarded`. The import runs when the name is first asked for, never when the old module
is imported, so the old module does not depend on the new one and no import circle forms
(``tests/test_import_layers.py`` leaves such imports out of the import graphs, and only them).
"""

from __future__ import annotations

import warnings
from types import ModuleType
from typing import Any


def forwarded(module: ModuleType, name: str, old: str) -> Any:
    """``module.name``, asked for as ``old.name``, with a DeprecationWarning naming the new path.

    Raises:
        AttributeError: ``module`` has no such name (or it is a dunder name, which is never
            forwarded), as for any module.
    """
    if name.startswith("__") or not hasattr(module, name):
        raise AttributeError(f"module {old!r} has no attribute {name!r}")
    warnings.warn(
        f"{old}.{name} moved to {module.__name__}.{name}; import it from {module.__name__}.",
        DeprecationWarning,
        stacklevel=3,
    )
    return getattr(module, name)
