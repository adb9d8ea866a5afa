"""The example notebook, run in a real Jupyter kernel: the short repr, the DataFrame, the inline player."""

from __future__ import annotations

import html
from pathlib import Path

import pytest

NOTEBOOK = Path(__file__).parents[1] / "examples" / "robowalk_notebook.ipynb"


def test_the_example_notebook_runs_and_shows_the_table_and_the_player(tmp_path):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}}).execute()
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert all(not any(o.output_type == "error" for o in c.outputs) for c in code)
    repr_text = code[0].outputs[-1]["data"]["text/plain"]
    assert repr_text.startswith("ComparisonResult(") and len(repr_text) < 2000  # short, not the arrays
    table = code[1].outputs[-1]["data"]["text/html"]
    assert "<table" in table and "with.tau.knee_r" in table and "motor.torque.r" in table
    (shown,) = [o for o in code[2].outputs if o.output_type == "display_data"]
    frame = shown["data"]["text/html"]
    assert frame.startswith('<iframe class="robowalk-view" srcdoc="')
    page = html.unescape(frame.split('srcdoc="', 1)[1].split('" style=', 1)[0])
    assert "MeshCat.Viewer" in page and 'id="robowalk-overlay"' in page and "set_animation" not in page[:100]
    assert not [o for o in code[2].outputs if o.output_type == "execute_result"]  # shown once, not echoed again
