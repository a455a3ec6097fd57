"""How to cite morphowound and the model's paper: one source, three forms.

The metadata below is the one source: :func:`cff` renders it as the repository's
``CITATION.cff`` (a test checks that the two agree, byte for byte), :func:`bibtex` as
BibTeX entries (``Bowden2016`` for the paper, ``morphowound`` for the software) and
:func:`text` as a sentence. ``morphowound cite --format bibtex|cff|text`` prints them.

>>> from morphowound.citation import bibtex
>>> bibtex().startswith("@article{Bowden2016,")
True
"""

from __future__ import annotations

from typing import Any

from ._version import __version__

__all__ = ["FORMATS", "PAPER", "SOFTWARE", "bibtex", "cff", "cite", "paper_bibtex", "paper_text",
           "text"]

#: The software.
SOFTWARE: dict[str, Any] = {
    "title": "morphowound: a morphoelastic model of dermal wound closure",
    "version": __version__,
    "authors": ["morphowound developers"],
    "message": "If you use morphowound, please cite the model's paper and this software.",
}
#: The paper whose model morphowound implements (its preferred citation).
PAPER: dict[str, Any] = {
    "key": "Bowden2016",
    "title": "A morphoelastic model for dermal wound closure",
    "authors": [("Bowden", "L. G."), ("Byrne", "H. M."), ("Maini", "P. K."),
                ("Moulton", "D. E.")],
    "journal": "Biomechanics and Modeling in Mechanobiology",
    "volume": 15,
    "issue": 3,  # in the BibTeX; CITATION.cff does not give it
    "start": 663,
    "end": 681,
    "year": 2016,
    "doi": "10.1007/s10237-015-0716-7",
}
#: The forms :func:`cite` gives.
FORMATS = ("bibtex", "cff", "text")


def paper_bibtex() -> str:
    """The paper as a BibTeX entry ``@article{Bowden2016, ...}``."""
    authors = " and ".join(f"{family}, {given}" for family, given in PAPER["authors"])
    return "\n".join([
        f"@article{{{PAPER['key']},",
        f"  author = {{{authors}}},",
        f"  title = {{{PAPER['title']}}},",
        f"  journal = {{{PAPER['journal']}}},",
        f"  volume = {{{PAPER['volume']}}},",
        f"  number = {{{PAPER['issue']}}},",
        f"  pages = {{{PAPER['start']}--{PAPER['end']}}},",
        f"  year = {{{PAPER['year']}}},",
        f"  doi = {{{PAPER['doi']}}},",
        "}",
    ])


def paper_text() -> str:
    """The paper as one plain-text reference (no final full stop)."""
    names = [f"{given} {family}" for family, given in PAPER["authors"]]
    authors = ", ".join(names[:-1]) + " and " + names[-1]
    return (f"{authors}, \"{PAPER['title']}\", {PAPER['journal']} {PAPER['volume']} "
            f"({PAPER['year']}) {PAPER['start']}-{PAPER['end']}, doi:{PAPER['doi']}")


def bibtex() -> str:
    """The paper (``@article{Bowden2016, ...}``) and the software (``@software{morphowound,
    ...}``) as BibTeX."""
    paper = paper_bibtex()
    software = "\n".join([
        "@software{morphowound,",
        f"  author = {{{{{' and '.join(SOFTWARE['authors'])}}}}},",
        f"  title = {{{SOFTWARE['title']}}},",
        f"  version = {{{SOFTWARE['version']}}},",
        "}",
    ])
    return paper + "\n\n" + software + "\n"


def cff() -> str:
    """The Citation File Format text (the repository's ``CITATION.cff``)."""
    lines = [
        "cff-version: 1.2.0",
        f'message: "{SOFTWARE["message"]}"',
        f'title: "{SOFTWARE["title"]}"',
        f"version: {SOFTWARE['version']}",
        "type: software",
        "authors:",
        *(f'  - name: "{name}"' for name in SOFTWARE["authors"]),
        "preferred-citation:",
        "  type: article",
        f'  title: "{PAPER["title"]}"',
        "  authors:",
    ]
    for family, given in PAPER["authors"]:
        lines += [f"    - family-names: {family}", f"      given-names: {given}"]
    lines += [
        f'  journal: "{PAPER["journal"]}"',
        f"  volume: {PAPER['volume']}",
        f"  start: {PAPER['start']}",
        f"  end: {PAPER['end']}",
        f"  year: {PAPER['year']}",
        f"  doi: {PAPER['doi']}",
    ]
    return "\n".join(lines) + "\n"


def text() -> str:
    """The paper and the software as one plain-text reference each."""
    return (f"{paper_text()}.\n{', '.join(SOFTWARE['authors'])}, {SOFTWARE['title']}, version "
            f"{SOFTWARE['version']}.\n")


def cite(format: str = "bibtex") -> str:
    """The citation in ``format`` (one of :data:`FORMATS`)."""
    from .validation import check_choice

    return {"bibtex": bibtex, "cff": cff, "text": text}[check_choice(format, "format",
                                                                     FORMATS)]()
