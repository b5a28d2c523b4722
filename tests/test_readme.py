"""README.md's commands and links, checked without running them.

Every line of README's fenced ``bash`` blocks is one command. Each is checked as far as it can be
without data, checkpoints or a network:

- ``python src/<name>.py ...``: the program exists; for the Hydra programs the overrides compose
  with ``conf/<name>.yaml`` through Hydra's compose API and pass dotloc's option-type check
  (:func:`dotloc.option_types.check_config`); for the argparse programs (``runs.py``,
  ``make_synthetic.py``) the arguments parse. Overrides whose value is a placeholder
  (``<run dir>``) are left out; a sweep value (``seed=1,7,42``) is checked with its first value.
- ``sweeps/<name>.sh ...``: the script exists and is executable, and its extra overrides compose
  with ``conf/train.yaml``.
- ``python -m <module>``: the module is importable.
- ``pip install`` lines: the extras they name exist in ``pyproject.toml``.

What cannot be checked here: that a command succeeds on the real datasets or the authors'
checkpoints (``data.root=/datasets/...``, ``official=...``), and the files a command expects a
user to have (``input=my_frames/``): those values compose but are not looked up.

Every relative link of README (``[text](path)``, images included), and of the other front-door
documents in ``LINKED_DOCS``, must name a file or folder of the repository. And ``.ci/run``
takes README's first ``pip install `` line and its first ``python -m pytest`` line as CI's
install and test commands: those must stay the plain ones.
"""

from __future__ import annotations

import importlib.metadata
import importlib.util
import re
import shlex
import stat
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.core.override_parser.overrides_parser import OverridesParser

from dotloc.entry_points import make_synthetic as make_synthetic_entry
from dotloc.entry_points import runs as runs_entry
from dotloc.option_types import check_config
from dotloc.training.resolvers import register_resolvers

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
CONF = ROOT / "conf"

#: programs whose command line is argparse, not Hydra
ARGPARSE_PROGRAMS = {"runs", "make_synthetic"}


def fenced_bash_blocks(text: str) -> list[str]:
    """The bodies of the ```bash fenced blocks of a Markdown text."""
    return re.findall(r"^```(?:bash|sh|shell)\n(.*?)^```", text, flags=re.MULTILINE | re.DOTALL)


def readme_commands(text: str) -> list[str]:
    """One command per line of the bash blocks: continuations joined, comments dropped."""
    commands = []
    for block in fenced_bash_blocks(text):
        for line in block.replace("\\\n", " ").splitlines():
            words = shlex.split(line, comments=True)
            if words:
                commands.append(shlex.join(words))
    return commands


def is_placeholder(value: str) -> bool:
    """A value the reader fills in, such as ``<run dir>`` or ``logs/train/runs/<date>_<time>``."""
    return "<" in value and ">" in value


def first_of_sweep(override: str) -> str:
    """``key=a,b,c`` as ``key=a``; other overrides unchanged (Hydra's own grammar decides)."""
    parsed = OverridesParser.create().parse_override(override)
    if not parsed.is_sweep_override():
        return override
    first = next(iter(parsed.sweep_string_iterator()))
    return f"{override.split('=', 1)[0]}={first}"


def overrides_of(words: list[str]) -> list[str]:
    """The Hydra overrides of a command's arguments: flags (``-m``) and placeholders left out."""
    overrides = []
    for word in words:
        if word.startswith("-") or "=" not in word:
            continue
        if is_placeholder(word.split("=", 1)[1]):
            continue
        overrides.append(first_of_sweep(word))
    return overrides


def compose_program(config_name: str, overrides: list[str]) -> None:
    """Compose ``conf/<config_name>.yaml`` with ``overrides`` and check the option types."""
    register_resolvers()
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name, overrides=overrides)
    check_config(cfg, config_name)


def split_env(words: list[str]) -> list[str]:
    """``ENCODERS=resnet18 sweeps/x.sh ...`` without its leading environment assignments."""
    while words and re.fullmatch(r"[A-Z_][A-Z0-9_]*=.*", words[0]):
        words = words[1:]
    return words


def check_command(command: str) -> None:
    """Check one README command (see the module docstring); raise AssertionError if wrong."""
    words = split_env(shlex.split(command))
    assert words, f"empty command: {command!r}"
    if words[:2] == ["python", "-m"] and words[2] == "pip":
        check_pip(words[3:])
    elif words[0] == "pip":
        check_pip(words[1:])
    elif words[:2] == ["python", "-m"]:
        assert importlib.util.find_spec(words[2]) is not None, f"no module {words[2]}: {command}"
    elif words[0] == "python":
        script = words[1]
        path = ROOT / script
        assert path.is_file(), f"{script} does not exist: {command}"
        match = re.fullmatch(r"src/(\w+)\.py", script)
        if match is None:  # benchmarks and other scripts: existence is all that is checked
            return
        name = match.group(1)
        args = [w for w in words[2:] if not is_placeholder(w)]
        if name in ARGPARSE_PROGRAMS:
            check_argparse(name, args, command)
        else:
            compose_program(name, overrides_of(words[2:]))
    elif words[0].startswith("sweeps/"):
        path = ROOT / words[0]
        assert path.is_file(), f"{words[0]} does not exist: {command}"
        assert path.stat().st_mode & stat.S_IXUSR, f"{words[0]} is not executable"
        compose_program("train", overrides_of(words[1:]))
    else:
        raise AssertionError(f"README command of an unknown kind, not checked: {command}")


def check_argparse(name: str, args: list[str], command: str) -> None:
    """Parse ``args`` with the program's own argparse parser (exits on an unknown option)."""
    try:
        if name == "runs":
            runs_entry.parse(args)
        else:
            make_synthetic_entry.build_parser().parse_args(args)
    except SystemExit as exited:
        raise AssertionError(f"the arguments do not parse: {command}") from exited


def check_pip(args: list[str]) -> None:
    """Extras named in ``pip install -e ".[a,b]"`` exist (those of the installed dotloc)."""
    assert args and args[0] == "install", f"pip {' '.join(args)}"
    extras = set(importlib.metadata.metadata("dotloc").get_all("Provides-Extra") or [])
    for arg in args[1:]:
        match = re.fullmatch(r"\.\[([\w,-]+)\]", arg)
        if match:
            missing = set(match.group(1).split(",")) - extras
            assert not missing, f"dotloc has no extra {sorted(missing)}"


def linked_paths(text: str) -> list[str]:
    """Relative link targets of Markdown links and images (no URLs, no in-page anchors)."""
    targets = re.findall(r"!?\[[^\]]*\]\(([^)\s]+)\)", text)
    paths = []
    for target in targets:
        if re.match(r"[a-z]+://", target) or target.startswith(("#", "mailto:")):
            continue
        paths.append(target.split("#", 1)[0])
    return paths


TEXT = README.read_text(encoding="utf-8")
COMMANDS = readme_commands(TEXT)


def test_readme_has_commands_to_check() -> None:
    assert len(COMMANDS) >= 10
    assert any(c.startswith("python src/train.py experiment=quickstart") for c in COMMANDS)


@pytest.mark.parametrize("command", COMMANDS)
def test_readme_command(command: str) -> None:
    check_command(command)


@pytest.mark.parametrize("path", sorted(set(linked_paths(TEXT))))
def test_readme_link_exists(path: str) -> None:
    assert (ROOT / path).exists(), f"README links {path}, which does not exist"


#: the other front-door documents whose links are checked the same way (relative to each file)
LINKED_DOCS = ["CONTRIBUTING.md", "docs/results.md", "docs/datasets.md", "sweeps/README.md"]


@pytest.mark.parametrize("doc", LINKED_DOCS)
def test_document_links_exist(doc: str) -> None:
    source = ROOT / doc
    missing = [
        path
        for path in linked_paths(source.read_text(encoding="utf-8"))
        if not (source.parent / path).exists()
    ]
    assert not missing, f"{doc} links paths that do not exist: {missing}"


def test_ci_takes_the_plain_install_and_test_commands() -> None:
    """The lines .ci/run greps for (``^pip install `` and ``^python -m pytest``, comments cut)."""
    lines = TEXT.splitlines()
    install = next(line for line in lines if line.startswith("pip install "))
    test = next(line for line in lines if line.startswith("python -m pytest"))
    assert install.split("#")[0].strip() == 'pip install -e ".[dev]"'
    assert test.split("#")[0].strip() == "python -m pytest"


# The checker itself, on commands that must fail.
@pytest.mark.parametrize(
    "command, message",
    [
        ("python src/trian.py experiment=quickstart", "does not exist"),
        ("python src/train.py experiment=quickstrat", "quickstrat"),
        ("python src/train.py trainer.max_epochs=abc", "trainer.max_epochs"),
        ("python src/runs.py --no-such-flag", "do not parse"),
        ("pip install -e .[nosuchextra]", "nosuchextra"),
        ("sweeps/no_such_sweep.sh seed=1", "does not exist"),
    ],
)
def test_checker_refuses_broken_commands(command: str, message: str) -> None:
    with pytest.raises(Exception, match=message):
        check_command(command)


def test_checker_skips_placeholders_and_takes_a_sweep_s_first_value() -> None:
    assert overrides_of(["-m", "ckpt=<run dir>", "seed=1,7,42", "logger=csv"]) == [
        "seed=1",
        "logger=csv",
    ]
    check_command("python src/eval.py ckpt=logs/train/runs/<date>_<time> data=synthetic")


def test_link_extraction() -> None:
    text = "[a](docs/x.md#part) ![b](img.png) [c](https://e.org/y) [d](#here)"
    assert linked_paths(text) == ["docs/x.md", "img.png"]

