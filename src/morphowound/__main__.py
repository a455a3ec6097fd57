"""``python -m morphowound``: the command-line interface."""

from .cli.app import run

run()
