"""fluidize.cli() accepts the verbs of the `fluidize` binary (one registration, app::register_verbs),
and fluidize.columns() is the dictionary `fluidize columns --json` prints."""
import json
import re

from conftest import cli


def help_verbs(*args):
    """The subcommand names listed by `fluidize [args] --help` (CLI11's Subcommands section)."""
    text = cli(*args, "--help").stdout
    m = re.search(r"^subcommands:$", text, re.IGNORECASE | re.MULTILINE)
    if not m:
        return []
    section = text[m.end():]
    names = []
    for line in section.splitlines():
        m = re.match(r"^  (\S+)", line)
        if m:
            names.append(m.group(1))
        elif line.strip() and not line.startswith(" "):
            break
    return names


def test_python_cli_lists_the_binary_verbs(fluidize):
    top = help_verbs()
    assert len(top) >= 8, f"fluidize --help lists {top}"
    want = list(top)
    for verb in top:  # the verb groups (analytic, bench) and their verbs
        want += [verb + " " + v for v in help_verbs(verb)]
    got = fluidize.cli_verbs()
    assert sorted(got) == sorted(want), f"python cli_verbs() {got} != binary's {want}"
    assert "import" in got and "columns" in got, got


def test_python_cli_runs_import_verb_help(fluidize):
    assert fluidize.cli(["import", "--help"]) == 0


def test_columns_match_the_binary(fluidize):
    assert fluidize.columns() == json.loads(cli("columns", "--json").stdout)
