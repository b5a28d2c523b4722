"""Per-process random generators for the data pipeline, derived from torch's initial seed.

In a DataLoader worker ``torch.initial_seed()`` is the loader's base seed plus the worker id,
and the base seed is drawn from the main process's torch generator, so after Lightning's
``seed_everything`` every worker draws its own reproducible stream; with ``num_workers=0`` the
main process's seed is used. The generator is re-made whenever that seed changes (a new worker,
a new epoch with non-persistent workers, a new ``seed_everything``).
"""

from __future__ import annotations

import cv2
import numpy as np
import torch
from torch.utils.data import get_worker_info


class ProcessRandom:
    """A numpy Generator seeded from ``(torch.initial_seed(), salt)`` of the current process."""

    def __init__(self, salt: int = 0) -> None:
        self.salt = int(salt)
        self._seed: int | None = None
        self._rng: np.random.Generator | None = None

    def generator(self) -> np.random.Generator:
        """This process's generator (re-made when torch's initial seed has changed)."""
        self.refresh()
        return self._rng

    def refresh(self) -> bool:
        """Re-seed if torch's initial seed changed; True when it did."""
        seed = torch.initial_seed()
        if seed == self._seed and self._rng is not None:
            return False
        self._seed = seed
        self._rng = np.random.default_rng([seed, self.salt])
        if get_worker_info() is not None:
            cv2.setNumThreads(1)  # one loader worker, one core: no oversubscription
        return True
