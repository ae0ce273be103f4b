"""`i3sa completion bash|zsh`: scripts generated from the parser; bash parses the script and, sourced in a real
bash, completes subcommands, options and choices as `--help` lists them."""

from __future__ import annotations

import argparse
import shutil
import subprocess

import pytest

from conductor.cli import main
from conductor.completion import CommandNode, command_tree


def script(shell: str, capsys) -> str:
    assert main(["completion", shell]) == 0
    return capsys.readouterr().out


def bash_completes(source: str, *words: str) -> list[str]:
    """What the sourced script's completer offers for the command line WORDS (the last one being completed)."""
    line = " ".join(f"'{w}'" for w in words)
    program = (f"{source}\nCOMP_WORDS=({line}); COMP_CWORD=$((${{#COMP_WORDS[@]}} - 1)); COMPREPLY=(); _i3sa\n"
               'printf "%s\\n" "${COMPREPLY[@]}"\n')
    result = subprocess.run(["bash", "--norc", "--noprofile"], input=program, capture_output=True, text=True,
                            check=True)
    return result.stdout.split()


def test_the_tree_is_read_from_the_parser():
    parser = argparse.ArgumentParser(prog="x")
    parser.add_argument("-q", action="store_true")
    sub = parser.add_subparsers(dest="command")
    make = sub.add_parser("make")
    make.add_argument("--kind", choices=("a", "b"))
    actions = make.add_subparsers(dest="action")
    actions.add_parser("all").add_argument("shell", choices=("bash", "zsh"))
    tree = command_tree(parser)
    assert tree == {
        "": CommandNode(("make",), ("-h", "--help", "-q"), {}),
        "make": CommandNode(("all",), ("-h", "--help", "--kind"), {"--kind": ("a", "b")}),
        "make all": CommandNode((), ("-h", "--help"), {}, ("bash", "zsh")),
    }


def test_bash_parses_the_script_and_completes_as_help_says(capsys):
    source = script("bash", capsys)
    subprocess.run(["bash", "-n"], input=source, text=True, check=True)
    assert "completion" in bash_completes(source, "i3sa", "")
    assert bash_completes(source, "i3sa", "ro") == ["robots"]
    assert bash_completes(source, "i3sa", "robots", "") == ["check"]
    assert bash_completes(source, "i3sa", "-q", "analyze", "--se") == ["--session"]
    assert bash_completes(source, "i3sa", "sessions", "--state", "") == ["active", "concluded"]
    assert bash_completes(source, "i3sa", "completion", "") == ["bash", "zsh"]
    assert "--exit-with-parent" in bash_completes(source, "i3sa", "sim", "--")  # the simulator's own options


def test_the_zsh_script_is_a_compdef_file(capsys):
    source = script("zsh", capsys)
    assert source.startswith("#compdef i3sa\n") and "compdef _i3sa i3sa" in source
    if shutil.which("zsh") is None:
        pytest.skip("zsh is not installed: only its form is checked")
    subprocess.run(["zsh", "-n"], input=source, text=True, check=True)
