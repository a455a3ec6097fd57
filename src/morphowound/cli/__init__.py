"""Command-line interface: ``morphowound COMMAND --help``.

A thin layer over the library: each command parses its options, calls library
functions, and prints or writes what they return. The checks of values are the
library's (:mod:`morphowound.validation`); bad input exits with status 2 and a one-line
message, a solver failure with status 1.

One module per command group, on the group :data:`main` (:mod:`.app`) with the shared
option decorators of :mod:`.options`:

* :mod:`.run` - ``reference``, ``params``, ``heal``, ``plot``;
* :mod:`.figures` - ``figure``, ``figures``;
* :mod:`.sweeps` - ``sweep``, ``sensitivity``;
* :mod:`.inference` - ``fit``, ``design``, ``identifiability``;
* :mod:`.compare` - ``compare``;
* :mod:`.explore` - ``explore``, ``report``;
* :mod:`.cite` - ``cite``;
* :mod:`.stability` - ``stability``;
* :mod:`.planar` - ``planar``.
"""

from __future__ import annotations

# importing the command modules registers their commands on main
from . import cite, compare, explore, figures, inference, planar, run, stability, sweeps  # noqa: F401
from .app import main

__all__ = ["main"]
