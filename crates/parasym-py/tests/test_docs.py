"""docs/python.md is a tested file: its Python blocks run in order, in one namespace."""

import pathlib
import re

DOC = pathlib.Path(__file__).resolve().parents[3] / "docs" / "python.md"


def test_the_tutorial_runs():
    text = DOC.read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 5
    namespace: dict = {}
    for i, code in enumerate(blocks):
        exec(compile(code, f"{DOC.name}, python block {i + 1}", "exec"), namespace)
    assert len(namespace["plan"].steps) >= 3
