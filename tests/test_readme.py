"""The README's scripting-API example runs as written (so the documented names stay real)."""
import os
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_readme_api_example_runs(tmp_path):
    text = (ROOT / "README.md").read_text()
    block = text[text.index("## Scripting API"):]
    code = re.search(r"```python\n(.*?)```", block, re.S).group(1)
    code = code.replace('"setup.csv"', repr(str(tmp_path / "setup.csv")))
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        ns = {}
        exec(compile(code, "README.md", "exec"), ns)
    finally:
        os.chdir(cwd)
    assert abs(ns["zeta"] - 0.44) < 0.005
    assert abs(ns["d"].c_ls_bump - 9674.0) < 1.0
    assert ns["r"].method == "thesis"
    assert 10.0 < ns["h"]["FL"].ls_bump_pct < 30.0
