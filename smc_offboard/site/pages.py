"""The documentation's pages (README.md and docs/**/*.md of the source tree) and the generated
blocks in them, each between `<!-- KIND:NAME begin -->` and `<!-- KIND:NAME end -->`."""

from __future__ import annotations

from pathlib import Path


def source_root() -> Path:
    """The source tree: README.md, mkdocs.yml and docs/ (a wheel ships none of them)."""
    return Path(__file__).resolve().parents[2]


def page_paths(root: Path) -> list[Path]:
    """README.md and every page of the site, in a stable order."""
    return [root / "README.md", *sorted((root / "docs").rglob("*.md"))]


def markers(kind: str, name: str) -> tuple[str, str]:
    """The markers around a generated block."""
    return f"<!-- {kind}:{name} begin -->", f"<!-- {kind}:{name} end -->"


def block(text: str, kind: str, name: str) -> str | None:
    """The block between its markers in `text`, without the newlines around it; None when
    `text` has no such markers."""
    begin, end = markers(kind, name)
    if begin not in text or end not in text:
        return None
    return text[text.index(begin) + len(begin) : text.index(end)].strip("\n")


def replace_block(text: str, kind: str, name: str, body: str) -> str:
    """`text` with the block between its markers replaced by `body`."""
    begin, end = markers(kind, name)
    start, stop = text.index(begin), text.index(end)
    return text[:start] + f"{begin}\n{body}\n" + text[stop:]


def page_of(texts: dict[Path, str], kind: str, name: str) -> Path:
    """The one page whose text holds the block's markers (ValueError for none or several)."""
    holders = [path for path, text in texts.items() if block(text, kind, name) is not None]
    if len(holders) != 1:
        begin, end = markers(kind, name)
        where = ", ".join(map(str, holders)) or "no page"
        raise ValueError(f"{begin} … {end}: expected in one page, found in {where}")
    return holders[0]


def read_pages(root: Path) -> dict[Path, str]:
    """Every page's text."""
    return {path: path.read_text(encoding="utf-8") for path in page_paths(root)}


def write_blocks(root: Path, blocks: dict[tuple[str, str], str]) -> list[Path]:
    """Rewrite each (kind, name) block in the page that holds it; the pages changed."""
    texts = read_pages(root)
    new = dict(texts)
    for (kind, name), body in blocks.items():
        path = page_of(new, kind, name)
        new[path] = replace_block(new[path], kind, name, body)
    changed = [path for path in texts if new[path] != texts[path]]
    for path in changed:
        path.write_text(new[path], encoding="utf-8")
    return changed


def stale_blocks(root: Path, blocks: dict[tuple[str, str], str]) -> list[str]:
    """Why the pages' blocks are not `blocks`: one line per stale or missing block."""
    texts = read_pages(root)
    out = []
    for (kind, name), body in blocks.items():
        try:
            path = page_of(texts, kind, name)
        except ValueError as e:
            out.append(str(e))
            continue
        if block(texts[path], kind, name) != body:
            out.append(f"{path.relative_to(root)}: the {kind}:{name} block is stale")
    return out
