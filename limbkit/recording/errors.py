"""The two errors of recording files: one that breaks the format, and its subclass for a recording changed after
it was written.
"""

from __future__ import annotations


class RecordingFormatError(ValueError):
    """A recording file (or a Recording about to be written) breaks the format.

    The message always names the file, and the line / column / field where it applies. A file that cannot be read
    at all (:class:`limbkit._io.UnreadableFileError`: not a regular file, too large, not UTF-8, invalid JSON) is
    reported as this error too, with the same message: to a reader of recordings both mean "this recording is
    not in the format", and one class is what callers catch.
    """


class RecordingChangedError(RecordingFormatError):
    """A recording whose files no longer match the content digest written with them (see
    :func:`recording_content_digest`): it was changed, or cut, after it was written.
    """
