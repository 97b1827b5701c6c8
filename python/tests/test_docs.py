"""The examples in the docs run: the code block of docs/python.md (matplotlib optional)
and examples/python/fig6_adaptive_ladybug.py on a short run."""

import pathlib
import re
import subprocess
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_docs_example_runs(tmp_path, monkeypatch, capsys):
    text = (ROOT / "docs" / "python.md").read_text()
    code = re.search(r"## Example: cells and their centroids\n\n```python\n(.*?)```", text, re.S).group(1)
    assert len(code.strip().splitlines()) <= 16
    monkeypatch.chdir(tmp_path)
    scope = {}
    exec(compile(code, "docs/python.md", "exec"), scope)
    total, worst = capsys.readouterr().out.split()
    assert float(total) > 0 and float(worst) <= 1e-10  # rule="auto"'s default tolerance
    assert len(scope["part"]) == 12 and np.isclose(scope["part"].areas.sum(), 1.0)


def test_fig6_script_runs(tmp_path):
    r = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "python" / "fig6_adaptive_ladybug.py"),
         "--duration", "0.5", "--out", str(tmp_path / "fig6.png")],
        capture_output=True, text=True, check=True,
    )
    assert r.stdout.startswith("t = 0.50: H ")
