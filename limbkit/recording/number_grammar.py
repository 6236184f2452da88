"""The one number grammar of limbkit's TSV files (:data:`NUMBER_GRAMMAR`): a whole text screened at numpy speed,
a column parsed to int64 or float64, and the first cell outside the grammar located for the error message.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from limbkit.recording.errors import RecordingFormatError
from limbkit.recording.text_io import NA

# Deleting these characters from a column's joined text leaves nothing iff every cell is an integer literal.
_INT_LITERAL_CHARS = str.maketrans("", "", "0123456789+-\t")


#: The number grammar of limbkit's TSV files (what :func:`format_column` writes, and all the reader accepts).
NUMBER_GRAMMAR = r"-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:e[+-][0-9]+)?|-?inf|n/a"
_NUMBER_TOKEN_RE = re.compile(NUMBER_GRAMMAR)
_NUMBER_HINT = (
    "limbkit reads numbers as it writes them: ASCII digits with an optional leading '-', '.' and "
    "'e+NN'/'e-NN' exponent, no spaces, underscores or leading zeros; 'n/a' for a missing value"
)

# The grammar checked over a whole text at once (bytes classes and the pairs of neighbours allowed), so that a
# large motion file is screened at numpy speed; a text that fails is then searched cell by cell for the message.
_SEP, _ZERO, _DIGIT, _DOT, _MINUS, _PLUS, _EXP, _N, _SLASH, _A, _I, _F, _OTHER = range(13)
_class_table = bytearray([_OTHER]) * 256
for _byte in b"123456789":
    _class_table[_byte] = _DIGIT
for _byte, _class in zip(
    b"0.-+e\t\nn/aif", (_ZERO, _DOT, _MINUS, _PLUS, _EXP, _SEP, _SEP, _N, _SLASH, _A, _I, _F), strict=True
):
    _class_table[_byte] = _class
_CLASS_OF_BYTE = bytes(_class_table)
_FOLLOWERS = {
    _SEP: (_ZERO, _DIGIT, _MINUS, _N, _I),
    _MINUS: (_ZERO, _DIGIT, _I),
    _DIGIT: (_ZERO, _DIGIT, _DOT, _EXP, _SEP),
    _ZERO: (_ZERO, _DIGIT, _DOT, _EXP, _SEP),
    _DOT: (_ZERO, _DIGIT),
    _EXP: (_PLUS, _MINUS),
    _PLUS: (_ZERO, _DIGIT),
    _N: (_SLASH, _F),
    _SLASH: (_A,),
    _A: (_SEP,),
    _I: (_N,),
    _F: (_SEP,),
}
# Each pair of neighbours becomes one byte: 0 for a pair the grammar never has, a letter for the pairs that tell a
# leading zero (S: separator then 0, M: minus then 0, B: 0 then a digit, C: the exponent's minus), "." otherwise.
_pair_table = bytearray(256)
for _first, _nexts in _FOLLOWERS.items():
    for _next in _nexts:
        _pair_table[_first << 4 | _next] = ord(".")
for _pair, _mark in (
    ((_SEP, _ZERO), "S"),
    ((_MINUS, _ZERO), "M"),
    ((_ZERO, _ZERO), "B"),
    ((_ZERO, _DIGIT), "B"),
    ((_EXP, _MINUS), "C"),
):
    _pair_table[_pair[0] << 4 | _pair[1]] = ord(_mark)
_PAIR_MARK = bytes(_pair_table)
del _class_table, _pair_table, _byte, _class, _first, _nexts, _next, _pair, _mark


def numbers_screen(data: bytes) -> bool:
    """Whether every tab- or newline-separated cell of ``data`` may be a number of :data:`NUMBER_GRAMMAR`.

    Together with Python's ``float``/``int`` accepting the cell this is the grammar exactly: the neighbour pairs
    rule out signs, dots and exponents out of place, spaces, underscores, non-ASCII digits and empty cells, and
    the remaining checks rule out ``nan``-like letters and leading zeros (a 0 that starts a number and is
    followed by a digit; the exponent's ``e-05`` is no such zero).
    """
    buffer = b"\n" + data if data.endswith(b"\n") else b"\n" + data + b"\n"
    if b"\r" in buffer:
        buffer = buffer.replace(b"\r\n", b"\n")
    classes = np.frombuffer(buffer.translate(_CLASS_OF_BYTE), dtype=np.uint8)
    marks = ((classes[:-1] << 4) | classes[1:]).tobytes().translate(_PAIR_MARK)
    if b"\x00" in marks or b"SB" in marks or (b"MB" in marks and marks.count(b"MB") != marks.count(b"CMB")):
        return False
    return not (b"e-i" in buffer or b"\tnf" in buffer or b"\nnf" in buffer or b"in/" in buffer)


def cell_problem(token: str, allow_inf: bool) -> str | None:
    """What is wrong with one cell as a number (None: nothing)."""
    if not _NUMBER_TOKEN_RE.fullmatch(token):
        return f"{token!r} is not a number ({_NUMBER_HINT})" if token else f"empty value ({_NUMBER_HINT})"
    if token == NA:
        return None
    value = float(token)
    if math.isinf(value):
        if "inf" not in token:
            return f"{token!r} is beyond the float64 range"
        if not allow_inf:
            return f"{token!r}: the value must be finite"
    elif value == 0.0 and any(c in "123456789" for c in token.partition("e")[0]):
        return f"{token!r} is below the float64 range (it would read as 0)"
    return None


def _locate_number_problem(tokens, path: Path, column_label: str, first_line: int, allow_inf: bool) -> None:
    for offset, token in enumerate(tokens):
        problem = cell_problem(token, allow_inf)
        if problem:
            raise RecordingFormatError(f"{path}, line {first_line + offset}, {column_label}: {problem}")


def parse_numbers(
    tokens: tuple[str, ...] | list[str],
    path: Path,
    column_label: str,
    first_line: int,
    *,
    allow_int: bool = True,
    allow_inf: bool = True,
    screened: bool = False,
) -> np.ndarray:
    """Parse one column of cells: int64 if every cell is an integer literal, else float64 (n/a -> NaN).

    Every cell must follow :data:`NUMBER_GRAMMAR` (``screened``: the caller has checked that already, for the
    whole file); ``allow_inf`` is False for the columns the writer keeps finite (times, onsets). Python's
    ``float`` is correctly rounded, so the shortest ``repr`` written by this module comes back with the same bits.

    Raises
    ------
    RecordingFormatError
        Naming the line and column of the first cell that is not such a number, is beyond int64 (an integer
        column) or the float64 range, or is infinite where ``allow_inf`` is False.
    """
    count = len(tokens)
    if not count:
        return np.array([], dtype=np.float64)
    joined = "\t".join(tokens)
    if not screened and not (joined.isascii() and numbers_screen(joined.encode("ascii"))):
        _locate_number_problem(tokens, path, column_label, first_line, allow_inf)
    if allow_int and not joined.translate(_INT_LITERAL_CHARS):
        try:
            return np.fromiter(map(int, tokens), dtype=np.int64, count=count)
        except (OverflowError, ValueError):  # ValueError: more digits than Python converts
            offset = next((k for k, t in enumerate(tokens) if not -(2**63) <= int(t[:25]) < 2**63), 0)
            raise RecordingFormatError(
                f"{path}, line {first_line + offset}, {column_label}: the integer "
                f"{tokens[offset][:30]!r}{'...' if len(tokens[offset]) > 30 else ''} is "
                f"beyond the int64 range"
            ) from None
    try:
        values = np.fromiter(map(float, tokens), dtype=np.float64, count=count)
    except ValueError:  # usually n/a cells
        try:
            values = np.fromiter(map(float, ("nan" if t == NA else t for t in tokens)), dtype=np.float64, count=count)
        except ValueError:
            _locate_number_problem(tokens, path, column_label, first_line, allow_inf)
            raise RecordingFormatError(f"{path}, {column_label}: a value is not a number") from None
    infinite = np.isinf(values)
    if infinite.any() and (not allow_inf or joined.count("inf") != np.count_nonzero(infinite)):
        _locate_number_problem(tokens, path, column_label, first_line, allow_inf)
    if "e-" in joined:
        for offset in np.flatnonzero(values == 0.0).tolist():
            if "e" in tokens[offset]:
                _locate_number_problem(tokens[offset : offset + 1], path, column_label, first_line + offset, allow_inf)
    return values
