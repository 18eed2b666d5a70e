"""A sphinx-gallery image scraper for the figure files an example writes.

raildyn draws its figures on bare matplotlib Figures (no pyplot state) and saves
them to files (``results.plot(..., out="lateral.png")``, ``results.animate(...)``),
so sphinx-gallery's matplotlib scraper does not see them. This scraper moves the
PNG and GIF files that an example block wrote into the examples folder to the
gallery's image folder and shows them on the example's page (the examples folder
stays clean).
"""

from __future__ import annotations

import shutil
from pathlib import Path

SUFFIXES = (".png", ".gif")


def written_images(block, block_vars, gallery_conf):
    """Move the images the block wrote beside the example into the gallery; their rST."""
    from sphinx_gallery.scrapers import figure_rst

    folder = Path(block_vars["src_file"]).parent
    found = sorted(
        (p for p in folder.iterdir() if p.suffix.lower() in SUFFIXES),
        key=lambda p: p.stat().st_mtime,
    )
    targets = []
    for image, target in zip(found, block_vars["image_path_iterator"], strict=False):
        destination = Path(target).with_suffix(image.suffix.lower())
        shutil.move(image, destination)
        targets.append(str(destination))
    return figure_rst(targets, gallery_conf["src_dir"])


def _get_sg_image_scraper():
    """The hook by which sphinx-gallery finds a scraper named by its module."""
    return written_images
