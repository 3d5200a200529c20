"""``mmgen generate`` and ``mmgen export`` (code generation commands)."""


def add_commands(sub) -> None:
    """Register the code-generation subcommands on an argparse subparsers object."""
    return None
