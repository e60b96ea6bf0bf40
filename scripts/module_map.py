"""Print the module map of docs/architecture.md: every module of the packages, one line each (its
docstring's first sentence) with its line count.

    .venv/bin/python scripts/module_map.py            # print it
    .venv/bin/python scripts/module_map.py --write    # rewrite the map in docs/architecture.md

``tests/test_docs.py`` checks that the map in the docs is what this prints.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("glove", "spotting", "teleop")
BEGIN, END = "<!-- module map: begin -->", "<!-- module map: end -->"


def _summary(path: Path) -> str:
    doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
    first = " ".join(doc.strip().split("\n\n")[0].split())
    first = first.split(". ")[0].rstrip(".")
    return first if len(first) <= 100 else first[:99] + "…"


def module_map() -> str:
    lines = ["```"]
    for top in PACKAGES:
        for path in sorted((ROOT / top).rglob("*.py")):
            rel = path.relative_to(ROOT)
            if path.name == "__init__.py" and rel.parent.as_posix() != top:
                name = rel.parent.as_posix() + "/"
            elif path.name == "__init__.py":
                name = f"{top}/"
            else:
                name = rel.as_posix()
            n = len(path.read_text(encoding="utf-8").splitlines())
            lines.append(f"{name:<42} {n:>4}  {_summary(path)}")
    lines.append("```")
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    text = module_map()
    if "--write" not in argv:
        print(text)
        return 0
    doc = ROOT / "docs" / "architecture.md"
    old = doc.read_text(encoding="utf-8")
    a, b = old.index(BEGIN) + len(BEGIN), old.index(END)
    doc.write_text(old[:a] + "\n" + text + "\n" + old[b:], encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
