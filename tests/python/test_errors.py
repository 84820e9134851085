"""C++ errors arrive as Python exceptions of auger's classes, carrying the CLI's message and its fix."""
import os

import pytest

import auger
from conftest import source_path


def test_classes_form_one_hierarchy():
    assert issubclass(auger.InputError, auger.Error) and issubclass(auger.InputError, ValueError)
    for cls in (auger.ModelError, auger.NumericalError, auger.IoError):
        assert issubclass(cls, auger.Error) and issubclass(cls, RuntimeError)
    assert auger.InputError.__module__ == "auger"


def test_missing_card_raises_io_error_with_the_cli_message(cli, tmp_path):
    missing = tmp_path / "no_such_card.toml"
    with pytest.raises(auger.IoError) as raised:
        auger.reduced.read_card(missing)
    message = str(raised.value)
    assert "no_such_card.toml" in message and "check the path" in message  # what is wrong and what to do
    # The command line says the same thing (its --help check refuses a missing file first, so read it in a fit).
    code, _, err = cli("reduced", "fit", source_path("models", "reduced", "truth", "coarse_spheres_periodic.csv"),
                       "--base", missing, "--out", tmp_path / "out.toml")
    assert code != 0 and message in err


def test_misspelt_card_key_raises_input_error_with_where_what_fix(cli, tmp_path):
    text = open(source_path("models", "reduced", "wheat_flour_default.toml"), encoding="utf-8").read()
    assert "max_fill" in text
    bad = tmp_path / "typo.toml"
    bad.write_text(text.replace("\nmax_fill =", "\nmax_fil =", 1), encoding="utf-8")
    with pytest.raises(auger.InputError) as raised:
        auger.reduced.predict(bad, rpm=100)
    e = raised.value
    assert "max_fil" in e.where + e.what
    assert "max_fill" in e.fix  # the did-you-mean
    assert str(e) == "%s: %s (fix: %s)" % (e.where, e.what, e.fix)
    code, _, err = cli("reduced", "predict", bad, "--rpm", "100")
    assert code == 2 and str(e) in err


def test_unknown_setting_and_bad_speed_list_are_input_errors():
    card = source_path("models", "reduced", "wheat_flour_default.toml")
    with pytest.raises(auger.InputError) as raised:
        auger.reduced.predict(card, rpm=100, settings={"max_fil": 0.9})
    assert raised.value.fix
    with pytest.raises(auger.InputError) as raised:
        auger.reduced.predict(card, rpm="60:40:20")
    assert raised.value.where.startswith("rpm")


def test_model_error_for_an_aliased_response_surface():
    data = {"A": [0, 1, 0, 1, 0.5], "B": [0, 0, 1, 1, 0.5], "y": [1, 2, 3, 4, 2.5]}
    data["C"] = list(data["A"])  # C is A: aliased
    with pytest.raises(auger.ModelError):
        auger.rsm.fit(data, "y", ["A", "B", "C"], model="linear")
