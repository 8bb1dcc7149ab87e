"""Bad input raises fluidize.InputError with the CLI's message and its key and value."""
import pytest

from conftest import SMOKE_DEPOSIT, SMOKE_INJECT, cli, sets


def cli_message(*args):
    r = cli(*args, check=False)
    assert r.returncode == 2, r.stderr
    return r.stderr.strip().removeprefix("fluidize: ")


def test_override_out_of_range_same_text_as_cli(fluidize, tmp_path):
    msg = cli_message("deposit", SMOKE_DEPOSIT, "--out", str(tmp_path / "c"), "--set", "contact.young=-1")
    with pytest.raises(fluidize.InputError) as e:
        fluidize.deposit(SMOKE_DEPOSIT, tmp_path / "p", set=["contact.young=-1"])
    assert str(e.value) == msg, "same message as the CLI"
    assert e.value.key == "contact.young" and e.value.value == "-1" and e.value.where == "--set"
    assert not (tmp_path / "p").exists(), "nothing written before validation"


def test_unknown_key_in_dict(fluidize, tmp_path):
    with pytest.raises(fluidize.InputError) as e:
        fluidize.deposit({"contact": {"yuong": 1e7}}, tmp_path / "p")
    assert e.value.key == "contact.yuong" and "<dict>" in str(e.value)
    assert "young" in str(e.value), "nearest accepted key suggested"


def test_bad_value_in_file_names_file(fluidize, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('extends = "%s"\n[schedule]\nduration = -2\n' % SMOKE_INJECT)
    msg = cli_message("inject", str(bad), "--out", str(tmp_path / "c"))
    with pytest.raises(fluidize.InputError) as e:
        fluidize.Injection(bad)
    assert str(e.value) == msg
    assert e.value.key == "schedule.duration" and e.value.value == "-2" and e.value.where == str(bad)


def test_set_as_dict(fluidize, tmp_path):
    with pytest.raises(fluidize.InputError) as e:
        fluidize.inject(SMOKE_INJECT, tmp_path / "x", set={"injection.a_star": 1.5})
    assert e.value.key == "injection.a_star" and e.value.value == "1.5"


def test_cli_in_process_bad_option(fluidize):
    with pytest.raises(fluidize.InputError) as e:
        fluidize.cli(["analytic", "thresholds", "--aperture", "2"])
    assert "--aperture" in str(e.value)
