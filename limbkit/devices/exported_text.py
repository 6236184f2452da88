"""The text of exported sensor files: decoded as UTF-8, numbers parsed strictly (a damaged file is a DecodeError).

Shared by the smartphone importers (:mod:`limbkit.devices.phone`) and the Xsens MT Manager export reader.
"""

from __future__ import annotations

import re
from pathlib import Path

from limbkit.devices.errors import DecodeError


def read_text(path: Path, data: bytes | None = None) -> str:
    """File contents as text (UTF-8, BOM tolerated); undecodable bytes are a DecodeError naming the file."""
    if data is None:
        data = Path(path).read_bytes()
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise DecodeError(f"{path}: not UTF-8 text ({error})") from None


NUMBER_PATTERN = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
"""A number as the exports write them: ASCII decimal digits, optional sign, point and exponent. Python's
``float`` also takes ``inf``, ``nan``, ``1_000`` and non-ASCII digits, which no export writes: such a field is a
corrupted file, not a value."""


def parse_number(value: str, where: str) -> float:
    """One number of an export; DecodeError naming ``where`` for anything else, or a number beyond float64."""
    text = value.strip()
    if not NUMBER_PATTERN.fullmatch(text):
        raise DecodeError(
            f"{where}: {value[:40]!r} is not a decimal number; the file is damaged or not this export format"
        )
    number = float(text)
    if number in (float("inf"), float("-inf")):
        raise DecodeError(f"{where}: {value[:40]!r} is beyond the float64 range; the file is damaged")
    return number


__all__ = ["read_text", "parse_number", "NUMBER_PATTERN"]
