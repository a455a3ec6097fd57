"""No file of the repository cites a file it does not contain (issue: SPEC.md and
VALIDATION.md live outside it; their content is docs/model.md)."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).parents[2]


def test_no_file_cites_spec_or_validation_md():
    pattern = re.compile(r"SPEC\.md|VALIDATION\.md|SPEC §|shared/SPEC|shared/VALIDATION")
    offenders = []
    for folder in ("src", "tests", "docs", "examples", "benchmarks"):
        for path in (ROOT / folder).rglob("*"):
            if path.suffix in {".py", ".md", ".toml", ".rst"} and path != Path(__file__):
                text = path.read_text(encoding="utf-8", errors="replace")
                offenders += [f"{path.relative_to(ROOT)}:{i + 1}"
                              for i, line in enumerate(text.splitlines())
                              if pattern.search(line)]
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert not pattern.search(readme)
    assert offenders == []
