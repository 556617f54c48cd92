"""The numeric core must import without the dashboard stack."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_import_dampviz_does_not_import_dash_or_plotly():
    code = ("import sys, dampviz; bad = [m for m in sys.modules if m.split('.')[0] in "
            "('dash', 'plotly')]; print(bad); sys.exit(1 if bad else 0)")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_core_modules_have_no_dash_imports():
    for path in (ROOT / "dampviz").glob("*.py"):
        text = path.read_text()
        for mod in ("dash", "plotly"):
            assert f"import {mod}" not in text and f"from {mod}" not in text, path.name


def test_public_api_is_exported():
    import dampviz as dv
    for name in dv.__all__:
        assert hasattr(dv, name), name
    for name in ("Vehicle", "quarter_car_frf", "half_car_frf", "road_psd", "evaluation_criterion",
                 "quarter_car_criterion", "optimise_linear_damping", "roll_damper_velocity",
                 "damping_ratio"):
        assert name in dv.__all__
