"""Shell completion for bash and zsh, generated from the argparse parser so that it never drifts from `--help`.

`command_tree(parser)` reads, for every command path (`""`, `robots`, `robots check`, ...), its subcommands, its
options and the values an option accepts (`choices`); `bash_script` and `zsh_script` write those tables as shell
`case` functions plus a small completer that walks the words typed so far. Anything else (PATH arguments, a
robot name) completes as a file name.
"""

from __future__ import annotations

import argparse
import shlex
from dataclasses import dataclass, field


@dataclass(frozen=True)
class CommandNode:
    """What can follow one command path: its subcommands, its options, the choices of options that have them, and
    those of its positional arguments (`completion bash|zsh`)."""

    subcommands: tuple[str, ...] = ()
    options: tuple[str, ...] = ()
    choices: dict[str, tuple[str, ...]] = field(default_factory=dict)
    values: tuple[str, ...] = ()


def command_tree(parser: argparse.ArgumentParser, extra: dict[str, argparse.ArgumentParser] | None = None,
                 path: str = "") -> dict[str, CommandNode]:
    """Every command path of `parser` and what can follow it; `extra` gives the parser of a path that parses its
    own options (`sim`)."""
    extra = extra or {}
    subs: dict[str, argparse.ArgumentParser] = {}
    options: list[str] = []
    choices: dict[str, tuple[str, ...]] = {}
    values: list[str] = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            subs.update(action.choices)
        elif action.option_strings:
            options += action.option_strings
            if action.choices:
                choices.update({opt: tuple(str(c) for c in action.choices) for opt in action.option_strings})
        elif action.choices:
            values += [str(c) for c in action.choices]
    tree = {path: CommandNode(tuple(subs), tuple(options), choices, tuple(values))}
    for name, sub in subs.items():
        child = f"{path} {name}".strip()
        tree.update(command_tree(extra.get(child, sub), extra, child))
    return tree


def _case(function: str, entries: dict[str, tuple[str, ...]]) -> str:
    """A shell function printing the words of its first argument's entry (nothing for any other)."""
    arms = "".join(f"        {shlex.quote(key)}) echo {shlex.quote(' '.join(words))} ;;\n"
                   for key, words in entries.items() if words)
    return f"{function}() {{\n    case \"$1\" in\n{arms}    esac\n}}\n"


def _tables(tree: dict[str, CommandNode]) -> str:
    """The lookup functions shared by both shells: subcommands, options, an option's choices, positional values."""
    choices = {f"{path} {opt}".strip(): words for path, node in tree.items() for opt, words in node.choices.items()}
    return (_case("_i3sa_subcommands", {path: node.subcommands for path, node in tree.items()})
            + _case("_i3sa_options", {path: node.options for path, node in tree.items()})
            + _case("_i3sa_choices", choices)
            + _case("_i3sa_values", {path: node.values for path, node in tree.items()}))


HEADER = "# {shell} completion for i3sa, generated from its command line by `i3sa completion {shell}`.\n"

BASH = """
_i3sa() {
    local cur="${COMP_WORDS[COMP_CWORD]}" prev="${COMP_WORDS[COMP_CWORD-1]}" at="" word i words
    for ((i = 1; i < COMP_CWORD; i++)); do
        word="${COMP_WORDS[i]}"
        if [[ "$word" != -* && " $(_i3sa_subcommands "$at") " == *" $word "* ]]; then at="${at:+$at }$word"; fi
    done
    words="$(_i3sa_choices "${at:+$at }$prev")"
    if [[ -z "$words" && "$cur" == -* ]]; then words="$(_i3sa_options "$at")"; fi
    if [[ -z "$words" && "$cur" != -* ]]; then words="$(_i3sa_subcommands "$at") $(_i3sa_values "$at")"; fi
    words="${words## }"
    if [[ -n "$words" ]]; then
        COMPREPLY=($(compgen -W "$words" -- "$cur"))
    else
        COMPREPLY=($(compgen -f -- "$cur"))
    fi
}
complete -o filenames -F _i3sa i3sa
"""

ZSH = """
_i3sa() {
    local cur="${words[CURRENT]}" prev="${words[CURRENT-1]}" at="" word i found
    for ((i = 2; i < CURRENT; i++)); do
        word="${words[i]}"
        if [[ "$word" != -* && " $(_i3sa_subcommands "$at") " == *" $word "* ]]; then at="${at:+$at }$word"; fi
    done
    found="$(_i3sa_choices "${at:+$at }$prev")"
    if [[ -z "$found" && "$cur" == -* ]]; then found="$(_i3sa_options "$at")"; fi
    if [[ -z "$found" && "$cur" != -* ]]; then found="$(_i3sa_subcommands "$at") $(_i3sa_values "$at")"; fi
    found="${found## }"
    if [[ -n "$found" ]]; then
        compadd -- ${=found}
    else
        _files
    fi
}
if [[ "${funcstack[1]}" == "_i3sa" ]]; then
    _i3sa "$@"
else
    compdef _i3sa i3sa
fi
"""


def bash_script(tree: dict[str, CommandNode]) -> str:
    """The bash completion (`source <(i3sa completion bash)`)."""
    return HEADER.format(shell="bash") + _tables(tree) + BASH


def zsh_script(tree: dict[str, CommandNode]) -> str:
    """The zsh completion: a `_i3sa` file on $fpath, or `source <(i3sa completion zsh)` after compinit."""
    return "#compdef i3sa\n" + HEADER.format(shell="zsh") + _tables(tree) + ZSH


SCRIPTS = {"bash": bash_script, "zsh": zsh_script}
