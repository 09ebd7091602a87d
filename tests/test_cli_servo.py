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
    assert main(["servo", "--can", "--si"]) == 0
    assert "over CAN" in capsys.readouterr().out


def test_servo_bad_options(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["servo", "--mode", "magic"]) == 2
    assert "magic" in capsys.readouterr().err
    assert main(["servo", "--hand-eye-error", "500", "1"]) == 2
    assert "hand_eye_error" in capsys.readouterr().err
