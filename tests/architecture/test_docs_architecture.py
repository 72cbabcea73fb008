"""docs/architecture.md runs: its python blocks, in order, in one namespace, from the repository root."""
from __future__ import annotations

import re

from conftest import ROOT


def test_architecture_page_examples_run(in_root) -> None:
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) >= 2
    namespace: dict = {}
    for i, block in enumerate(blocks, 1):
        exec(compile(block, f"docs/architecture.md block {i}", "exec"), namespace)
    assert namespace["result"].success
