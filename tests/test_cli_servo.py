"""``cukekin servo``: the open-loop error and the closed loop, in both unit systems."""

from __future__ import annotations

import json

import pytest

from cukekin.app.cli import main


def test_servo_report_in_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["servo", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["ok"] and report["status"] == "converged"
    assert 10e-3 <= report["open_loop_error"] <= 20e-3
    assert report["final_error"] < 1e-3
    assert report["cycles_to_1mm"] <= 200


def test_servo_text_in_operator_units(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["servo", "--mode", "ibvs", "--hand-eye-error", "5", "3"]) == 0
    out = capsys.readouterr().out
    assert "open loop" in out and "IBVS" in out and "mm off" in out
    assert "hand-eye model off by 5 mm and 3 deg" in out


def test_servo_over_can(capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("can")
    # In real time on the virtual bus: a loaded machine can leave the last 0.5-1 mm unsettled
    # (the dead bands' backlash), and then the exit status says so (1). tests/test_vision_can.py
    # holds the convergence over CAN to its bound; here the command must run and report.
    assert main(["servo", "--can", "--si"]) in (0, 1)
    out = capsys.readouterr().out
    assert "over CAN" in out and "open loop" in out


def test_servo_bad_options(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["servo", "--mode", "magic"]) == 2
    assert "magic" in capsys.readouterr().err
    assert main(["servo", "--hand-eye-error", "500", "1"]) == 2
    assert "hand_eye_error" in capsys.readouterr().err
