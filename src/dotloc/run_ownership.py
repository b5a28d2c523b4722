"""A run's records belong to the program that wrote them: checked before Hydra writes anything.

Hydra writes ``.hydra/`` (the composed config, the overrides) into its run directory before the
task starts, so a check in the task comes too late: ``eval.py hydra.run.dir=<a training run>``
would already have replaced the training's ``.hydra/`` record, and then its metrics.json.
:func:`check_before_hydra` reads the command line of a program before ``hydra.main`` runs and
refuses, with a :class:`~dotloc.errors.DotlocError`:

- a Hydra run directory (``hydra.run.dir=``, or ``resume=`` for a training) that is a file or
  cannot be written, a log folder (``paths.log_dir=``, ``$DOTLOC_LOGS``) that is a file or cannot
  be written;
- a run directory that holds another run's records (anything but Hydra's own ``.hydra/`` and
  ``*.log`` files): for a training unless it is that run's ``resume=``; for the other programs
  unless ``overwrite=true``; a run directory another training is writing to (its lock is held);
- an ``out=`` folder holding a run's records (:data:`RECORD_NAMES`), unless ``overwrite=true``;
  for ``src/convert.py`` an existing ``out=`` file, for ``src/export.py`` one that is not an
  ``.onnx`` file, unless ``overwrite=true``.

Sweeps (``-m``), ``--help`` / ``--cfg`` and the extra processes of a distributed training are
not checked here (their directories are Hydra's own, or rank 0's).
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

from dotloc.errors import ConfigError, RunDirError

try:
    import fcntl
except ImportError:  # Windows: no advisory locks
    fcntl = None

#: Files and folders that are a run's records: a folder holding one belongs to a run.
RECORD_NAMES = frozenset(
    {
        "run.json",
        "metrics.json",
        "summary.json",
        "config.yaml",
        "epochs.jsonl",
        "per_sequence.csv",
        "counts.csv",
        "frames.npz",
        "test_frames.npz",
        "checkpoints",
        ".hydra",
    }
)
#: Written by Hydra before the task starts, or by the run-directory lock.
HYDRA_OWN = frozenset({".hydra", ".lock"})
#: Command-line flags that write nothing (or are sweeps, whose job folders are Hydra's own).
NOT_CHECKED = frozenset(
    {"-m", "--multirun", "-h", "--help", "--hydra-help", "-c", "--cfg", "-i", "--info",
     "-sc", "--shell-completion", "-p", "--package", "--version"}
)


@dataclass(frozen=True)
class Program:
    """How a program writes: into a Hydra run directory, and what its ``out=`` names."""

    hydra_dir: bool = True
    out: str | None = None  # "dir", "file" or None
    trains: bool = False
    replaces: str | None = None  # the suffix of an out= file an earlier run of it wrote


#: Hydra config name -> how the program writes.
PROGRAMS: dict[str, Program] = {
    "train": Program(trains=True),
    "eval": Program(),
    "predict": Program(out="dir"),
    "track": Program(out="dir"),
    "eval_tracks": Program(out="dir"),
    "export": Program(hydra_dir=False, out="file", replaces=".onnx"),
    "convert": Program(out="file"),
}


def is_first_process() -> bool:
    """Whether this is the first process of a (possibly distributed) run: the one that checks
    and locks the run directory. Lightning's DDP workers (``LOCAL_RANK`` > 0), other nodes
    (``NODE_RANK`` > 0) and torchrun / SLURM ranks > 0 share rank 0's directory."""
    for key in ("RANK", "LOCAL_RANK", "SLURM_PROCID", "JSM_NAMESPACE_RANK"):
        if key in os.environ:
            if int(os.environ[key]) != 0:
                return False
            break
    return int(os.environ.get("NODE_RANK", "0") or 0) == 0


def command_line_values(argv: list[str]) -> dict[str, str] | None:
    """``key=value`` arguments of ``argv`` as a dict (``+key`` / ``++key`` as ``key``), or None
    when the command line asks for no run (``--help``, ``--cfg``) or a sweep (``-m``)."""
    values: dict[str, str] = {}
    for arg in argv:
        if arg in NOT_CHECKED or arg.split("=", 1)[0] in NOT_CHECKED:
            return None
        if "=" in arg and not arg.startswith(("-", "~")):
            key, value = arg.split("=", 1)
            values[key.lstrip("+")] = value.strip("'\"")
    return values


def _flag(values: dict[str, str], key: str) -> bool:
    return values.get(key, "false").strip().lower() == "true"


def records_in(folder: Path) -> list[str]:
    """The entries of ``folder`` that are not Hydra's own (``.hydra/``, ``*.log``, ``.lock``),
    folders with a trailing slash; [] for a missing folder."""
    if not folder.is_dir():
        return []
    return sorted(
        e.name + ("/" if e.is_dir() else "")
        for e in folder.iterdir()
        if e.name not in HYDRA_OWN and not (e.suffix == ".log" and e.is_file())
    )


def _shown(names: list[str]) -> str:
    return ", ".join(names[:6]) + (", ..." if len(names) > 6 else "")


def writer_of(folder: Path) -> str:
    """Which program wrote the run in ``folder``, as far as its records tell."""
    hydra = folder / ".hydra" / "hydra.yaml"
    if hydra.is_file():
        for line in hydra.read_text(errors="replace").splitlines():
            stripped = line.strip()
            if stripped.startswith("config_name:"):
                return f"a {stripped.split(':', 1)[1].strip()} run"
    if (folder / "run.json").is_file() or (folder / "checkpoints").is_dir():
        return "a training run"
    return "an earlier run"


def check_writable(folder: Path, option: str) -> None:
    """Refuse ``folder`` (to be created if missing) when it or a folder above it is a file, or
    a file cannot be written there; nothing is left behind but the folders Hydra would make.

    Raises:
        ConfigError: naming ``option``, the path and the system's reason.
    """
    for path in (folder, *folder.parents):
        if path.exists():
            if not path.is_dir():
                raise ConfigError(
                    f"{option}={folder}: {path} is a file, not a folder. Give {option} a folder "
                    f"(it is created if missing); the file is left as it is."
                )
            break
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".dotloc-write-check.", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        raise ConfigError(
            f"{option}={folder}: cannot write there ({err.strerror or err}). Give {option} a "
            f"folder you can write to, on a disk with free space."
        ) from None


def busy_error(run_dir: Path, fd: int) -> RunDirError:
    """The error for ``run_dir`` whose lock file (open as ``fd``) another training holds; the
    lock file holds that process's id."""
    holder = os.pread(fd, 64, 0).decode(errors="replace").strip() or "?"
    return RunDirError(
        f"{run_dir} is in use: another training (process {holder}) is writing to it. "
        f"Wait for it to end, or train into another directory (leave hydra.run.dir "
        f"unset for a new logs/train/runs/<date>_<time>)."
    )


def check_not_busy(run_dir: Path) -> None:
    """Refuse ``run_dir`` while another training holds its lock (``.lock``)."""
    lock = run_dir / ".lock"
    if fcntl is None or not lock.is_file():
        return
    fd = os.open(lock, os.O_RDONLY)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            raise busy_error(run_dir, fd) from None
        fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)


def _log_dir(values: dict[str, str]) -> Path | None:
    """The log folder the default run directory lies in, when the command line tells it."""
    if "paths.log_dir" in values:
        text = values["paths.log_dir"]
    elif os.environ.get("DOTLOC_LOGS"):
        text = os.environ["DOTLOC_LOGS"]
    else:
        root = values.get("paths.root_dir") or os.environ.get("PROJECT_ROOT") or "."
        text = f"{root}/logs"
    return None if "${" in text else Path(text).expanduser()


def check_before_hydra(program: str, argv: list[str]) -> None:
    """Check the directories ``program`` (its Hydra config name) would write, from its command
    line ``argv``, before Hydra writes into them (see the module docs).

    Raises:
        ConfigError: a folder that is a file or cannot be written.
        RunDirError: a folder holding another run's records, or busy.
    """
    spec = PROGRAMS.get(program)
    values = command_line_values(argv)
    if spec is None or values is None or not is_first_process():
        return
    overwrite = _flag(values, "overwrite")
    if spec.hydra_dir:
        option = "hydra.run.dir" if "hydra.run.dir" in values else None
        if option is None and spec.trains and values.get("resume"):
            option = "resume"
        text = values.get(option) if option else None
        if text and "${" not in text:
            _check_run_dir(Path(text).expanduser(), option, spec, values, overwrite)
        elif not text and (logs := _log_dir(values)) is not None:
            check_writable(logs, "paths.log_dir")
    out = values.get("out")
    if spec.out and out and out not in ("null", "~") and "${" not in out:
        _check_out(Path(out).expanduser(), spec, overwrite)


def _check_run_dir(
    run_dir: Path, option: str, spec: Program, values: dict[str, str], overwrite: bool
) -> None:
    resuming = spec.trains and bool(values.get("resume"))
    if resuming:
        check_not_busy(run_dir)
    found = records_in(run_dir)
    if found and not resuming:
        if spec.trains:
            raise RunDirError(
                f"{option}={run_dir} is not empty (it holds {_shown(found)}, the records of "
                f"{writer_of(run_dir)}): a new training needs a directory of its own, and its "
                f"records are left as they are. Continue a training that is there with "
                f"resume={run_dir}, or train into another directory (leave hydra.run.dir unset "
                f"for a new logs/train/runs/<date>_<time>)."
            )
        if not overwrite:
            raise RunDirError(
                f"{option}={run_dir} holds the records of {writer_of(run_dir)} "
                f"({_shown(found)}): this run would replace them (Hydra's .hydra/ record "
                f"first). Leave {option} unset for a new directory of its own, or add "
                f"overwrite=true to replace them."
            )
    check_writable(run_dir, option)


def _check_out(out: Path, spec: Program, overwrite: bool) -> None:
    if spec.out == "file":
        earlier = spec.replaces is not None and out.suffix == spec.replaces
        if out.is_file() and not earlier and not overwrite:
            raise RunDirError(
                f"out={out} exists already (it may be another run's record or checkpoint); it "
                f"is left as it is. Give out= a new file name, or add overwrite=true to replace "
                f"it."
            )
        return
    found = [name for name in records_in(out) if name.rstrip("/") in RECORD_NAMES]
    if found and not overwrite:
        raise RunDirError(
            f"out={out} holds the records of {writer_of(out)} ({_shown(found)}): this run "
            f"would replace them. Give out= a new folder, or add overwrite=true to replace them."
        )
