"""Every example runs headless and returns something sensible."""

from __future__ import annotations

import importlib.util
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_human_inverse_dynamics_example(capsys):
    peaks = _load("human_inverse_dynamics").main()
    assert set(peaks) == {"smooth", "min_norm", "qp"}
    # SSP frames are unique, so every method shares the lumbar torque (no contact term reaches it)
    assert len({round(p["lumbar"], 9) for p in peaks.values()}) == 1
    assert "Newton residual" in capsys.readouterr().out
