"""The old name of :mod:`dotloc.training.train_task`, kept while other modules still import it.

This module *is* ``train_task`` (the same module object), so attributes set on it, such as a
test's monkeypatch, reach the training task.
"""

import sys

from dotloc.training import train_task

sys.modules[__name__] = train_task
