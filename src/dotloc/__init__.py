"""dotloc: point localisation of people in high-resolution drone imagery."""

from dotloc.errors import DotlocError
from dotloc.models import build_model

__version__ = "0.1.0"

__all__ = ["DotlocError", "__version__", "build_model"]
