"""A newcomer's path: a fresh virtual environment, the README's two commands verbatim, then its quickstart.

The commands are read from README.md, not copied here: the first two ```bash
blocks at its top (install and reproduce; install the test extras and run the
tests) and the ```python block under "## Quickstart". They run in a copy of the
working tree (so that pip's in-tree build leaves no ``build/`` or ``*.egg-info``
behind) with the new environment's ``bin`` first on PATH, as after activating it,
and with Chromium hidden from PATH (every other program of PATH is still there,
through links): a newcomer's machine has no browser, and the README's commands must
pass on it. ``CI`` is unset for them (a newcomer's machine is not CI).

The test is marked ``newcomer`` and left out of the suite's default selection
(``-m 'not newcomer'`` in pyproject.toml): it runs the whole suite again inside
itself, so the README's second command, run verbatim here, does not recurse.
``.ci/run`` runs it after the suite, and so does ``python -m pytest -m newcomer``.

pip's cache is used (no ``--no-cache-dir``), so after the first run the installs
take seconds to a minute, not a download of every wheel. The test prints the time
of every step and the longest stretch of the main job without output.
"""

from __future__ import annotations

import json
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
#: The longest the main job may stay silent [s] (it prints a status line every few seconds).
MAX_SILENCE_S = 20.0
#: Programs hidden from the newcomer's PATH.
HIDDEN = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable", "chrome")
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


def _run(cmd: str, cwd: Path, env: dict, timings: dict, label: str, timeout: float = 1800) -> tuple[str, list]:
    """Run a shell command; its output, and (seconds since the start, line) for every line of it."""
    start = time.perf_counter()
    proc = subprocess.Popen(
        ["bash", "-c", cmd], cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    stamped = [(time.perf_counter() - start, line) for line in proc.stdout]
    proc.wait(timeout=timeout)
    timings[label] = time.perf_counter() - start
    stamped.append((timings[label], ""))  # the end counts: silence before it is silence too
    out = "".join(line for _, line in stamped)
    assert proc.returncode == 0, f"`{cmd}` failed with exit status {proc.returncode}:\n{out[-6000:]}"
    return out, stamped


def _longest_silence(stamped: list, first: str) -> float:
    """The longest gap [s] between two lines, from the first line that contains ``first`` to the end."""
    times = [t for t, _ in stamped]
    start = next(k for k, (_, line) in enumerate(stamped) if first in line)
    return max(b - a for a, b in zip(times[start:], times[start + 1 :], strict=False))


def _path_without_browsers(tmp_path: Path, path: str) -> str:
    """A PATH whose directories hold links to every program of ``path`` but the browsers."""
    shadow = tmp_path / "path-without-chromium"
    shadow.mkdir()
    for directory in path.split(os.pathsep):
        d = Path(directory)
        if not d.is_dir():
            continue
        for exe in d.iterdir():
            target = shadow / exe.name
            if exe.name in HIDDEN or target.exists() or not os.access(exe, os.X_OK):
                continue
            target.symlink_to(exe.resolve())
    return str(shadow)


def test_readme_commands_are_parsed():
    (install_cmd, test_cmd), snippet = readme_commands()
    assert install_cmd.startswith("pip install") and "mm-dyn reproduce" in install_cmd
    assert test_cmd.startswith("pip install") and "pytest" in test_cmd
    assert "import mm_dyn" in snippet


@pytest.mark.newcomer
def test_newcomer_path(tmp_path):
    (install_cmd, test_cmd), snippet = readme_commands()
    repo = tmp_path / "mm-dyn"
    _copy_tree(repo)
    timings: dict[str, float] = {}
    start = time.perf_counter()
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    timings["python -m venv"] = time.perf_counter() - start
    drop = ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV", "CI", "PYTEST_XDIST_WORKER", "PYTEST_CURRENT_TEST")
    env = {k: v for k, v in os.environ.items() if k not in drop and not k.startswith("PYTEST_")}
    env["VIRTUAL_ENV"] = str(venv)
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{_path_without_browsers(tmp_path, env.get('PATH', ''))}"
    env["MPLBACKEND"] = "Agg"
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    assert shutil.which("chromium", path=env["PATH"]) is None

    # the first command, verbatim
    out, stamped = _run(install_cmd, repo, env, timings, install_cmd)
    registry = (repo / "mm_dyn" / "experiments" / "__init__.py").read_text()
    named = re.findall(r'"([\w-]+)":\s*"mm_dyn\.experiments\.(\w+)"', registry)
    match = re.search(r"--out\s+(\S+)", install_cmd)
    out_dir = repo / (match.group(1) if match else "results")
    from mm_dyn.experiments import NOT_IN_ALL

    for name, module in named:
        if name not in NOT_IN_ALL and (repo / "mm_dyn" / "experiments" / f"{module}.py").is_file():
            assert (out_dir / name / "metrics.json").is_file(), f"`{install_cmd}` wrote no {name}/metrics.json"
    assert (out_dir / "check" / "model_checks.json").is_file()
    assert "all done in" in out
    # the planning experiment ran its L-BFGS search in a second process here (the suite runs it in one):
    # its plan, re-evaluated from the parameters that process sent back, keeps Section 5.1's claim
    planning = json.loads((out_dir / "planning" / "metrics.json").read_text())
    generic, reference = planning["optimized_generic_start"], planning["transcription"]["V_o"]
    assert generic["success"] and abs(generic["V_o"] - reference) / reference < 1e-3, generic["message"]
    assert generic["max_path_error_m"] < 1e-6 and generic["max_no_slip_violation_m_per_s"] < 1e-8
    # the main job's silence, from its first line on (pip's own install phase before it is not ours)
    reproduce_silence = _longest_silence(stamped, "parallel processes")

    # the second command, verbatim (the suite's default selection leaves this test out)
    out, _ = _run(test_cmd, repo, env, timings, test_cmd)
    summary = out.strip().splitlines()[-1]
    assert re.search(r"\d+ passed", summary) and "failed" not in summary and "error" not in summary, summary
    assert "headless Chromium not found on the PATH" in out, "the browser test should say in one line why it skipped"

    # the quickstart, copied from the README, in an empty folder (the installed package, not the tree)
    work = tmp_path / "newcomer"
    work.mkdir()
    (work / "quickstart.py").write_text(snippet, encoding="utf-8")
    out, _ = _run(f"{venv / 'bin' / 'python'} quickstart.py", work, env, timings, "quickstart")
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
    print(f"longest stretch of the main job without output: {reproduce_silence:.1f} s")
    print("suite summary: " + summary)
    assert reproduce_silence <= MAX_SILENCE_S, f"the main job printed nothing for {reproduce_silence:.0f} s"


if __name__ == "__main__":  # pragma: no cover
    sys.exit(pytest.main([__file__, "-s", "-q"]))
