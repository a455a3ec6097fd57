"""``python -m morphowound``: the command-line interface."""

from .cli import main

main(prog_name="morphowound")
