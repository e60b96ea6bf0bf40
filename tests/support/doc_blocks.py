"""The shell blocks of the Markdown docs and their ``docs-test`` markers (tests/test_docs*.py).

Every shell block (```` ```sh ````, ``bash``, ``shell``, ``console``, or an untagged block of
commands) in README.md and docs/*.md carries a marker on the line before its fence, an HTML
comment that Markdown renders as nothing:

- ``<!-- docs-test: skip (reason: WHY) -->``: not run, and why (hardware, a display, minutes of
  work: name the test that covers it);
- ``<!-- docs-test: run -->``: ``tests/test_docs_blocks.py`` (slow) runs it in a fresh folder and
  wants exit 0 from every command; options follow, comma-separated, each ``key: "value"``:
  ``expect`` (text the output must hold; repeatable), ``expect-re`` (a regular expression it must
  match; repeatable), ``ignore`` (a regular expression for what differs from run to run, such as
  a wall time: blanked in the output and in the block's shown output before they are compared;
  repeatable), ``timeout`` (seconds, default 120), and ``serve`` with ``port``: a command started
  before the block that prints a port on its first line (the glove emulator), whose port replaces
  the block's ``port`` text.

A ``sh`` block runs as one ``bash -e -o pipefail`` script. A ``console`` block is a transcript:
each ``$ `` line is a command, run on its own, and the lines under it are its output, which must
equal the command's standard output line for line (a command shown without output is not compared).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

SHELL_LANGS = frozenset({"sh", "bash", "shell", "console", "zsh"})
COMMAND_WORDS = ("glove-teleop", "python", "python3", "make", "bash", "rerun", "pip", ".venv/")
DEFAULT_TIMEOUT_S = 120.0  # a safety net, not a figure: most blocks take 4-30 s on 2 loaded cores
OPTIONS = frozenset({"expect", "expect-re", "ignore", "timeout", "serve", "port"})

FENCE = re.compile(r"^(\s*)```(\S*)\s*$")
MARKER = re.compile(r"^\s*<!--\s*docs-test:\s*(?P<body>.*?)\s*-->\s*$")
OPTION = re.compile(r'\s*,\s*(?P<key>[\w-]+):\s*(?:"(?P<quoted>(?:[^"\\]|\\.)*)"|(?P<bare>[\w.]+))')


def _named(doc: Path) -> str:
    """A doc's path as messages give it: from the repository root when it is in the repository."""
    return str(doc.relative_to(ROOT)) if doc.is_relative_to(ROOT) else str(doc)


class MarkerError(ValueError):
    """A ``docs-test`` marker that does not parse; the message says what was expected."""


@dataclass(frozen=True)
class Marker:
    """What a ``docs-test`` marker asks: ``run`` (with its checks) or ``skip`` (with a reason)."""

    action: str
    reason: str = ""
    expects: tuple[str, ...] = ()
    expect_res: tuple[str, ...] = ()
    ignores: tuple[str, ...] = ()
    timeout_s: float = DEFAULT_TIMEOUT_S
    serve: str = ""
    port: str = ""


@dataclass(frozen=True)
class Block:
    """One fenced block of a doc: where its fence is (1-based line), its tag, code and marker."""

    doc: Path
    line: int
    lang: str
    code: str
    marker: Marker | None = None
    marker_error: str = ""

    @property
    def where(self) -> str:
        return f"{_named(self.doc)}:{self.line}"

    @property
    def is_shell(self) -> bool:
        if self.lang in SHELL_LANGS:
            return True
        if self.lang:
            return False
        lines = [ln.strip() for ln in self.code.splitlines() if ln.strip()]
        return any(ln.startswith("$ ") or ln.startswith(COMMAND_WORDS) for ln in lines)


@dataclass(frozen=True)
class Command:
    """A command of a ``console`` transcript and the output lines shown under it."""

    text: str
    output: tuple[str, ...] = ()


def parse_marker(body: str) -> Marker:
    """The marker of the text between ``docs-test:`` and ``-->``.

    Raises:
        MarkerError: neither ``run[, key: "value"]...`` nor ``skip (reason: WHY)``.
    """
    if body.startswith("skip"):
        m = re.fullmatch(r"skip\s*\(reason:\s*(?P<reason>.*)\)", body)
        if m is None or not m["reason"].strip():
            raise MarkerError(f"expected 'skip (reason: WHY)' with a reason, got {body!r}")
        return Marker("skip", reason=m["reason"].strip())
    if not body.startswith("run"):
        raise MarkerError(f"expected 'run' or 'skip (reason: WHY)', got {body!r}")
    rest, pos = body[3:], 0
    opts: dict[str, list[str]] = {}
    while pos < len(rest):
        m = OPTION.match(rest, pos)
        if m is None:
            raise MarkerError(f"expected ', key: \"value\"' at {rest[pos:]!r} (marker {body!r})")
        key = m["key"]
        if key not in OPTIONS:
            raise MarkerError(f"unknown option {key!r}; expected one of {sorted(OPTIONS)}")
        value = m["bare"] if m["quoted"] is None else m["quoted"].replace('\\"', '"')
        opts.setdefault(key, []).append(value)
        pos = m.end()
    for key in ("timeout", "serve", "port"):
        if len(opts.get(key, [])) > 1:
            raise MarkerError(f"option {key!r} given twice in {body!r}")
    if bool(opts.get("serve")) != bool(opts.get("port")):
        raise MarkerError(f"'serve' and 'port' go together, got {body!r}")
    for rx in opts.get("expect-re", []) + opts.get("ignore", []):
        try:
            re.compile(rx)
        except re.error as exc:
            raise MarkerError(f"bad regular expression {rx!r}: {exc}") from None
    try:
        timeout_s = float(opts.get("timeout", [DEFAULT_TIMEOUT_S])[0])
    except ValueError:
        raise MarkerError(f"timeout must be seconds, got {opts['timeout'][0]!r}") from None
    return Marker(
        "run",
        expects=tuple(opts.get("expect", [])),
        expect_res=tuple(opts.get("expect-re", [])),
        ignores=tuple(opts.get("ignore", [])),
        timeout_s=timeout_s,
        serve=opts.get("serve", [""])[0],
        port=opts.get("port", [""])[0],
    )


def doc_blocks(doc: Path) -> tuple[list[Block], list[str]]:
    """The fenced blocks of ``doc`` with their markers, and the problems of markers in no place.

    A marker belongs to the fence on the next line; one anywhere else is reported as stray.
    """
    lines = doc.read_text(encoding="utf-8").splitlines()
    blocks: list[Block] = []
    stray: list[str] = []
    i = 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if m is None:
            if MARKER.match(lines[i]) and not (i + 1 < len(lines) and FENCE.match(lines[i + 1])):
                stray.append(f"{_named(doc)}:{i + 1}: a docs-test marker not before a fence")
            i += 1
            continue
        indent, lang = m.group(1), m.group(2)
        start = i
        body: list[str] = []
        i += 1
        while i < len(lines) and not re.match(rf"^{indent}```\s*$", lines[i]):
            body.append(lines[i][len(indent) :] if lines[i].startswith(indent) else lines[i])
            i += 1
        i += 1  # the closing fence
        marker, error = None, ""
        prev = MARKER.match(lines[start - 1]) if start > 0 else None
        if prev is not None:
            try:
                marker = parse_marker(prev["body"])
            except MarkerError as exc:
                error = str(exc)
        blocks.append(Block(doc, start + 1, lang, "\n".join(body) + "\n", marker, error))
    return blocks, stray


def shell_blocks() -> list[Block]:
    """Every shell block of README.md and docs/*.md, in file order."""
    return [b for doc in DOCS for b in doc_blocks(doc)[0] if b.is_shell]


def transcript(code: str) -> list[Command]:
    """The commands of a ``console`` block (``$ `` lines, ``\\`` continued) and their output."""
    commands: list[Command] = []
    lines = code.splitlines()
    i = 0
    while i < len(lines):
        if not lines[i].startswith("$ "):
            if commands:
                last = commands[-1]
                commands[-1] = Command(last.text, (*last.output, lines[i]))
            elif lines[i].strip():
                raise MarkerError(
                    f"a console block starts with output, not a '$ ' line: {lines[i]!r}"
                )
            i += 1
            continue
        text = lines[i][2:]
        while text.endswith("\\") and i + 1 < len(lines):
            i += 1
            text = text + "\n" + lines[i]
        commands.append(Command(text))
        i += 1
    return commands
