"""The README's five lines run as written, and examples/five_lines.py is the same code."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def readme_five_lines() -> list[str]:
    """The lines of the Python block under the README's "In five lines" heading."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("## In five lines", 1)[1]
    block = re.search(r"```python\n(.*?)```", section, re.DOTALL)
    assert block is not None, "no ```python block under '## In five lines' in README.md"
    return block.group(1).strip("\n").splitlines()


def test_readme_has_five_lines():
    lines = readme_five_lines()
    assert len(lines) == 5, lines
    assert lines[0] == "import raildyn as rd"


def test_the_example_script_holds_the_readme_lines_unchanged():
    script = (ROOT / "examples" / "five_lines.py").read_text(encoding="utf-8").splitlines()
    lines = readme_five_lines()
    start = script.index(lines[0])
    assert script[start : start + len(lines)] == lines


def test_readme_five_lines_run_as_written(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    exec(compile("\n".join(readme_five_lines()), "README.md", "exec"), namespace)
    results = namespace["results"]
    assert not results.partial
    assert results.distance[-1] > 20.0  # past the kink
    assert (tmp_path / "lateral.png").stat().st_size > 1000
