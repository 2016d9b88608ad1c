"""The one kind of error that ends a service for good: a file or a setting it cannot start with.

A crash is worth a restart; a wrong decoder file, model-library file, rig config or parameter is
not: the next start fails the same way. Each error type of such a file subclasses
:class:`ConfigError`, whose message names the file (or flag), the reason and the fix; ``ait run``
prints it in one line and exits with ``EXIT_CONFIG``, which the launcher does not restart.
"""

EXIT_CONFIG = 78  # sysexits.h's EX_CONFIG: "something was found in an unconfigured or misconfigured state"


class ConfigError(ValueError):
    """A file or a setting that a service or tool cannot start with; the message says which and why."""
