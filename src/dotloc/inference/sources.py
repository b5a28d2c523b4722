"""The input resolver now lives in :mod:`dotloc.data.sources` (shared with ``src/track.py``);
this module keeps the old import path."""

from dotloc.data.sources import (  # noqa: F401
    InputSource,
    common_root,
    duplicate_stems,
    is_predict_output,
    output_stems,
    resolve_input,
    without_outputs,
)
