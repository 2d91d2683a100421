"""The wheel installs ``mm_dyn`` alone at the top level: ``import controllers`` fails, ``mm_dyn.controllers`` works.

Slow (``python -m pytest -m slow tests/test_wheel.py``, about 40 s): the wheel is built with ``pip wheel
--no-deps`` from a copy of the working tree (git's view of it, so that no build folder is left in the
checkout) and installed into a fresh virtual environment.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_wheel_installs_mm_dyn_alone(tmp_path):
    tree = tmp_path / "tree"
    files = subprocess.run(
        ["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT, capture_output=True, check=True
    ).stdout.split(b"\0")
    for f in (f.decode() for f in files if f):
        if (ROOT / f).is_file():
            (tree / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / f, tree / f)
    wheels = tmp_path / "wheels"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels), str(tree)],
        check=True,
        capture_output=True,
        timeout=600,
    )
    (wheel,) = wheels.glob("mm_dyn-*.whl")
    with zipfile.ZipFile(wheel) as zf:
        names = zf.namelist()
    top = {n.split("/")[0] for n in names}
    dist_info = {t for t in top if t.endswith(".dist-info")}
    assert top - dist_info == {"mm_dyn"}, f"the wheel installs {sorted(top)}"
    assert "mm_dyn/controllers/__init__.py" in names and "mm_dyn/urdf/planar_2dof.urdf" in names
    left_out = [
        d.name
        for d in sorted((ROOT / "mm_dyn").iterdir())
        if (d / "__init__.py").is_file() and f"mm_dyn/{d.name}/__init__.py" not in names
    ]
    assert not left_out, (
        f"subpackages missing from the wheel (add them to pyproject's [tool.setuptools] packages): {left_out}"
    )

    # a fresh venv holding only the wheel; the dependencies are borrowed from this interpreter's
    # site-packages through a .pth line, which does not run that folder's own .pth files (so this
    # checkout's editable install is not on the path)
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    python = venv / "bin" / "python"
    subprocess.run(
        [str(python), "-m", "pip", "install", "-q", "--no-deps", "--no-index", str(wheel)],
        check=True,
        capture_output=True,
        timeout=300,
    )
    site_packages = subprocess.run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    here = [p for p in sys.path if p.endswith("site-packages")]
    Path(site_packages, "zz_borrowed_dependencies.pth").write_text("\n".join(here) + "\n", encoding="utf-8")
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    bare = subprocess.run([str(python), "-c", "import controllers"], cwd=work, env=env, capture_output=True, text=True)
    assert bare.returncode != 0 and "No module named 'controllers'" in bare.stderr, bare.stderr
    ok = subprocess.run(
        [str(python), "-c", "import mm_dyn, mm_dyn.controllers as c; print(mm_dyn.__file__, c.SlidingModeController)"],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
    )
    assert ok.returncode == 0, ok.stderr
    assert str(venv) in ok.stdout, f"mm_dyn came from elsewhere: {ok.stdout}"
