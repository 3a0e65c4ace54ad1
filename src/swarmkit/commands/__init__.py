"""Sub-commands of the ``swarmkit`` CLI, one module each (see :mod:`swarmkit.cli`)."""
