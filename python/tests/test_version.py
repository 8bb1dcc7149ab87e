"""fluidize.__version__ is `fluidize --version`'s."""
from conftest import cli


def test_version_matches_cli(fluidize):
    assert cli("--version").stdout.strip() == "fluidize " + fluidize.__version__
    major, minor, patch = (int(x) for x in fluidize.__version__.split("."))
    assert major >= 0 and minor >= 0 and patch >= 0
