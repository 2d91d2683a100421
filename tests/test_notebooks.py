"""The example notebooks execute end to end, and every plotting cell leaves a figure in its outputs.

A notebook's source is ``notebooks/NN_name.py`` in jupytext's percent format,
paired with ``notebooks/NN_name.ipynb`` (``jupytext --sync notebooks/*.py``
after editing either). Each source runs in a fresh kernel of the interpreter
running the tests (a ``python3`` kernel spec pointing at ``sys.executable`` is
put first on ``JUPYTER_PATH``), with a temporary working directory (notebook 5
writes its animation pages there). A cell that raises fails the test with the
cell and the traceback.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import jupytext
import nbformat
import pytest
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK_DIR = ROOT / "notebooks"
SOURCES = sorted(p.name for p in NOTEBOOK_DIR.glob("[0-9][0-9]_*.py"))


@pytest.fixture(scope="module")
def kernel_env(tmp_path_factory):
    """A ``python3`` kernel spec for this interpreter, first on JUPYTER_PATH."""
    base = tmp_path_factory.mktemp("jupyter")
    spec = base / "kernels" / "python3"
    spec.mkdir(parents=True)
    argv = [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"]
    (spec / "kernel.json").write_text(json.dumps({"argv": argv, "display_name": "Python 3", "language": "python"}))
    return base


def _cells(nb) -> list[tuple[str, str]]:
    return [(c.cell_type, c.source) for c in nb.cells]


def test_every_notebook_has_a_source():
    assert len(SOURCES) >= 5, f"expected the example notebooks under notebooks/, found {SOURCES}"
    ipynb = sorted(p.stem for p in NOTEBOOK_DIR.glob("[0-9][0-9]_*.ipynb"))
    assert ipynb == [Path(s).stem for s in SOURCES], "each notebooks/NN_name.py is paired with one NN_name.ipynb"


@pytest.mark.parametrize("name", SOURCES)
def test_notebook_is_paired_with_its_source(name):
    source = jupytext.read(NOTEBOOK_DIR / name)
    paired = nbformat.read(NOTEBOOK_DIR / name.replace(".py", ".ipynb"), as_version=4)
    nbformat.validate(paired)
    assert _cells(paired) == _cells(source), f"{name} and its .ipynb differ: run `jupytext --sync notebooks/{name}`"
    assert paired.metadata.get("jupytext", {}).get("formats") == "ipynb,py:percent"


@pytest.mark.slow
@pytest.mark.parametrize("name", SOURCES)
def test_notebook_executes_with_figures(name, kernel_env, tmp_path, monkeypatch):
    nb = jupytext.read(NOTEBOOK_DIR / name)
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
