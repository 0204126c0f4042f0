"""The README's Python example, run as a new user would: saved as a script and run."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_readme_python_example_runs_as_a_script(tmp_path):
    # the first ```python block of the README, as a file (a sweep in a script needs the
    # __main__ guard: a docs audit found the example failing without it)
    text = (ROOT / "README.md").read_text()
    block = re.search(r"```python\n(.*?)```", text, re.S)
    assert block, "the README has no Python example"
    script = tmp_path / "example.py"
    script.write_text(block.group(1))
    r = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    # the sweep's amplitude at 15 N, the 15 N cycle of Sect. 3 (0.3297 rad, docs/dynamics.md)
    found = re.search(r"array\(([0-9.]+)\)", r.stdout)  # the DataArray printed
    assert found and abs(float(found.group(1)) - 0.3297) < 1e-3, r.stdout
