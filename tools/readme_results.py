"""Paste the files of a ``fuzzyterrain reproduce`` run into README.md (so the tables are generated,
never typed): ``python tools/readme_results.py RESULTS_DIR CONSOLE_LOG``.

``CONSOLE_LOG`` is what ``time fuzzyterrain reproduce --out RESULTS_DIR`` printed. The README
section between "### Run time" and "### Reading the results" is replaced.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def _demote(markdown: str) -> str:
    markdown = re.sub(r"^# ", "#### ", markdown, flags=re.MULTILINE)
    return re.sub(r"^## ", "##### ", markdown, flags=re.MULTILINE).strip()


def main(results: Path, console: Path) -> int:
    lines = [line for line in console.read_text().splitlines() if line.strip()]
    real = next(line for line in lines if line.startswith("real"))
    summary = [line for line in lines if not line.startswith(("real", "user", "sys"))]
    tables = [
        _demote((results / name).read_text()) for name in ("table1.md", "table2.md", "findings.md")
    ]
    section = "\n".join(
        [
            "### Run time",
            "",
            "Measured on this project's 2-core machine (BLAS pinned to one thread):",
            "",
            "```console",
            f"$ time fuzzyterrain reproduce --out {results.name}/",
            *summary,
            real,
            "```",
            "",
            "### What came out (pasted from that run by `tools/readme_results.py`)",
            "",
            "\n\n".join(tables),
            "",
            "",
        ]
    )
    text = README.read_text()
    start, end = text.index("### Run time"), text.index("### Reading the results")
    README.write_text(text[:start] + section + text[end:])
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1]), Path(sys.argv[2])))
