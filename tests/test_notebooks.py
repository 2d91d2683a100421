"""The example notebooks execute end to end, and every plotting cell leaves a figure in its outputs.

Each notebook runs in a fresh kernel of the interpreter running the tests (a
``python3`` kernel spec pointing at ``sys.executable`` is put first on
``JUPYTER_PATH``), with a temporary working directory (notebook 5 writes its
animation pages there). A cell that raises fails the test with the cell and the
traceback.
"""

from __future__ import annotations

import importlib.util
import json
import sys
import time
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK_DIR = ROOT / "notebooks"
NOTEBOOKS = (
    "01_modelling.ipynb",
    "02_planning.ipynb",
    "03_sliding_mode.ipynb",
    "04_two_step.ipynb",
    "05_your_robot.ipynb",
)


@pytest.fixture(scope="module")
def kernel_env(tmp_path_factory):
    """A ``python3`` kernel spec for this interpreter, first on JUPYTER_PATH."""
    base = tmp_path_factory.mktemp("jupyter")
    spec = base / "kernels" / "python3"
    spec.mkdir(parents=True)
    argv = [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"]
    (spec / "kernel.json").write_text(json.dumps({"argv": argv, "display_name": "Python 3", "language": "python"}))
    return base


def _generator():
    spec = importlib.util.spec_from_file_location("make_notebooks", NOTEBOOK_DIR / "make_notebooks.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_notebooks_match_their_generator():
    gen = _generator()
    assert sorted(gen.NOTEBOOKS) == sorted(NOTEBOOKS)
    for name in NOTEBOOKS:
        on_disk = nbformat.read(NOTEBOOK_DIR / name, as_version=4)
        nbformat.validate(on_disk)
        fresh = gen.notebook(gen.NOTEBOOKS[name])
        assert [(c.cell_type, c.source) for c in on_disk.cells] == [(c.cell_type, c.source) for c in fresh.cells], (
            f"{name} differs from notebooks/make_notebooks.py: run `python notebooks/make_notebooks.py`"
        )


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_notebook_executes_with_figures(name, kernel_env, tmp_path, monkeypatch):
    path = NOTEBOOK_DIR / name
    assert path.is_file(), f"notebook {name} is missing"
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    monkeypatch.setenv("JUPYTER_PATH", str(kernel_env))
    monkeypatch.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    client = NotebookClient(
        nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}, allow_errors=False
    )
    start = time.perf_counter()
    try:
        client.execute()
    except CellExecutionError as exc:
        pytest.fail(f"{name} raised:\n{exc}")
    elapsed = time.perf_counter() - start
    code = [c for c in nb.cells if c.cell_type == "code"]
    errors = [o for c in code for o in c.outputs if o.output_type == "error"]
    assert not errors
    plotting = [c for c in code if "plt.show()" in c.source]
    with_png = [c for c in code if any("image/png" in o.get("data", {}) for o in c.outputs)]
    print(f"{name}: {elapsed:.1f} s, {len(with_png)} figures")
    assert plotting, f"{name} draws no figure"
    assert with_png == plotting, f"{name}: cells that call plt.show() and cells with a PNG figure differ"
