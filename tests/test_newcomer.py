"""A newcomer's path: a fresh virtual environment, the README's two commands, then its quickstart as written.

The commands are read from README.md, not copied here: the first two ```bash
blocks at its top (install and reproduce; install the test extras and run the
tests) and the ```python block under "## Quickstart". They run in a copy of the
working tree (so that pip's in-tree build leaves no ``build/`` or ``*.egg-info``
behind) with the new environment's ``bin`` first on PATH, as after activating it.

Two parts are not run literally, on purpose:

- the second command's ``python -m pytest`` would run this whole suite again,
  this test included (a recursion). Its install part runs verbatim; the pytest
  part runs verbatim too, with a small named subset of test files appended as
  extra arguments (pytest runs only the files it is given);
- the first command's ``mm-dyn reproduce all --out results`` runs with
  ``--quick`` appended, the experiments' documented short setting, so that the
  suite stays fast; the test checks that it wrote each experiment's
  ``metrics.json``.

pip's cache is used (no ``--no-cache-dir``), so after the first run the
installs take seconds to a minute, not a download of every wheel. The test
prints the time of every step.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
PYTEST_SUBSET = ["tests/test_errors.py", "tests/test_kinematics.py", "-q", "-p", "no:cacheprovider"]
EXCLUDE = {".git", ".venv", "build", "dist", "results", ".pytest_cache", ".ruff_cache", "__pycache__"}


def _blocks(text: str, lang: str) -> list[tuple[int, str]]:
    return [(m.start(), m.group(1)) for m in re.finditer(rf"^```{lang}\n(.*?)^```", text, re.S | re.M)]


def readme_commands() -> tuple[list[str], str]:
    """The two shell commands at the top of the README and its quickstart snippet."""
    text = README.read_text(encoding="utf-8")
    quick = text.find("## Quickstart")
    assert quick >= 0, "README.md has no '## Quickstart' section"
    bash = [body.strip() for pos, body in _blocks(text, "bash") if pos < quick]
    assert len(bash) >= 2, "README.md must open with two ```bash blocks (the install/reproduce and test commands)"
    python = [body for pos, body in _blocks(text, "python") if pos > quick]
    assert python, "README.md's Quickstart has no ```python block"
    return bash[:2], python[0]


def _copy_tree(dest: Path) -> None:
    """The working tree without ignored files (git's view when there is one)."""
    try:
        listed = subprocess.run(
            ["git", "ls-files", "-co", "--exclude-standard", "-z"],
            cwd=ROOT,
            capture_output=True,
            check=True,
        ).stdout.split(b"\0")
        files = [f.decode() for f in listed if f]
    except (OSError, subprocess.CalledProcessError):
        files = [
            str(p.relative_to(ROOT))
            for p in ROOT.rglob("*")
            if p.is_file() and not (set(p.relative_to(ROOT).parts) & EXCLUDE) and ".egg-info" not in str(p)
        ]
    for f in files:
        src = ROOT / f
        if src.is_file():
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / f)


def _run(cmd: str, cwd: Path, env: dict, timings: dict, label: str, timeout: float = 900) -> str:
    start = time.perf_counter()
    res = subprocess.run(["bash", "-c", cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    timings[label] = time.perf_counter() - start
    out = res.stdout + res.stderr
    assert res.returncode == 0, f"`{cmd}` failed with exit status {res.returncode}:\n{out[-4000:]}"
    return out


def test_readme_commands_are_parsed():
    (install_cmd, test_cmd), snippet = readme_commands()
    assert install_cmd.startswith("pip install") and "mm-dyn reproduce" in install_cmd
    assert test_cmd.startswith("pip install") and "pytest" in test_cmd
    assert "import mm_dyn" in snippet


def test_newcomer_path(tmp_path):
    (install_cmd, test_cmd), snippet = readme_commands()
    repo = tmp_path / "mm-dyn"
    _copy_tree(repo)
    timings: dict[str, float] = {}
    start = time.perf_counter()
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    timings["python -m venv"] = time.perf_counter() - start
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    env["VIRTUAL_ENV"] = str(venv)
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    env["MPLBACKEND"] = "Agg"
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"

    # first command: install verbatim, then reproduce in its quick setting
    install_part, _, reproduce_part = (p.strip() for p in install_cmd.partition("&&"))
    _run(install_part, repo, env, timings, install_part)
    _run(reproduce_part + " --quick", repo, env, timings, reproduce_part + " --quick")
    registry = (repo / "mm_dyn" / "experiments" / "__init__.py").read_text()
    named = re.findall(r'"([\w-]+)":\s*"mm_dyn\.experiments\.(\w+)"', registry)
    match = re.search(r"--out\s+(\S+)", reproduce_part)
    out_dir = repo / (match.group(1) if match else "results")
    for name, module in named:
        if (repo / "mm_dyn" / "experiments" / f"{module}.py").is_file():
            assert (out_dir / name / "metrics.json").is_file(), f"`{reproduce_part}` wrote no {name}/metrics.json"

    # second command: install verbatim, pytest on a named subset (see the module docstring)
    test_install, _, pytest_part = (p.strip() for p in test_cmd.partition("&&"))
    _run(test_install, repo, env, timings, test_install)
    out = _run(pytest_part + " " + " ".join(PYTEST_SUBSET), repo, env, timings, pytest_part + " <subset>")
    assert re.search(r"\d+ passed", out) and "failed" not in out

    # the quickstart, copied from the README, in an empty folder (the installed package, not the tree)
    work = tmp_path / "newcomer"
    work.mkdir()
    (work / "quickstart.py").write_text(snippet, encoding="utf-8")
    out = _run(f"{venv / 'bin' / 'python'} quickstart.py", work, env, timings, "quickstart")
    assert out.strip() and "Traceback" not in out
    located = subprocess.run(
        [str(venv / "bin" / "python"), "-c", "import mm_dyn; print(mm_dyn.__file__)"],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    assert str(venv) in located, f"the quickstart did not use the installed package: {located}"
    total = sum(timings.values())
    print("\nnewcomer path timings:")
    for label, seconds in timings.items():
        print(f"  {seconds:7.1f} s  {label}")
    print(f"  {total:7.1f} s  in all")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(pytest.main([__file__, "-s", "-q"]))
