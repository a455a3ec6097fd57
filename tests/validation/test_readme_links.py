"""The README links only files that exist (its images are on the site, drawn by `make docs`)."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_every_relative_link_of_the_readme_exists():
    text = (ROOT / "README.md").read_text()
    links = re.findall(r"\]\(([^)\s]+)\)", text)
    local = [link.split("#")[0] for link in links if not re.match(r"[a-z]+://", link)]
    assert local, "the README links the documentation pages"
    missing = [link for link in local if not (ROOT / link).exists()]
    assert not missing, f"README links missing files: {missing}"


def test_the_readme_shows_no_committed_image():
    """An image committed beside the README goes stale when the figures change."""
    text = (ROOT / "README.md").read_text()
    assert not re.search(r"!\[[^\]]*\]\(", text)
