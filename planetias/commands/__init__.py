"""The ``planetias`` subcommands, one module per topic.

Subcommands live in the modules of :mod:`planetias.commands` (files
``planetias/commands/<topic>.py``), found and imported when the parser is built, not when this
module is imported. To add a command, create such a file with a ``register`` function::

    # planetias/commands/simulate.py
    from .support import CommandFailed, add_command, emit_json, load_from_args

    def register(subparsers):
        parser = add_command(subparsers, "simulate", run, help="simulate the carrier IAS")
        parser.add_argument("--out", metavar="DIR", help="...")

    def run(args):
        import planetias                       # heavy imports inside the handler
        scenario = load_from_args(args)        # SCENARIO and --set are already parsed
        result = planetias.simulate(scenario, quiet=args.quiet)
        if args.json:
            emit_json(result.to_dict())
        return 0

``add_command`` gives every command ``SCENARIO``, repeated ``--set KEY=VALUE``, ``--json``,
``--quiet``, ``-v`` and ``--traceback``. Nothing else needs editing. Keep imports of heavy
modules (casadi, matplotlib) inside the handler so that every command starts fast; a command
computes nothing itself.
"""
