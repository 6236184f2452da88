"""The error of processing one session: a step refused its input; the message names the file or field."""


class SessionError(ValueError):
    """A session cannot be processed; the message names the file or field."""
