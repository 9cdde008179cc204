"""The repository stands on its own: nothing points at documents outside it.

The package, its docs, README and benchmarks may cite only documents that ship with the
repository, and every relative link in the Markdown pages must land on a file (and, for
``page.md#anchor``, on a heading) that exists. Test references written into the docs
(``tests/test_x.py::test_name``) must name tests that exist, so that "pinned by" stays
true as the suite changes.
"""

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCOPE = ("src", "docs", "benchmarks", "README.md", "pyproject.toml")
SKIP_DIRS = {".git", ".venv", "__pycache__", ".pytest_cache", "build", "dist", "report"}

# Documents that exist only beside the repository, never in it. Built from pieces so that
# widening SCOPE to tests/ would not flag this file itself.
_OUTSIDE = [re.escape(w) for w in ("PRODUCT", "ERRATA")]
FORBIDDEN = re.compile(
    r"\b(?:" + "|".join(_OUTSIDE) + r")\b"
    r"|\.\./" + "shared"
    r"|/" + "work/"
    r"|\b(?:dissertation|STYLE)\." + "md" + r"\b")
# A mention of a document file, e.g. docs/output.md or ../benchmarks/README.md.
DOC_PATH = re.compile(r"(?<![\w:/.-])((?:\.{1,2}/)?[\w./-]*[\w-]\.(?:md|rst|pdf))\b")
LINK = re.compile(r"(?<!!)\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
TEST_REF = re.compile(r"(tests/[\w/]+\.py)::(\w+)")


def tracked_files():
    """Files of the repository in SCOPE (``git ls-files``; a plain walk outside git)."""
    try:
        out = subprocess.run(["git", "ls-files", "-z", "--", *SCOPE], cwd=ROOT,
                             capture_output=True, check=True).stdout
        files = [ROOT / p for p in out.decode().split("\0") if p]
    except (OSError, subprocess.CalledProcessError):
        files = []
    if not files:
        for entry in SCOPE:
            base = ROOT / entry
            files += [base] if base.is_file() else [
                p for p in base.rglob("*")
                if p.is_file() and not SKIP_DIRS & set(p.relative_to(ROOT).parts)]
    return sorted(p for p in files if p.is_file())


def read_text(path):
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        return None          # binary (images, data): cannot cite a document


def forbidden_mentions(text):
    """``[(line, match)]`` of every pointer to a document outside the repository."""
    return [(text.count("\n", 0, m.start()) + 1, m.group(0))
            for m in FORBIDDEN.finditer(text)]


def missing_documents(text, where, root=ROOT):
    """Document paths mentioned in ``text`` that exist neither beside it nor at ``root``."""
    missing = []
    for m in DOC_PATH.finditer(text):
        name = m.group(1)
        if text[max(0, m.start() - 3):m.start()].endswith("://"):
            continue
        if not ((where / name).exists() or (root / name).exists()):
            missing.append(name)
    return missing


def strip_fences(markdown):
    """Markdown without its fenced code blocks (no headings or links in there)."""
    return re.sub(r"^```.*?^```", "", markdown, flags=re.S | re.M)


def strip_code(markdown):
    """Markdown without fenced blocks and inline code, where brackets are not links."""
    return re.sub(r"`[^`\n]*`", "", strip_fences(markdown))


def slug(heading):
    """The anchor a Markdown renderer (GitHub's rules) gives a heading."""
    text = re.sub(r"[`*]", "", heading.strip().lower())
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(markdown):
    seen, out = {}, set()
    for line in strip_fences(markdown).splitlines():
        m = re.match(r"#{1,6}\s+(.*?)\s*#*\s*$", line)
        if m:
            s = slug(m.group(1))
            n = seen.get(s, 0)
            seen[s] = n + 1
            out.add(s if n == 0 else f"{s}-{n}")
    return out


def broken_links(path, root=ROOT):
    """Relative links of Markdown file ``path`` that do not resolve inside ``root``."""
    text = path.read_text(encoding="utf-8")
    broken = []
    for target in LINK.findall(strip_code(text)):
        if re.match(r"[a-z][a-z0-9+.-]*:", target):          # http:, https:, mailto:
            continue
        file_part, _, anchor = target.partition("#")
        dest = (path.parent / file_part).resolve() if file_part else path
        if root.resolve() not in (dest, *dest.parents) or not dest.is_file():
            broken.append(target)
        elif anchor and dest.suffix == ".md" and anchor not in anchors(
                dest.read_text(encoding="utf-8")):
            broken.append(target)
    return broken


def markdown_pages():
    return [p for p in tracked_files()
            if p.suffix == ".md" and (p.parent == ROOT / "docs" or p == ROOT / "README.md")]


def test_scope_is_not_empty():
    files = {p.relative_to(ROOT).as_posix() for p in tracked_files()}
    assert "README.md" in files and "docs/dissertation-notes.md" in files
    assert any(f.startswith("src/coulomb_tether/") for f in files)


def test_nothing_points_outside_the_repository():
    hits = []
    for path in tracked_files():
        text = read_text(path)
        if text is None:
            continue
        rel = path.relative_to(ROOT)
        hits += [f"{rel}:{line}: {word}" for line, word in forbidden_mentions(text)]
        hits += [f"{rel}: cites {name}, which is not in the repository"
                 for name in missing_documents(text, path.parent)]
    assert not hits, "references outside the repository:\n" + "\n".join(hits)


def test_markdown_links_resolve():
    pages = markdown_pages()
    assert ROOT / "docs" / "index.md" in pages
    broken = [f"{p.relative_to(ROOT)}: {t}" for p in pages for t in broken_links(p)]
    assert not broken, "broken links:\n" + "\n".join(broken)


def test_pinned_by_references_name_existing_tests():
    refs = set()
    for page in markdown_pages():
        refs |= set(TEST_REF.findall(page.read_text(encoding="utf-8")))
    assert refs, "the docs name no tests"
    missing = []
    for file, name in sorted(refs):
        path = ROOT / file
        if not path.is_file() or not re.search(rf"^def {name}\(", path.read_text(), re.M):
            missing.append(f"{file}::{name}")
    assert not missing, "docs cite tests that do not exist: " + ", ".join(missing)


# The checks themselves must be able to fail.

@pytest.mark.parametrize("text", [
    "see " + "ERRATA" + " for the sign",
    "the schema of " + "PRODUCT" + ".md",
    "../" + "shared/notes.md",
    "as in dissertation" + ".md, Eq. 4.2",
    "/" + "work/main/README.md",
])
def test_forbidden_patterns_are_caught(text):
    assert forbidden_mentions(text)


def test_allowed_wording_passes():
    assert not forbidden_mentions("the errata in docs/dissertation-notes.md; the "
                                  "dissertation's Eq. 4.2; PRODUCTION values")


def test_missing_documents_and_links_are_caught(tmp_path):
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "a.md").write_text("# Title here\n\n## Sub `x` (1.2)\n")
    page = tmp_path / "docs" / "b.md"
    page.write_text("[ok](a.md) [ok](a.md#title-here) [ok](a.md#sub-x-12) [ok](#local)\n"
                    "[bad](c.md) [bad](a.md#nowhere) [bad](../../outside.md)\n"
                    "[web](https://example.org/x.md) `[code](z.md)`\n# Local\n")
    assert broken_links(page, root=tmp_path) == ["c.md", "a.md#nowhere", "../../outside.md"]
    text = "docs/a.md and a.md exist; docs/gone.md does not; https://x.org/y.md is a URL"
    assert missing_documents(text, tmp_path / "docs", root=tmp_path) == ["docs/gone.md"]
