"""MkDocs hook: serve the figures kept in validation/results/ and research/results/ as
img/<name>.png, so the pages show the stored figures without a copy in docs/."""
from __future__ import annotations

from pathlib import Path

from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parents[1]
FOLDERS = [ROOT / "validation" / "results", ROOT / "research" / "results"]


def on_files(files, config):
    for folder in FOLDERS:
        for png in sorted(folder.glob("*.png")):
            files.append(File.generated(config, f"img/{png.name}", abs_src_path=str(png)))
    return files
