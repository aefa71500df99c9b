"""python -m lumen_cpp --help lists every command with its help on one line; each command's own
--help works; an unknown command exits with 2 and the list of commands."""
from __future__ import annotations

import re
import subprocess
import sys

import pytest

from package_env import subprocess_env

COMMANDS = ["render", "bench", "plot-brdf", "chart", "atlas", "docs-images"]


def run(*args: str) -> subprocess.CompletedProcess[str]:
    env = {**subprocess_env(), "COLUMNS": "80"}  # argparse wraps at the terminal's width
    return subprocess.run([sys.executable, "-m", "lumen_cpp", *args], capture_output=True, text=True, timeout=60,
                          env=env)


def test_an_unknown_command_exits_with_2_and_lists_the_commands():
    r = run("frobnicate")
    assert r.returncode == 2, r.stderr
    listed = re.search(r"invalid choice: 'frobnicate' \(choose from (.*)\)", r.stderr)
    assert listed, r.stderr
    assert re.findall(r"'?([\w-]+)'?", listed.group(1)) == COMMANDS


def test_no_command_exits_with_2():
    r = run()
    assert r.returncode == 2 and "COMMAND" in r.stderr, r.stderr


def test_help_lists_every_command_on_one_line():
    r = run("--help")
    assert r.returncode == 0, r.stderr
    for command in COMMANDS:
        line = re.search(rf"^ +{re.escape(command)} {{2,}}(\S.*)$", r.stdout, re.MULTILINE)
        assert line, f"{command}: no line 'name  help' in\n{r.stdout}"
    assert "COMMAND --help" in r.stdout


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_has_its_own_help(command):
    r = run(command, "--help")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(f"usage: python -m lumen_cpp {command} "), r.stdout
    assert "-h, --help" in r.stdout
