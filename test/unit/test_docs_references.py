"""Every reference into the repository's documentation resolves (docs/conventions.md §9).

* ``docs/<file>.md §N`` anywhere in the tree (code, YAML comments, requirements, tests, README; a
  list such as ``§2, §3 and §5`` or ``§4,`` + newline + ``§11`` counts each number) names a file of
  ``docs/`` and a section of it: a heading ``## N. Title``. ``docs/<file>.md`` without a section
  names an existing file.
* Inside ``docs/``, links between the pages (``[design.md §14](design.md)``) name sections of the
  target, and a bare ``§N`` names a section of the page itself.
* Each page numbers its sections 1, 2, ... (code cites the numbers: they must not have gaps or
  repeats).
* Nothing cites the design and style notes that lived outside the repository (the upper-case
  DESIGN / STYLE ``.md`` files): a clone must be readable on its own.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterator
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DOCS = REPO / "docs"
PAGES = ("architecture.md", "design.md", "conventions.md")

#: Directories that hold no project sources (virtual environment, build products, outputs).
EXCLUDED_DIRS = frozenset(
    {".git", ".venv", "build", "install", "log", "out", "__pycache__", ".pytest_cache"}
)
#: This file spells out bad references on purpose (the checker's own tests below).
SELF = Path(__file__).resolve()

#: Old-style references still allowed, per file (repository-relative path -> count): files another
#: engineer was moving when the references were replaced; remove each entry once its file is fixed.
PENDING_OLD_REFERENCES: dict[str, int] = {}

_SEPARATOR = r"\s*(?:,|and|/|&)?\s*(?:#\s*)?"
#: ``docs/<file>.md`` optionally followed by one or more section numbers.
REFERENCE = re.compile(r"docs/(?P<page>[\w-]+\.md)(?P<sections>(?:" + _SEPARATOR + r"§\d+)*)")
#: A markdown link from one page to another, e.g. ``[design.md §8, §9](design.md)``.
LINK = re.compile(r"\[(?P<text>[^\]]*)\]\((?P<target>[\w-]+\.md)(?:#[^)]*)?\)")
SECTION = re.compile(r"§(\d+)")
HEADING = re.compile(r"^## (\d+)\. \S", re.MULTILINE)
#: A reference to the notes outside the repository (upper case, as they were spelled).
OLD_REFERENCE = re.compile(r"\b(?:DESIGN|STYLE)\.md\b")


def sections_of(text: str) -> list[int]:
    """The section numbers of a page, in order (``## N. Title`` headings)."""
    return [int(n) for n in HEADING.findall(text)]


def page_sections(docs: Path = DOCS) -> dict[str, set[int]]:
    """Page name -> its section numbers, for every ``*.md`` of ``docs``."""
    return {p.name: set(sections_of(p.read_text(encoding="utf-8"))) for p in docs.glob("*.md")}


def _line(text: str, offset: int) -> int:
    return text.count("\n", 0, offset) + 1


def reference_errors(text: str, where: str, pages: dict[str, set[int]]) -> tuple[int, list[str]]:
    """(number of references found, errors) of the ``docs/<file>.md §N`` references in ``text``."""
    found, errors = 0, []
    for match in REFERENCE.finditer(text):
        found += 1
        page, numbers = match["page"], [int(n) for n in SECTION.findall(match["sections"])]
        at = f"{where}:{_line(text, match.start())}: docs/{page}"
        if page not in pages:
            errors.append(f"{at}: no such file (docs/ has {', '.join(sorted(pages))})")
            continue
        for n in numbers:
            if n not in pages[page]:
                errors.append(
                    f"{at} §{n}: no section {n} (it has §{min(pages[page], default=0)}"
                    f"-§{max(pages[page], default=0)})"
                )
    return found, errors


def page_link_errors(text: str, where: str, pages: dict[str, set[int]]) -> list[str]:
    """Errors of the links between pages and of the bare ``§N`` of the page ``where``."""
    errors = []
    for match in LINK.finditer(text):
        target = match["target"]
        at = f"docs/{where}:{_line(text, match.start())}: [{match['text']}]({target})"
        if target not in pages:
            errors.append(f"{at}: no such page")
            continue
        errors += [
            f"{at}: no section {n} in {target}"
            for n in map(int, SECTION.findall(match["text"]))
            if n not in pages[target]
        ]
    # what is left: bare section numbers of this page (links and docs/... references removed)
    rest = REFERENCE.sub(lambda m: " " * len(m[0]), LINK.sub(lambda m: " " * len(m[0]), text))
    for match in SECTION.finditer(rest):
        if int(match[1]) not in pages[where]:
            errors.append(
                f"docs/{where}:{_line(text, match.start())}: §{match[1]}: no such "
                f"section of this page"
            )
    return errors


def tree_files(root: Path = REPO) -> Iterator[tuple[Path, str]]:
    """(path, text) of every text file of the tree outside :data:`EXCLUDED_DIRS` and this file."""
    for directory, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if d not in EXCLUDED_DIRS and not d.endswith(".egg-info"))
        for name in sorted(files):
            path = Path(directory) / name
            if path.resolve() == SELF or path.stat().st_size > 5_000_000:
                continue
            data = path.read_bytes()
            if b"\0" in data[:8192]:
                continue  # binary
            try:
                yield path, data.decode("utf-8")
            except UnicodeDecodeError:
                continue


@pytest.fixture(scope="module")
def pages() -> dict[str, set[int]]:
    return page_sections()


@pytest.fixture(scope="module")
def tree() -> list[tuple[str, str]]:
    return [(str(p.relative_to(REPO)), text) for p, text in tree_files()]


@pytest.mark.parametrize("page", PAGES)
def test_page_numbers_its_sections_from_one(page: str) -> None:
    numbers = sections_of((DOCS / page).read_text(encoding="utf-8"))
    assert numbers, f"docs/{page} has no '## N. Title' sections"
    assert numbers == list(range(1, len(numbers) + 1)), f"docs/{page} sections: {numbers}"


def test_tree_references_resolve(tree: list[tuple[str, str]], pages: dict[str, set[int]]) -> None:
    total, errors = 0, []
    for where, text in tree:
        found, bad = reference_errors(text, where, pages)
        total += found
        errors += bad
    assert not errors, "unresolved documentation references:\n" + "\n".join(errors)
    # the scan really reads the tree: the code cites the docs some 70 times
    assert total >= 50, f"only {total} docs/ references found: is the scan broken?"


def test_links_between_pages_resolve(pages: dict[str, set[int]]) -> None:
    errors = []
    for page in sorted(pages):
        errors += page_link_errors((DOCS / page).read_text(encoding="utf-8"), page, pages)
    assert not errors, "\n".join(errors)


def test_nothing_cites_the_notes_outside_the_repository(tree: list[tuple[str, str]]) -> None:
    errors = []
    for where, text in tree:
        hits = [_line(text, m.start()) for m in OLD_REFERENCE.finditer(text)]
        allowed = PENDING_OLD_REFERENCES.get(where, 0)
        if len(hits) > allowed:
            errors.append(f"{where}: lines {hits} (allowed {allowed}): cite docs/<page>.md §N")
    assert not errors, "references to notes that are not in the repository:\n" + "\n".join(errors)


# -- the checker itself ---------------------------------------------------------------------------

FAKE_PAGES = {"design.md": {1, 2, 3}, "conventions.md": {1, 2}}


@pytest.mark.parametrize(
    ("text", "bad"),
    [
        ("see docs/design.md §2", []),
        ("see docs/design.md §2, §3 and §1; docs/conventions.md §2", []),
        ("see docs/design.md", []),
        ("see docs/design.md §4", ["no section 4"]),
        ("see docs/manual.md §1", ["no such file"]),
        ("(thesis 3.4; docs/design.md §1,\n§3, §9)", ["no section 9"]),
        ("# docs/design.md §1,\n#   §7", ["no section 7"]),
        ("docs/conventions.md §3 and docs/design.md §5", ["no section 3", "no section 5"]),
    ],
)
def test_checker_finds_bad_references(text: str, bad: list[str]) -> None:
    found, errors = reference_errors(text, "x.py", FAKE_PAGES)
    assert found == text.count("docs/")
    assert len(errors) == len(bad) and all(b in e for b, e in zip(bad, errors)), errors


def test_checker_finds_bad_links_and_bare_sections() -> None:
    text = (
        "## 1. A\nsee §2 and [conventions.md §2](conventions.md), [x](design.md)\n"
        "## 2. B\nbut §5, [conventions §3](conventions.md) and [y §1](missing.md)\n"
    )
    errors = page_link_errors(text, "design.md", {**FAKE_PAGES, "design.md": {1, 2}})
    assert len(errors) == 3, errors
    assert "§5" in errors[2] and "no section 3" in errors[0] and "no such page" in errors[1]


@pytest.mark.parametrize(
    ("text", "hits"),
    [
        ("DESIGN" + ".md §9", 1),
        ("STYLE" + ".md section 4", 1),
        ("(" + "DESIGN" + ".md 9)", 1),
        ("docs/design.md §3", 0),
        ("a DESIGN note", 0),
    ],
)
def test_old_reference_detector(text: str, hits: int) -> None:
    assert len(OLD_REFERENCE.findall(text)) == hits


def test_sections_of_reads_numbered_headings_only() -> None:
    assert sections_of("# T\n## 1. A\ntext ## 9. no\n### 2. sub\n## 2. B\n## Notes\n") == [1, 2]
