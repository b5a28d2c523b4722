"""What every command-line program shares: its Hydra main and its error handling.

Each program is a module of :mod:`dotloc.entry_points` whose ``main`` is made by
:func:`hydra_entry` and runs its task through :func:`run_task`. ``src/<name>.py`` is a shim
of it (``python src/eval.py ...``) and pyproject's ``[project.scripts]`` installs it as
``dotloc-<name>``: both read the configs in the checkout's ``conf/``.
"""

from __future__ import annotations

import functools
import logging
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

import hydra
from omegaconf import DictConfig

from dotloc.errors import DotlocError
from dotloc.option_types import check_command_line
from dotloc.run_ownership import check_before_hydra as check_directories
from dotloc.training.resolvers import register_resolvers

T = TypeVar("T")
log = logging.getLogger("dotloc")

#: The Hydra configs: conf/ of the checkout that holds this package (src/dotloc/ -> ../../conf).
CONF_DIR = Path(__file__).resolve().parents[2] / "conf"

# Also here, not only in hydra_entry's main: a script that calls hydra.main itself and uses
# run_task (src/train.py) needs ${dotloc.first:...} before Hydra resolves its run directory.
register_resolvers()


def config_dir() -> Path:
    """:data:`CONF_DIR`, or exit with status 2 and a message when it is not there.

    The configs are not package data: they live in the checkout (``conf/``), so the
    programs run from a clone installed with ``pip install -e .`` (or as ``python src/<name>.py``).
    """
    if not (CONF_DIR / "train.yaml").is_file():
        print(
            f"error: dotloc's Hydra configs are not at {CONF_DIR}: the dotloc-* programs read "
            "conf/ from the checkout dotloc is installed from. Install a clone in editable mode "
            "(git clone ...; cd dotloc; pip install -e .), or run python src/<name>.py in it.",
            file=sys.stderr,
        )
        sys.exit(2)
    return CONF_DIR


def hydra_entry(config_name: str) -> Callable[[Callable[[DictConfig], T]], Callable[[], T | None]]:
    """Turn ``task_function(cfg)`` into a program's ``main()`` on ``conf/<config_name>.yaml``.

    ``main()`` registers dotloc's OmegaConf resolvers, finds :func:`config_dir` and runs
    ``hydra.main`` with the command line. Hydra names the job after the module of
    ``task_function`` (``dotloc.entry_points.eval`` -> ``eval``: its log is ``eval.log``).
    """

    def decorate(task_function: Callable[[DictConfig], T]) -> Callable[[], T | None]:
        @functools.wraps(task_function)
        def with_options(cfg: DictConfig) -> T:
            if cfg.get("allow_nonfinite") is True:  # a diverged checkpoint, loaded on purpose
                from dotloc.checkpoint import allowing_nonfinite  # torch: only when asked

                with allowing_nonfinite():
                    return task_function(cfg)
            return task_function(cfg)

        @functools.wraps(task_function)
        def main() -> T | None:
            register_resolvers()
            check_before_hydra(config_name, sys.argv[1:])
            run = hydra.main(
                version_base="1.3", config_path=str(config_dir()), config_name=config_name
            )
            return run(with_options)()

        return main

    return decorate


def check_before_hydra(config_name: str, argv: list[str]) -> None:
    """The directories the program would write, checked before Hydra writes ``.hydra/`` into
    one (:func:`dotloc.run_ownership.check_before_hydra`); a refusal ends the program with its
    message and exit status 2."""
    try:
        check_directories(config_name, argv)
    except DotlocError as err:
        print(f"error: {err}", file=sys.stderr)
        sys.exit(2)


def run_task(task: Callable[[], T]) -> T:
    """Run ``task``; a :class:`DotlocError` (bad input or config) ends the program with its
    message and exit status 2 instead of a traceback.

    Under Hydra the command line's overrides are checked first, for every script alike,
    against the option types of :mod:`dotloc.option_types` (``trainer.max_epochs=abc``,
    ``data.batch_size=0``, ``threshold=abc``): nothing has started or been written then."""
    try:
        check_command_line()
        return task()
    except Exception as raised:
        err = dotloc_cause(raised)
        if err is None:
            raise
        log.error("%s", err, extra={"console": False})  # the log file only: printed below
        print(f"error: {err}", file=sys.stderr)
        sys.exit(2)


def dotloc_cause(err: BaseException | None) -> DotlocError | None:
    """``err`` itself or the :class:`DotlocError` it was raised from, if any (Hydra's
    ``instantiate`` wraps what a constructor raises, e.g. ``data.dataset=visdrone``)."""
    seen: set[int] = set()
    while err is not None and id(err) not in seen:
        if isinstance(err, DotlocError):
            return err
        seen.add(id(err))
        err = err.__cause__
    return None
