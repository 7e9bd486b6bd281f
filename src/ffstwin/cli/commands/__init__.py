"""The ``ffstwin`` commands, one module each: its ``add_parser(sub)`` adds the command's
subparser (or group) to the top-level ``sub`` and sets each subcommand's job
(``set_defaults(func=...)``, a function of the same module that checks the arguments, runs the
job module beside :mod:`ffstwin.cli` and prints the result). Each imports only argparse and the
argument checks at module level, so ``ffstwin --help`` imports no MuJoCo.
"""

__all__: list[str] = []
