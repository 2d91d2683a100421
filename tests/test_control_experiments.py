"""The Section 5.2 and 5.3 reproductions (quick runs): the paper's claims as numbers, files, tables."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mm_dyn import experiments


@pytest.fixture(scope="module")
def sliding_mode_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("sliding_mode")
    return out, experiments.get("sliding-mode").run(out, quick=True)


@pytest.fixture(scope="module")
def two_step_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("two_step")
    return out, experiments.get("two-step").run(out, quick=True)


def _check_files(out, metrics):
    on_disk = json.loads((out / "metrics.json").read_text())
    assert on_disk["claims"] == json.loads(json.dumps(metrics["claims"]))
    assert "settings" in on_disk and on_disk["quick"] is True
    for name in metrics["figures"]:
        path = out / name
        assert path.is_file() and path.stat().st_size > 10_000
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_sliding_mode_beats_computed_torque_under_table_2_mismatch(sliding_mode_run):
    out, metrics = sliding_mode_run
    _check_files(out, metrics)
    assert set(metrics["paths"]) == {"line", "circle"}
    assert len(metrics["claims"]) == 4
    for c in metrics["claims"]:
        assert c["threshold"] == 5.0
        assert c["pass"], c
        assert c["ratio"] == pytest.approx(c["numerator"] / c["denominator"])
    for path in metrics["paths"].values():
        sm, ct = path["sliding_mode"], path["computed_torque"]
        # the ratio of the claim is that of the tabulated RMS errors
        assert ct["ee_rms_m"] / sm["ee_rms_m"] >= 5.0
        assert sm["ee_max_m"] >= sm["ee_rms_m"] > 0
        assert sm["tau_peak_Nm"] >= sm["tau_rms_Nm"] / np.sqrt(6) > 0
        # s stays in the boundary layer
        assert sm["boundary_layer"]["fraction_of_samples_inside"] > 0.9
        assert max(sm["boundary_layer"]["max_abs_s_over_phi"].values()) <= 1.0


def test_full_state_two_step_beats_the_decoupled_model_on_all_three_tasks(two_step_run):
    out, metrics = two_step_run
    _check_files(out, metrics)
    assert set(metrics["tasks"]) == {"line", "circle", "platform_line"}
    assert len(metrics["claims"]) == 3
    for c in metrics["claims"]:
        assert c["threshold"] == 10.0
        assert c["pass"], c
    for task in metrics["tasks"].values():
        full, dec, noc = task["full"], task["decoupled"], task["no_coupling"]
        assert dec["ee_rms_m"] / full["ee_rms_m"] >= 10.0
        # the partial models' errors are physical (millimetres), the full one's is round-off
        assert dec["ee_rms_m"] > 1e-4 and noc["ee_rms_m"] > 1e-4
        assert full["ee_rms_m"] < 1e-9
        for m in (full, dec, noc):
            assert set(m) >= {"ee_rms_m", "ee_max_m", "output_rms_m", "tau_peak_Nm", "tau_rms_Nm"}
