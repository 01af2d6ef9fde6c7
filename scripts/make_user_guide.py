"""Build the user guide the program shows (Help > User guide): resources/guide/user_guide.md.

It is docs/user_guide.md (how to use the app) followed by the README's sections an operator needs
offline (hardware, file formats, command line, troubleshooting), without the README's images.
tests/gui/test_help.py checks that the bundled guide is up to date: rerun this after editing either.

    .venv/bin/python scripts/make_user_guide.py
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
APP_GUIDE = ROOT / "docs" / "user_guide.md"
README = ROOT / "README.md"
GUIDE = ROOT / "resources" / "guide" / "user_guide.md"
#: the README's sections (level-2 headings) copied into the guide, in this order
README_SECTIONS = ("Connecting real hardware", "File formats", "Command line", "Troubleshooting")


def readme_sections(text: str) -> dict[str, str]:
    """The README's level-2 sections by title (the heading line included)."""
    parts = re.split(r"(?m)^(?=## )", text)
    return {p.splitlines()[0][3:].strip(): p.rstrip() + "\n" for p in parts if p.startswith("## ")}


def build_guide() -> str:
    """The bundled guide's text."""
    sections = readme_sections(README.read_text(encoding="utf-8"))
    copied = "\n".join(sections[title] for title in README_SECTIONS)
    copied = re.sub(r"(?m)^!\[.*\]\(.*\)\n", "", copied)  # images are not bundled
    return APP_GUIDE.read_text(encoding="utf-8").rstrip() + "\n\n" + copied


if __name__ == "__main__":
    GUIDE.parent.mkdir(parents=True, exist_ok=True)
    GUIDE.write_text(build_guide(), encoding="utf-8")
    print(f"wrote {GUIDE.relative_to(ROOT)}")
