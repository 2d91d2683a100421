"""Sphinx configuration of the mm-dyn documentation site.

Build it (offline, warnings as errors) from the repository root with::

    pip install ".[docs]" && sphinx-build -W --keep-going -b html docs docs/_build/html

The API reference (``docs/api/generated/``) and the notebooks (``docs/notebooks/``)
are generated at the start of every build by ``docs/apigen.py``; the notebooks are
executed by myst-nb, and their outputs cached under ``docs/_build/.jupyter_cache``
(a rebuild re-executes only the notebooks that changed).
"""

from __future__ import annotations

import inspect
import os
import shutil
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS))

import apigen  # noqa: E402

import mm_dyn  # noqa: E402

project = "mm-dyn"
author = "the mm-dyn developers"
copyright = "the mm-dyn developers, BSD-3-Clause"  # noqa: A001
release = mm_dyn.__version__
version = release

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx_copybutton",
]

source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
root_doc = "index"
exclude_patterns = ["_build", "api/generated/_*", "**.ipynb_checkpoints", "results/**/*.csv", "results/**/*.json"]
# MyST: $...$ math as in the notebooks, ::: fences, heading anchors for links such as claims.md#section-5-1
myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# --- API reference (autodoc, Google-style docstrings) ---
autosummary_generate = False  # the pages are written by apigen; autosummary only draws the tables
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
autodoc_preserve_defaults = True
autodoc_default_options = {"exclude-members": "__init__, __weakref__, __dict__, __module__"}
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_ivar = True  # "Attributes:" as a field list: no duplicate entries beside autodoc's members
napoleon_use_rtype = False
add_module_names = False

# --- notebooks (myst-nb) ---
nb_execution_mode = os.environ.get("MM_DYN_DOCS_EXECUTE", "cache")  # "off" for a quick look at the text
nb_execution_cache_path = str(DOCS / "_build" / ".jupyter_cache")
nb_execution_timeout = 900  # [s] per notebook (07_robustness starts a local Dask cluster)
nb_execution_raise_on_error = True
# in docs/notebooks/ (generated, ignored by git): notebooks 2, 4 and 5 write the animation pages their
# IFrames show there, and _copy_notebook_pages puts them beside the rendered notebooks
nb_execution_in_temp = False
nb_merge_streams = True

# --- HTML ---
html_theme = "furo"
html_title = f"mm-dyn {release}"
html_static_path = []
html_last_updated_fmt = None
html_show_sourcelink = False
html_theme_options = {"navigation_with_keys": True}
copybutton_prompt_text = r">>> |\.\.\. |\$ "
copybutton_prompt_is_regexp = True


def _escape_bars(app, what, name, obj, options, lines) -> None:
    """Read ``|x|`` in a docstring as an absolute value or a norm, not as a reST substitution,
    and an equation number opening a paragraph, ``(23) and (27) ...``, as text, not as a list.

    The docstrings write norms as ``|T - T̂|`` and ``|∇_w V_o|``; reST would take
    them for substitution references (an error under ``-W``). Inline literals are
    left alone (a backslash would show there).
    """
    own = type(obj).__doc__
    if what in ("data", "attribute") and own and "\n".join(lines).strip() == inspect.cleandoc(own).strip():
        # a constant without a docstring of its own: its #: comment, not its type's docstring (tuple, dict)
        namespace, _, short = name.rpartition(".")
        lines[:] = [apigen.constant_doc(namespace, short, obj)]
    for i, line in enumerate(lines):
        if "|" in line:
            lines[i] = apigen.escape_bars(line)
    apigen.escape_equation_starts(lines)


def _generate(app) -> None:
    """Write the API pages and the notebooks before Sphinx reads the sources."""
    apigen.write_api()
    if not apigen.NOTEBOOK_DIR.exists():
        # the pages the notebooks write (their animations) live beside them: a fresh folder has none, so
        # the cached executions, which would not write them again, are dropped
        shutil.rmtree(nb_execution_cache_path, ignore_errors=True)
    apigen.stage_notebooks()


def _drop_object_base(app, name, obj, options, bases) -> None:
    """No "Bases: object" line under every plain class."""
    bases[:] = [b for b in bases if b is not object]


def _copy_notebook_pages(app, exception) -> None:
    """The HTML pages the notebooks wrote (their IFrames' animations), beside the notebooks' pages."""
    if exception is not None or app.builder.format != "html":
        return
    out = Path(app.outdir) / "notebooks"
    out.mkdir(parents=True, exist_ok=True)
    for page in apigen.NOTEBOOK_DIR.glob("*.html"):
        shutil.copy2(page, out / page.name)


def setup(app):
    app.connect("builder-inited", _generate)
    app.connect("autodoc-process-docstring", _escape_bars)
    app.connect("autodoc-process-bases", _drop_object_base)
    app.connect("build-finished", _copy_notebook_pages)
    return {"parallel_read_safe": True}
