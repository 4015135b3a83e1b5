"""The ``planetias`` subcommands, one module per topic (:mod:`planetias.cli` finds them)."""
