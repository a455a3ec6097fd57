"""``python -m morphowound``: the command-line interface."""

from .cli.app import run

if __name__ == "__main__":  # (not again in a worker process that imports this module)
    run()
