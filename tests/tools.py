"""The scripts of ``tools/`` as modules, for the tests that hold committed tables to what they compute."""
import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def tool(name: str):
    """``tools/NAME.py`` loaded as a module (registered in ``sys.modules``: its dataclasses look their module up)."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "tools" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


def as_read(*pages: Path) -> str:
    """Pages as a reader sees them: joined, HTML comments (the value blocks' markers) removed."""
    import re
    return re.sub(r"<!--.*?-->", "", "\n".join(p.read_text() for p in pages), flags=re.S)
