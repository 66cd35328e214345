"""Where the project's committed data and documents are: found from this package, not from the working directory
(a notebook's kernel runs in ``notebooks/``, the tests and the console command anywhere)."""
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]   # numeric/base/paths.py
DATA = ROOT / "data"
DOCS = ROOT / "docs"
VGG = DATA / "vgg"
COLMAP_EXAMPLE = DATA / "colmap" / "model-house-opencv"   # tools/colmap_page.py
