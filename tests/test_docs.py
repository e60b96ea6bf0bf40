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


# Every shell block is run by tests/test_docs_blocks.py (slow) or says why not
# (tests/support/doc_blocks.py describes the markers).


def test_every_shell_block_is_marked_run_or_skip_with_a_reason():
    from tests.support.doc_blocks import DOCS, doc_blocks

    problems = []
    for doc in DOCS:
        blocks, stray = doc_blocks(doc)
        problems += stray
        for b in blocks:
            if b.marker_error:
                problems.append(f"{b.where}: {b.marker_error}")
            elif b.is_shell and b.marker is None:
                problems.append(
                    f"{b.where}: a shell block without '<!-- docs-test: run -->' or "
                    "'<!-- docs-test: skip (reason: WHY) -->' on the line before its fence"
                )
            elif not b.is_shell and b.marker is not None:
                problems.append(f"{b.where}: a docs-test marker on a block that is not shell")
    assert problems == [], "\n".join(problems)


def test_the_docs_have_shell_blocks_that_run():
    from tests.support.doc_blocks import shell_blocks

    blocks = shell_blocks()
    runs = [b for b in blocks if b.marker is not None and b.marker.action == "run"]
    assert len(blocks) >= 20 and len(runs) >= 8, [b.where for b in blocks]


@pytest.mark.parametrize(
    ("body", "says"),
    [
        ("skip", "with a reason"),
        ("skip (reason:   )", "with a reason"),
        ("skip because slow", "with a reason"),
        ("walk", "expected 'run' or 'skip"),
        ('run, expect "x"', "expected ', key: \"value\"'"),
        ('run, wants: "x"', "unknown option 'wants'"),
        ('run, timeout: "soon"', "timeout must be seconds"),
        ('run, serve: "python -m emu"', "'serve' and 'port' go together"),
        ('run, expect-re: "(unclosed"', "bad regular expression"),
        ("run, timeout: 5, timeout: 6", "option 'timeout' given twice"),
    ],
)
def test_a_bad_marker_is_refused_saying_what_was_expected(body, says):
    from tests.support.doc_blocks import MarkerError, parse_marker

    with pytest.raises(MarkerError, match=re.escape(says)):
        parse_marker(body)


def test_a_marker_gives_its_reason_checks_and_timeout():
    from tests.support.doc_blocks import parse_marker

    assert parse_marker("skip (reason: needs a glove (a real one))").reason == (
        "needs a glove (a real one)"
    )
    m = parse_marker(
        r'run, expect: "a \"b\"", expect: "c, d", expect-re: "\d+ s", ignore: "[\d.]+ s wall", '
        'timeout: 90, serve: "python -m emu", port: "/dev/pts/3"'
    )
    assert m.action == "run" and m.expects == ('a "b"', "c, d")
    assert m.expect_res == (r"\d+ s",) and m.ignores == (r"[\d.]+ s wall",)
    assert (m.timeout_s, m.serve, m.port) == (90.0, "python -m emu", "/dev/pts/3")


def test_blocks_are_found_with_their_marker_and_untagged_commands_count_as_shell(tmp_path):
    from tests.support.doc_blocks import doc_blocks

    doc = tmp_path / "probe.md"
    text = (
        "<!-- docs-test: run -->\n```sh\nglove-teleop --version\n```\n\n"
        "```\n$ glove-teleop info x.npz\nfile x.npz\n```\n\n"
        "```\n glove ──▶ spotter\n```\n\n"
        "- a list\n\n  <!-- docs-test: skip (reason: shown, not run) -->\n  ```console\n"
        "  $ make test\n  ```\n\n<!-- docs-test: run -->\ntext, not a fence\n"
    )
    doc.write_text(text, encoding="utf-8")
    blocks, stray = doc_blocks(doc)
    assert [(b.line, b.lang, b.is_shell) for b in blocks] == [
        (2, "sh", True),
        (6, "", True),
        (11, "", False),
        (18, "console", True),
    ]
    assert blocks[0].marker is not None and blocks[0].marker.action == "run"
    assert blocks[1].marker is None
    assert blocks[3].marker is not None and blocks[3].marker.reason == "shown, not run"
    assert blocks[3].code == "$ make test\n"
    assert stray == [f"{doc}:22: a docs-test marker not before a fence"]


def test_a_console_transcript_splits_into_commands_and_their_output():
    from tests.support.doc_blocks import Command, transcript

    code = "$ a --x \\\n    --y\n$ b\nline 1\n\nline 2\n"
    assert transcript(code) == [
        Command("a --x \\\n    --y"),
        Command("b", ("line 1", "", "line 2")),
    ]


def test_the_readme_session_is_the_run_transcript_that_runs():
    """README's session block is skipped as the same commands as robot-cell.md's transcript."""
    from tests.support.doc_blocks import ROOT, doc_blocks, transcript

    def first(doc: str, needle: str):
        return next(b for b in doc_blocks(ROOT / doc)[0] if needle in b.code)

    readme = first("README.md", "glove-teleop run --glove sim")
    cell = first("docs/robot-cell.md", "$ glove-teleop run --glove sim")
    assert cell.marker is not None and cell.marker.action == "run"
    assert readme.code.splitlines() == [c.text for c in transcript(cell.code)]


# The synopsis in docs/glove-and-simulator.md names its values; these stand in for them.
PLACEHOLDERS = {"S": "1", "N": "1", "ID": "1"}


def _glove_teleop_lines(code: str) -> list[list[str]]:
    """The argument lists of the ``glove-teleop`` command lines of a shell block."""
    import shlex

    code = re.sub(r"\\\n", " ", code)
    variables = dict(re.findall(r"^(\w+)=(\S+)$", code, flags=re.M))
    argvs = []
    for line in code.splitlines():
        line = re.sub(r"^\$ ", "", line.strip())
        line = re.sub(r"^\.venv/bin/", "", line)
        if not line.startswith("glove-teleop "):
            continue
        line = re.sub(r"\[([^\]]*)\]", r"\1", line)  # a synopsis: its optional parts too
        line = re.sub(r"\$(\w+)", lambda m: variables.get(m[1], m[0]), line)
        argv = shlex.split(line, comments=True)[1:]
        argvs.append([PLACEHOLDERS.get(a, a) for a in argv])
    return argvs


def test_every_glove_teleop_command_in_the_docs_parses_run_or_skipped(capsys):
    """Skipped blocks are not run, but their options are the command line's own."""
    from teleop.cli.main import build_parser
    from tests.support.doc_blocks import shell_blocks

    parser = build_parser()
    bad, seen = [], 0
    for block in shell_blocks():
        for argv in _glove_teleop_lines(block.code):
            seen += 1
            try:
                parser.parse_args(argv)
            except SystemExit:
                err = capsys.readouterr().err.strip().splitlines()
                bad.append(
                    f"{block.where}: glove-teleop {' '.join(argv)}: {err[-1] if err else ''}"
                )
    assert bad == [] and seen >= 30, "\n".join(bad)


def test_every_make_target_the_docs_run_is_in_the_makefile():
    from tests.support.doc_blocks import shell_blocks

    makefile = (ROOT / "Makefile").read_text(encoding="utf-8")
    targets = set(re.findall(r"^([\w-]+):", makefile, flags=re.M))
    named = {
        (b.where, t)
        for b in shell_blocks()
        for t in re.findall(r"^(?:\$ )?make ([\w-]+)", b.code, flags=re.M)
    }
    assert len(named) >= 5 and {n for n in named if n[1] not in targets} == set()


TEST_REF = re.compile(r"(tests/[\w/]+\.py)::(\w+)")


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_every_test_the_docs_name_exists(doc):
    """A skip reason or a figure's source that names ``tests/FILE.py::test_name`` names a test
    that is there (a renamed test left README.md pointing at nothing)."""
    missing = []
    for path, name in sorted(set(TEST_REF.findall(doc.read_text(encoding="utf-8")))):
        file = ROOT / path
        if not file.exists() or not re.search(
            rf"^\s*(async )?def {name}\b", file.read_text(), re.M
        ):
            missing.append(f"{path}::{name}")
    assert missing == [], f"{doc.relative_to(ROOT)} names tests that do not exist"
