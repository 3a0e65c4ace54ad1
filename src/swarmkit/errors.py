"""One exception type for every user-facing error.

The CLI catches :class:`SwarmkitError` and prints its message as a single line (exit status 2), so a message
must name the file, key or value at fault and say what was expected.
"""


class SwarmkitError(ValueError):
    """Bad input from a user: a file, key or value that is not what swarmkit expects."""
