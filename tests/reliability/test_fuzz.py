"""Fuzzing the readers and the evaluator: random and garbage input gives the right result or a
:class:`~dotloc.errors.DotlocError` subclass naming the file, never another exception.

Extends tests/evaluation (garbage prediction files, garbage arrays in one frame) with oracles:
line-by-line expectations for the text readers, odd ``.mat`` structures, and whole random
evaluations (several frames, any keys, thresholds, image sizes and dtypes) checked against the
literal evaluator of tests/evaluation/naive_lap.py.
"""

from __future__ import annotations

import math
import re
import string
import warnings
from pathlib import Path

import numpy as np
import pytest
import scipy.io
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from dotloc.data.issues import DataWarning
from dotloc.data.labels import read_mat_points, read_points
from dotloc.errors import ConfigError, DataError, DotlocError
from dotloc.evaluation import Frame, evaluate_lap
from dotloc.evaluation.prediction_files import read_prediction_file
from tests.evaluation.naive_lap import naive_lap

SETTINGS = settings(
    max_examples=70,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

#: tokens of a row: numbers in every spelling Python's float() takes, and garbage
TOKENS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**6), 10**6).map(str),
    st.sampled_from(
        [
            "1e400",
            "-1e400",
            "1e300",
            "-3.5e38",
            "nan",
            "inf",
            "-inf",
            "1_0",
            "0x10",
            "1.5.2",
            "x",
            "--1",
            "+3",
            ".5",
            "5.",
            "1e5",
        ]
    ),
    st.text(string.ascii_letters + string.punctuation, min_size=1, max_size=4),
)
SEPARATORS = st.sampled_from([" ", "  ", "\t", " , ", ","])


FLOAT32_MAX = float(np.finfo(np.float32).max)


def _number(token: str, limit: float = math.inf) -> float | None:
    """What a reader makes of one token: a number, or None for a bad one."""
    try:
        value = float(token)
    except ValueError:
        return None
    return value if math.isfinite(value) and abs(value) <= limit else None


@st.composite
def rows(draw, max_columns: int = 4) -> list[list[str]]:
    """Up to 12 lines of 0..max_columns tokens (0: a blank line)."""
    return draw(st.lists(st.lists(TOKENS, max_size=max_columns), max_size=12))


def _write_rows(path: Path, lines: list[list[str]], separators: list[str], crlf: bool) -> None:
    text = "".join(
        separators[i % len(separators)].join(tokens) + ("\r\n" if crlf else "\n")
        for i, tokens in enumerate(lines)
    )
    path.write_bytes(text.encode())


# ---- UP-COUNT label files ----------------------------------------------------------------------


@SETTINGS
@given(rows(), st.lists(SEPARATORS, min_size=1, max_size=3), st.booleans())
@example([["1", "2"], ["1e300", "5"]], [" "], False)  # finite in float64, inf as float32
@example([["3", "4"], [], ["5,", "6"], ["7"]], [" "], True)
@example([["0.0", "0.0"], ["0.0", "0.0"]], [" "], False)  # a repeated point: kept, with a warning
@example([["0.0", "1_0"], ["0.0"]], [" "], False)  # float() reads 1_0 as 10; the reader refuses it
def test_label_rows_give_exactly_their_points_or_the_first_bad_line(
    tmp_path, lines, separators, crlf
) -> None:
    path = tmp_path / "labels.txt"
    _write_rows(path, lines, separators, crlf)
    expected, bad_line = [], None
    for number, tokens in enumerate(lines, start=1):
        fields = separators[(number - 1) % len(separators)].join(tokens).replace(",", " ").split()
        if not fields:
            continue
        values = [_plain_number(f, FLOAT32_MAX) for f in fields]  # strict decimals, as float32
        if len(fields) != 2 or None in values:
            bad_line = number
            break
        expected.append(values)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # e.g. an overflow to inf in the float32 cast
        # repeated points are kept and warned about (tests/reliability/test_label_parsing.py)
        warnings.filterwarnings("ignore", message=".*repeat the pixel of an earlier point", category=DataWarning)
        if bad_line is not None:
            with pytest.raises(DataError, match=rf"labels.txt, line {bad_line}: "):
                read_points(path)
            return
        points = read_points(path)
    assert points.dtype == np.float32 and points.shape == (len(expected), 2)
    np.testing.assert_array_equal(points, np.asarray(expected, dtype=np.float32).reshape(-1, 2))


@SETTINGS
@given(st.binary(max_size=300))
def test_label_file_of_random_bytes(tmp_path, content) -> None:
    path = tmp_path / "bytes.txt"
    path.write_bytes(content)
    try:
        points = read_points(path)
    except DataError as err:
        assert "bytes.txt" in str(err)
        return
    assert points.dtype == np.float32 and points.ndim == 2 and points.shape[1] == 2
    assert np.isfinite(points).all()


# ---- prediction files --------------------------------------------------------------------------


@SETTINGS
@given(rows(max_columns=5), st.booleans())
def test_prediction_rows_give_exactly_their_values_or_the_first_bad_line(
    tmp_path, lines, comments
) -> None:
    path = tmp_path / "x_loc.txt"
    text_lines = [
        " ".join(tokens) + (" # note" if comments and i % 2 else "")
        for i, tokens in enumerate(lines)
    ]
    path.write_text("\n".join(text_lines))
    expected, bad = [], None
    for number, line in enumerate(text_lines, start=1):
        fields = line.split("#", 1)[0].replace(",", " ").split()  # commas separate, as in labels
        if not fields:
            continue
        values = [_plain_number(f) for f in fields]
        if len(fields) != 3:
            bad = (number, f"expected 3 columns, got {len(fields)}")
        elif None in values:
            # which reason (non-numeric, NaN / inf, underscore, overflow) is checked, token by
            # token, in tests/reliability/test_label_parsing.py; here: the file and first bad line
            bad = (number, "")
        if bad:
            break
        expected.append(values)
    if bad is not None:
        with pytest.raises(DataError, match=rf"x_loc.txt:{bad[0]}: {bad[1]}"):
            read_prediction_file(path)
        return
    np.testing.assert_array_equal(read_prediction_file(path), np.asarray(expected).reshape(-1, 3))


PLAIN_DECIMAL = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?")


def _plain_number(token: str, limit: float = math.inf) -> float | None:
    """What the label and prediction readers accept: a plain, finite decimal number (no
    underscores, hex, nan, inf or overflow past ``limit``, which Python's float() would take),
    else None."""
    if not PLAIN_DECIMAL.fullmatch(token):
        return None
    return _number(token, limit)


# ---- DroneCrowd .mat files ---------------------------------------------------------------------

NUMERIC = st.sampled_from(
    [np.float64, np.float32, np.int32, np.uint8, np.int64, np.bool_, np.complex128]
)
SHAPES = hnp.array_shapes(min_dims=1, max_dims=3, min_side=0, max_side=4)


def _arrays():
    points = st.integers(0, 4).map(lambda n: (n, 2))  # the plain layout, of every dtype
    return NUMERIC.flatmap(lambda dtype: hnp.arrays(dtype, st.one_of(SHAPES, points)))


def _matlab_values(depth: int = 0):
    """Numeric arrays, strings, cells (object arrays) and structs, nested."""
    leaves = st.one_of(
        _arrays(), st.text(string.ascii_letters, max_size=5), st.just(np.zeros((0, 0)))
    )
    if depth >= 2:
        return leaves
    inner = st.deferred(lambda: _matlab_values(depth + 1))
    cells = st.lists(inner, min_size=1, max_size=3).map(_cell)
    structs = st.dictionaries(
        st.sampled_from(["location", "number", "x", "points"]), inner, min_size=1, max_size=2
    )
    one_by_one = inner.map(lambda v: _cell([_cell([v])]))  # image_info[0,0][0,0]...
    return st.one_of(leaves, cells, structs, one_by_one)


def _cell(values: list) -> np.ndarray:
    cell = np.empty((1, len(values)), dtype=object)
    for i, v in enumerate(values):
        cell[0, i] = v
    return cell


def _real_points(value) -> np.ndarray | None:
    """The points read_mat_points must return for a plain ``image_info`` array, else None."""
    if isinstance(value, np.ndarray) and value.dtype != object and value.dtype.names is None:
        if value.size == 0:
            return np.zeros((0, 2), np.float32)
        if value.ndim == 2 and value.shape[1] == 2 and value.dtype.kind in "iuf":
            return value.astype(np.float32)
    return None


@settings(SETTINGS, max_examples=120)
@given(
    st.one_of(_arrays(), _matlab_values()), st.sampled_from(["image_info", "image_info", "other"])
)
@example(np.array([[1 + 2j, 3.0]]), "image_info")  # complex: not coordinates
@example(np.array([[1e300, 3.0]]), "image_info")  # inf as float32
@example(np.array([[4, 5], [6, 7]], dtype=np.uint8), "image_info")
def test_mat_files_of_odd_structure(tmp_path, value, name) -> None:
    path = tmp_path / "GT_img001001.mat"
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            scipy.io.savemat(str(path), {name: value})
    except Exception:  # noqa: BLE001 - scipy cannot write everything hypothesis makes
        assume(False)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # e.g. a complex cast dropping the imaginary part
            # repeated points are kept, with a warning: not a lossy cast
            warnings.filterwarnings("ignore", "[^\n]*repeat the pixel", DataWarning)
            points = read_mat_points(path)
    except DataError as err:
        assert "GT_img001001.mat" in str(err)
        return
    assert name == "image_info"
    assert points.dtype == np.float32 and points.ndim == 2 and points.shape[1] == 2
    assert np.isfinite(points).all()
    expected = _real_points(value)
    if expected is not None and np.isfinite(expected).all():
        np.testing.assert_array_equal(points, expected)


@SETTINGS
@given(st.binary(max_size=400), st.booleans())
def test_mat_file_of_random_bytes(tmp_path, content, header) -> None:
    path = tmp_path / "junk.mat"
    path.write_bytes(
        (b"MATLAB 5.0 MAT-file" + b" " * 97 + b"\x00\x01IM" if header else b"") + content
    )
    try:
        points = read_mat_points(path)
    except DataError as err:
        assert "junk.mat" in str(err)
        return
    assert points.ndim == 2 and points.shape[1] == 2 and np.isfinite(points).all()


# ---- the evaluator -----------------------------------------------------------------------------

COORD = st.one_of(
    st.integers(-3, 40).map(float),
    st.floats(-1e13, 1e13),
    st.sampled_from([math.nan, math.inf, 1e12]),
)
DTYPES = st.sampled_from(
    [np.float64, np.float32, np.int64, np.int16, np.bool_, np.complex64, object]
)


@st.composite
def messy_array(draw, columns: int):
    """Mostly (N, columns) rows, sometimes of other shapes, dtypes, 1-D or nested lists."""
    n = draw(st.integers(0, 6))
    width = draw(st.sampled_from([columns, columns, columns, columns - 1, columns + 1]))
    values = [[draw(COORD) for _ in range(width)] for _ in range(n)]
    kind = draw(st.sampled_from(["array", "array", "list", "flat", "strings"]))
    if kind == "list":
        return values
    if kind == "flat":
        return [v for row in values for v in row]
    if kind == "strings":
        return [[str(v) for v in row] for row in values]
    dtype = draw(DTYPES)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return (
                np.asarray(values, dtype=dtype).reshape(n, width)
                if n
                else np.zeros((0, width), dtype)
            )
        except (ValueError, OverflowError, TypeError):
            return np.asarray(values)


@st.composite
def evaluations(draw):
    keys = st.one_of(st.integers(0, 3), st.sampled_from(["0001", "0002", "a"]))
    n = draw(st.integers(0, 4))
    sizes = st.one_of(
        st.none(), st.tuples(st.integers(-2, 4000), st.integers(-2, 4000)), st.just("big")
    )
    frames = [
        {
            "sequence": draw(keys),
            "frame": draw(keys),
            "gt": draw(messy_array(2)),
            "pred": draw(messy_array(3)),
            "image_size": draw(sizes),
        }
        for _ in range(n)
    ]
    thresholds = draw(
        st.one_of(
            st.none(),
            st.lists(
                st.one_of(st.integers(0, 30), st.floats(-1, 30), st.just(math.nan), st.just("5")),
                min_size=0,
                max_size=4,
            ),
        )
    )
    relative = draw(st.booleans())
    if relative and thresholds:
        thresholds = [t / 100 if isinstance(t, (int, float)) else t for t in thresholds]
    return (
        frames,
        thresholds,
        relative,
        draw(st.sampled_from(["toolkit", "strict"])),
        draw(st.booleans()),
    )


@SETTINGS
@given(evaluations())
@example(
    (
        [
            {
                "sequence": 0,
                "frame": 0,
                "gt": [[1, 2]],
                "pred": np.array([[1 + 1j, 2, 0.5]]),
                "image_size": None,
            }
        ],
        None,
        False,
        "toolkit",
        False,
    )
)  # complex: numpy would drop the imaginary part
def test_random_evaluations_are_right_or_a_dotloc_error(case) -> None:
    specs, thresholds, relative, mode, per_sequence = case
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a silent lossy cast would be a wrong result
            frames = [Frame(**spec) for spec in specs]
            result = evaluate_lap(
                frames,
                thresholds=thresholds,
                mode=mode,
                relative=relative,
                per_sequence=per_sequence,
            )
    except DotlocError as err:
        assert isinstance(err, (DataError, ConfigError)) and str(err)
        return
    assert result.ap and all(0.0 <= v <= 100.0 for v in result.ap.values())
    assert math.isfinite(result.lmap)
    if not relative:  # the literal evaluator of tests/evaluation, on the frames as validated
        expected = naive_lap(frames, list(result.ap), mode)
        assert result.ap == pytest.approx(expected, abs=1e-9)
