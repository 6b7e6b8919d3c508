"""The calibration tool reads truths: it must refuse the frozen campaign (nothing is tuned on it)."""

from pathlib import Path

from postflight.stages import calibrate

ROOT = Path(__file__).resolve().parents[2]


def test_calibrate_refuses_the_frozen_campaign(monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    assert calibrate._main(["results/validation/cases/d001", "--campaign", "config/validation.yaml"]) == 2
    err = capsys.readouterr().err
    assert "never tuned on" in err and "config/tuning.yaml" in err


def test_calibrate_names_a_missing_case_directory(monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    assert calibrate._main(["results/tuning/cases/no-such-case", "--campaign", "config/tuning.yaml"]) == 2
    assert "no-such-case" in capsys.readouterr().err
