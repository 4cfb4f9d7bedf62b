"""The one error type of scene input: a message that names the file and the key path."""

from __future__ import annotations


class SceneError(ValueError):
    """Bad scene input.

    ``str(err)`` reads ``"<file>: <key.path>: <message>"``; the CLI prints exactly that line and
    exits with status 2, without a traceback.

    Parameters
    ----------
    message : what is wrong and, where it helps, what would be right.
    file : the scene file (or ``"--set"`` for a command-line override, or ``"<built-in name>"``).
    key : the dotted key path inside the file, e.g. ``"tool.rake"``.
    """

    def __init__(self, message: str, *, file: str | None = None, key: str | None = None):
        super().__init__(message)
        self.message = message
        self.file = file
        self.key = key

    def located(self, *, file: str | None = None, prefix: str | None = None) -> SceneError:
        """The same error with its file set (if unset) and its key prefixed by ``prefix``."""
        key = self.key
        if prefix:
            key = f"{prefix}.{key}" if key else prefix
        return SceneError(self.message, file=self.file or file, key=key)

    def __str__(self) -> str:
        parts = [p for p in (self.file, self.key) if p]
        return shown(": ".join([*parts, self.message]))


def shown(text: str) -> str:
    """``text`` printable as one line of UTF-8: bytes that were not UTF-8 in a file name or an
    argument (lone surrogates, PEP 383) are written ``\\xNN``, e.g. ``caf\\xe9.toml``."""
    try:
        return text.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")
    except UnicodeEncodeError:  # a surrogate that stands for no byte
        return text.encode("utf-8", "backslashreplace").decode("utf-8")
