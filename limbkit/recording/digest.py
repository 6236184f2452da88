"""The content digest of a recording: one SHA-256 over its files, stamped in ``*_motion.json`` on write and checked
on read, so that a recording changed after it was written is refused (:class:`RecordingChangedError`).
"""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from limbkit.recording.errors import RecordingChangedError
from limbkit.recording.info import RecordingInfo
from limbkit.recording.text_io import json_default

#: The key under ``meta["limbkit"]`` (``*_motion.json``) that holds the content digest.
CONTENT_DIGEST_FIELD = "content_sha256"
_DIGEST_HEADER = "limbkit recording content, SHA-256, v1"
_HEX64_RE = re.compile(r"[0-9a-f]{64}")


def strip_content_digest(sidecar: Mapping) -> dict:
    """``sidecar`` without ``limbkit.content_sha256`` (and without ``limbkit`` when that was all it held)."""
    out = dict(sidecar)
    own = out.get("limbkit")
    if isinstance(own, dict) and CONTENT_DIGEST_FIELD in own:
        own = {k: v for k, v in own.items() if k != CONTENT_DIGEST_FIELD}
        if own:
            out["limbkit"] = own
        else:
            del out["limbkit"]
    return out


def sha256_hex(content: str | bytes | None) -> str:
    """Hex SHA-256 of a text (as UTF-8) or bytes; ``-`` for None (a file that is not there)."""
    if content is None:
        return "-"
    return hashlib.sha256(content.encode("utf-8") if isinstance(content, str) else bytes(content)).hexdigest()


def recording_content_digest(
    motion_sha256_hex: str,
    channels_text: str | bytes,
    events_text: str | bytes | None,
    sidecar_without_digest: Mapping,
    *,
    channels_json_text: str | bytes | None,
    events_json_text: str | bytes | None,
) -> str:
    r"""The content digest of one recording, stored as ``meta["limbkit"]["content_sha256"]`` in ``*_motion.json``.

    It is the hex SHA-256 of the UTF-8 text of seven lines, each ending in ``\n``::

        limbkit recording content, SHA-256, v1
        motion.tsv <SHA-256 of the *_motion.tsv bytes>
        channels.tsv <SHA-256 of the *_channels.tsv bytes>
        channels.json <SHA-256 of the *_channels.json bytes, or - when there is no such file>
        events.tsv <SHA-256 of the *_events.tsv bytes, or ->
        events.json <SHA-256 of the *_events.json bytes, or ->
        motion.json <SHA-256 of the sidecar's canonical JSON without the digest field>

    The canonical JSON is ``json.dumps(sidecar, sort_keys=True, separators=(",", ":"), ensure_ascii=False)`` of
    the sidecar as JSON values (numpy scalars as numbers, tuples as lists), without ``limbkit.content_sha256``
    (and without ``limbkit`` when the digest was all it held): so the sidecar's layout (indentation, key order)
    is free, and its content is not. Texts are hashed as their UTF-8 bytes.

    Parameters
    ----------
    motion_sha256_hex : str
        SHA-256 (64 lowercase hex digits) of the motion file's bytes; a writer that appends rows keeps a running
        ``hashlib.sha256`` of what it wrote.
    channels_text, events_text : str or bytes
        The ``*_channels.tsv`` and ``*_events.tsv`` content (``events_text`` None: no events file).
    sidecar_without_digest : mapping
        The ``*_motion.json`` content (a digest field in it is ignored).
    channels_json_text, events_json_text : str or bytes or None
        The ``*_channels.json`` and ``*_events.json`` content, None for a file that is not there.

    Returns
    -------
    str
        64 lowercase hex digits.
    """
    if not isinstance(motion_sha256_hex, str) or not _HEX64_RE.fullmatch(motion_sha256_hex):
        raise ValueError(f"motion_sha256_hex must be 64 lowercase hex digits, got {motion_sha256_hex!r}")
    plain = json.loads(json.dumps(strip_content_digest(sidecar_without_digest), allow_nan=False, default=json_default))
    canonical = json.dumps(plain, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    lines = [
        _DIGEST_HEADER,
        f"motion.tsv {motion_sha256_hex}",
        f"channels.tsv {sha256_hex(channels_text)}",
        f"channels.json {sha256_hex(channels_json_text)}",
        f"events.tsv {sha256_hex(events_text)}",
        f"events.json {sha256_hex(events_json_text)}",
        f"motion.json {sha256_hex(canonical)}",
    ]
    return hashlib.sha256("".join(f"{line}\n" for line in lines).encode("utf-8")).hexdigest()


def with_content_digest(sidecar: Mapping, digest: str) -> dict:
    """A copy of the ``*_motion.json`` content ``sidecar`` with ``limbkit.content_sha256 = digest``.

    ``limbkit`` becomes (or stays) the last key and the digest its last entry, as :func:`write_recording` writes
    it; ``digest`` is :func:`recording_content_digest` of the files the sidecar goes with.

    Raises
    ------
    ValueError
        ``sidecar["limbkit"]`` is not an object, or ``digest`` is not 64 lowercase hex digits.
    """
    if not isinstance(digest, str) or not _HEX64_RE.fullmatch(digest):
        raise ValueError(f"a content digest is 64 lowercase hex digits, got {digest!r}")
    out = strip_content_digest(sidecar)
    own = out.pop("limbkit", None)
    if own is not None and not isinstance(own, Mapping):
        raise ValueError(f"meta['limbkit'] must be an object to hold the content digest, got {type(own).__name__}")
    out["limbkit"] = {**(own or {}), CONTENT_DIGEST_FIELD: digest}
    return out


@dataclass
class RecordingFiles:
    """What a reader of a recording read, for the digest: the texts and the sidecar as in the file."""

    motion_path: Path
    json_path: Path
    motion_sha256: str
    channels_text: str
    channels_json_text: str | None
    events_text: str | None
    events_json_text: str | None
    sidecar: dict
    sidecar_text: str

    def digest(self) -> str:
        """The content digest of these files (:func:`recording_content_digest`)."""
        return recording_content_digest(
            self.motion_sha256,
            self.channels_text,
            self.events_text,
            self.sidecar,
            channels_json_text=self.channels_json_text,
            events_json_text=self.events_json_text,
        )


def verify_content_digest(files: RecordingFiles) -> None:
    """Refuse a recording whose files differ from the digest written with them (no digest: nothing to check)."""
    info = RecordingInfo(files.sidecar)
    stamped = info.get(CONTENT_DIGEST_FIELD)
    acquisition = info.get("acquisition")
    if isinstance(acquisition, dict) and acquisition.get("complete") is False:
        # Still being recorded (or interrupted): rows are appended before the sidecar follows, so the files and
        # the digest of the last flush disagree for a moment; 'limbkit repair' closes such a recording and a
        # complete recording is checked.
        return
    folder = files.motion_path.parent
    what_now = (
        f"if its acquisition was interrupted, 'limbkit repair {folder}' closes it and records its content "
        f"again; after an edit on purpose, 'limbkit restamp {files.motion_path}' records the new content; "
        f"otherwise restore the recording from a copy"
    )
    if stamped is None:
        # A damaged key must not pass for a file that never had a digest: the field's name, or a digest left
        # under another key of limbkit's object, betray it.
        others = [k for k, v in info.items() if isinstance(v, str) and _HEX64_RE.fullmatch(v)]
        if f'"{CONTENT_DIGEST_FIELD}"' in files.sidecar_text or others:
            raise RecordingChangedError(
                f"{files.json_path}: the content digest 'limbkit.{CONTENT_DIGEST_FIELD}' is damaged or misplaced: "
                f"the recording changed after it was written; {what_now}"
            )
        return
    if not isinstance(stamped, str) or not _HEX64_RE.fullmatch(stamped):
        raise RecordingChangedError(
            f"{files.json_path}: 'limbkit.{CONTENT_DIGEST_FIELD}' is {stamped!r}, not 64 hex digits: the recording "
            f"changed after it was written; {what_now}"
        )
    if files.digest() != stamped:
        raise RecordingChangedError(
            f"{files.motion_path}: the recording changed after it was written: its files (motion, channels, events, "
            f"sidecars) do not match 'limbkit.{CONTENT_DIGEST_FIELD}' in {files.json_path.name}; {what_now}"
        )
