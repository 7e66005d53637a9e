"""Command-line interface: ``icegallop COMMAND CASE [options]``.

Thin by design: parse, call the public API, print. Human-readable tables go to stdout;
``--json`` prints exactly one JSON object to stdout instead; progress, warnings and errors
go to stderr. Invalid input exits with status 2 and a one-line message naming the field or
option; a solver that does not converge exits with status 1 and says what it tried; Ctrl-C
stops at once with one line and status 130. Output files (``--out``, ``--plot``) are
checked before anything is computed.
"""

from icegallop.cli.group import main

__all__ = ["main"]
