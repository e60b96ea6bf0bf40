"""The documentation stays true to the tree: every path it names exists, every link resolves."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
TOPS = ("glove", "spotting", "teleop", "models", "tests", "scripts", "docs", ".ci")
PATH = re.compile(rf"`((?:{'|'.join(TOPS)})/[\w./-]*\.(?:py|xml|json|md|npz|csv|txt))`")
LINK = re.compile(r"\]\(((?!https?:|#)[^)#\s]+)(?:#[^)]*)?\)")


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_every_path_named_in_the_docs_exists(doc):
    text = doc.read_text(encoding="utf-8")
    missing = sorted({m for m in PATH.findall(text) if not (ROOT / m).exists()})
    assert missing == [], f"{doc.relative_to(ROOT)} names files that do not exist"


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_every_relative_link_resolves(doc):
    text = doc.read_text(encoding="utf-8")
    broken = sorted({m for m in LINK.findall(text) if not (doc.parent / m).exists()})
    assert broken == [], f"{doc.relative_to(ROOT)} links to files that do not exist"


def test_ci_runs_the_test_command_the_readme_gives():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert "make test" in readme
    assert re.search(r"^make test(\s|$)", ci, flags=re.M)


def test_the_module_map_in_the_architecture_is_current():
    import importlib.util

    spec = importlib.util.spec_from_file_location("module_map", ROOT / "scripts" / "module_map.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    doc = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    current = doc[doc.index(mod.BEGIN) + len(mod.BEGIN) : doc.index(mod.END)].strip()

    def modules(text: str) -> list[tuple[str, str]]:  # (module, summary): line counts may drift
        rows = [line.split(maxsplit=2) for line in text.splitlines() if not line.startswith("`")]
        return [(r[0], r[2] if len(r) > 2 else "") for r in rows]

    assert modules(current) == modules(mod.module_map()), (
        "run: .venv/bin/python scripts/module_map.py --write"
    )
