"""Reproductions of the paper's figures (Figs 3-16) as matplotlib Figures.

:data:`FIGURES` maps a paper figure number to its analysis, its plot, caption and
parameter set; :func:`make_figure` computes and draws one, :func:`figure_data`
gives its Dataset, and :func:`make_all` writes every figure with its data and an
index (``morphowound figures --out DIR``). The style is :mod:`.style`.

>>> from morphowound.figures import make_figure
>>> make_figure(14).savefig("fig14.png")      # doctest: +SKIP
"""

from __future__ import annotations

from .catalog import FIGURES, FigureSpec, figure_data, make_all, make_figure

__all__ = ["FIGURES", "FigureSpec", "figure_data", "make_all", "make_figure"]
