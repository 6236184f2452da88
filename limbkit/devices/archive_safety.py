"""Zip archives read safely, in memory: no path traversal, links, encryption or decompression bombs.

:func:`safe_zip_members` checks every member of an archive against :class:`ArchiveLimits` before any is read;
:func:`read_member` then reads one in bounded chunks. Unsafe input is a :class:`~limbkit.devices.errors.DecodeError`
naming the member.
"""

from __future__ import annotations

import re
import stat
import zipfile
from dataclasses import dataclass
from pathlib import PurePosixPath

from limbkit.devices.errors import DecodeError


@dataclass(frozen=True)
class ArchiveLimits:
    """Limits that refuse decompression bombs before any member is read.

    A member larger than ``ratio_floor_bytes`` may expand at most ``max_compression_ratio`` times its
    compressed size (numeric CSV compresses a few times, a bomb a thousand times).
    """

    max_members: int = 10_000
    max_member_bytes: int = 512 * 2**20
    max_total_bytes: int = 2 * 2**30
    max_compression_ratio: float = 100.0
    ratio_floor_bytes: int = 2**20


_DRIVE = re.compile(r"^[A-Za-z]:")


def check_member_name(name: str, archive: str = "archive") -> PurePosixPath:
    """The member path as a relative POSIX path, or DecodeError if it could escape an extraction folder."""
    if "\0" in name:
        raise DecodeError(f"{archive}: member name {name!r} contains a NUL byte")
    normalised = name.replace("\\", "/")
    if normalised.startswith("/") or _DRIVE.match(normalised):
        raise DecodeError(f"{archive}: refusing absolute member path {name!r}")
    parts = [part for part in normalised.split("/") if part not in ("", ".")]
    if ".." in parts:
        raise DecodeError(f"{archive}: refusing member path {name!r} (path traversal with '..')")
    return PurePosixPath(*parts) if parts else PurePosixPath(".")


def safe_zip_members(
    archive: zipfile.ZipFile, label: str, limits: ArchiveLimits = ArchiveLimits()
) -> list[zipfile.ZipInfo]:
    """Check every member of ``archive`` against path traversal, links, encryption and ``limits``.

    Returns the regular-file members. Raises DecodeError for the first unsafe one, naming it.
    """
    infos = archive.infolist()
    if len(infos) > limits.max_members:
        raise DecodeError(f"{label}: {len(infos)} members, more than the limit of {limits.max_members}")
    total = 0
    files = []
    for info in infos:
        check_member_name(info.filename, label)
        mode = info.external_attr >> 16
        if stat.S_ISLNK(mode):
            raise DecodeError(f"{label}: refusing symbolic link member {info.filename!r}")
        if info.flag_bits & 0x1:
            raise DecodeError(f"{label}: member {info.filename!r} is encrypted")
        if info.is_dir():
            continue
        if info.file_size > limits.max_member_bytes:
            raise DecodeError(
                f"{label}: member {info.filename!r} expands to {info.file_size} bytes, over the limit of "
                f"{limits.max_member_bytes}"
            )
        expansion = info.file_size / max(info.compress_size, 1)
        if info.file_size > limits.ratio_floor_bytes and expansion > limits.max_compression_ratio:
            raise DecodeError(
                f"{label}: member {info.filename!r} expands {expansion:.0f} times "
                f"(limit {limits.max_compression_ratio:.0f}); refusing a possible decompression bomb"
            )
        total += info.file_size
        if total > limits.max_total_bytes:
            raise DecodeError(f"{label}: members expand to more than {limits.max_total_bytes} bytes in total")
        files.append(info)
    return files


def read_member(archive: zipfile.ZipFile, info: zipfile.ZipInfo, label: str) -> bytes:
    """The bytes of a member checked by :func:`safe_zip_members`, never more than its declared size."""
    # The declared size was checked; zipfile stops at it and verifies the CRC, but read in bounded chunks
    # anyway so a lying header can never make us hold more than declared.
    chunks, size = [], 0
    with archive.open(info) as handle:
        while True:
            chunk = handle.read(1 << 20)
            if not chunk:
                break
            size += len(chunk)
            if size > info.file_size:
                raise DecodeError(f"{label}: member {info.filename!r} is larger than its declared size")
            chunks.append(chunk)
    return b"".join(chunks)


__all__ = ["ArchiveLimits", "check_member_name", "safe_zip_members", "read_member"]
