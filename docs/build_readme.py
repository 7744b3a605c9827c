"""Assemble README.md from docs/readme/*.md (intro first, then one section per capability).

Each section is written for docs/readme/, so its relative links are rewritten for the
repository root. Run: ``python docs/build_readme.py``.
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SECTIONS = [
    "00-intro.md",
    "foundation.md",
    "time-responses.md",
    "approximation.md",
    "realisation.md",
    "design.md",
    "notebooks.md",
]


def main() -> None:
    parts = []
    for name in SECTIONS:
        path = ROOT / "docs" / "readme" / name
        if not path.exists():
            continue
        text = path.read_text(encoding="utf-8").strip() + "\n"
        text = text.replace("](../img/", "](docs/img/").replace("](../../", "](")
        text = text.replace("](../architecture.md", "](docs/architecture.md")
        parts.append(text)
    (ROOT / "README.md").write_text("\n".join(parts), encoding="utf-8")


if __name__ == "__main__":
    main()
