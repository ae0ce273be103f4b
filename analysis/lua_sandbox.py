"""A Lua model file evaluated as data: in a child process, with nothing but Lua's pure libraries, bounded in time,
instructions, memory and the size of what it returns.

A model file is data from anywhere, so its Lua gets no Python (lupa's `python` table is removed and every
attribute of a Python object refused), no files, processes, modules, bytecode, finalizers (Lua runs `__gc`
without hooks) or debug access. Its instructions are counted by a hook in every coroutine;
past `MAX_INSTRUCTIONS` the hook raises on every further instruction, so a `pcall` that swallows the error gets
nowhere, and the answer is refused even if the model caught the error and returned. Work inside C functions (a
backtracking string pattern) is not counted by Lua: the child is killed after `WALL_SECONDS` for that. The
returned table becomes JSON within `MAX_VALUES` values, `MAX_DEPTH` levels and `MAX_TEXT` characters of strings.

The child is this module run as `python -m analysis.lua_sandbox` (standard library and lupa only): the request
(`{"source", "name"}`) on stdin, one JSON answer (`{"model"}` or `{"error"}`) on stdout.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

MAX_INSTRUCTIONS = 50_000_000
HOOK_EVERY = 1000  # instructions between two counts of the hook
MAX_MEMORY = 256 << 20
WALL_SECONDS = 10.0
MAX_VALUES = 100_000
MAX_DEPTH = 32
MAX_TEXT = 1 << 20

PRELUDE = f"""
local on_limit = ...
local sethook, create, err, setmeta, rawget = debug.sethook, coroutine.create, error, setmetatable, rawget
local used, hit = 0, false
local message = "the model ran more than {MAX_INSTRUCTIONS} Lua instructions"
local function refuse() err(message, 0) end
local function tick()
  if hit then refuse() end
  used = used + {HOOK_EVERY}
  if used > {MAX_INSTRUCTIONS} then
    hit = true
    on_limit()
    sethook(refuse, "", 1)
    refuse()
  end
end
sethook(tick, "", {HOOK_EVERY})
coroutine.create = function(f)
  local co = create(f)
  sethook(co, hit and refuse or tick, "", hit and 1 or {HOOK_EVERY})
  return co
end
coroutine.wrap = function(f)
  local co = coroutine.create(f)
  return function(...)
    local answer = table.pack(coroutine.resume(co, ...))
    if not answer[1] then err(answer[2], 0) end
    return table.unpack(answer, 2, answer.n)
  end
end
setmetatable = function(t, mt)
  if mt ~= nil and rawget(mt, "__gc") ~= nil then err("a model may not set finalizers (__gc)", 2) end
  return setmeta(t, mt)
end
print = function() end
python, os, io, package, require, dofile, loadfile, load, loadstring, debug, collectgarbage = nil
string.dump = nil
"""


class LuaSandboxError(Exception):
    """The Lua could not be evaluated as a model; `str()` says why in one line (without the file name)."""


def evaluate(source: str, name: str) -> Any:
    """The value the Lua chunk `source` returns (or its global `model`) as JSON data, evaluated in a child process.

    `name` names the chunk in Lua's error messages. Raises `LuaSandboxError` for a Lua error, a limit passed
    or a child that did not answer within `WALL_SECONDS`.
    """
    request = json.dumps({"source": source, "name": name})
    try:
        done = subprocess.run([sys.executable, "-m", "analysis.lua_sandbox"], input=request, capture_output=True,
                              text=True, timeout=WALL_SECONDS, env=_child_env())
    except subprocess.TimeoutExpired:
        raise LuaSandboxError(f"the model did not finish within {WALL_SECONDS:.0f} s (an endless loop inside a "
                              "Lua library call, such as a backtracking string pattern?)") from None
    try:
        answer = json.loads(done.stdout)
    except ValueError:
        why = (done.stderr.strip().splitlines() or [f"exit status {done.returncode}"])[-1]
        raise LuaSandboxError(f"the Lua evaluator failed: {why[:300]}") from None
    if "error" in answer:
        raise LuaSandboxError(str(answer["error"]))
    return answer["model"]


def _child_env() -> dict[str, str]:
    """The environment with this package's root first on the path, so the child imports this very module."""
    root = str(Path(__file__).resolve().parents[1])
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([root, *filter(None, [env.get("PYTHONPATH")])])
    return env


def evaluate_here(source: str, name: str) -> Any:
    """What `evaluate` does, in this process (the child's work): run the chunk under the limits, return its data."""
    import lupa

    hit: list[bool] = []
    lua = lupa.LuaRuntime(register_eval=False, register_builtins=False, unpack_returned_tuples=True,
                          max_memory=MAX_MEMORY, attribute_filter=_no_attributes)
    lua.execute(PRELUDE, lambda: hit.append(True))
    try:
        result = lua.execute(source, name=name, mode="t")
        if result is None:
            result = lua.globals()["model"]
        if hit:
            raise LuaSandboxError(f"the model ran more than {MAX_INSTRUCTIONS} Lua instructions")
        return _Plain().convert(result, lupa)
    except MemoryError:
        raise LuaSandboxError(f"the model needed more than {MAX_MEMORY >> 20} MiB") from None
    except lupa.LuaError as exc:
        raise LuaSandboxError(f"Lua error: {_first_line(exc)}") from None


def _no_attributes(_obj: Any, name: str, _is_setting: bool) -> str:
    """lupa's attribute filter: Lua reaches no attribute of any Python object (no `__class__` to climb)."""
    raise AttributeError(f"a model may not use Python attributes ({name!r})")


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return (text.splitlines()[0] if text else type(exc).__name__)[:300]


class _Plain:
    """Lua values -> JSON data within the budgets: sequences 1..n -> lists, other tables -> dicts of str keys."""

    def __init__(self) -> None:
        self.values = 0
        self.text = 0

    def convert(self, value: Any, lupa: ModuleType, depth: int = 0) -> Any:
        self.values += 1
        if self.values > MAX_VALUES:
            raise LuaSandboxError(f"the model table holds more than {MAX_VALUES} values")
        if depth > MAX_DEPTH:
            raise LuaSandboxError(f"the model table nests deeper than {MAX_DEPTH} levels (or refers to itself)")
        if value is None or isinstance(value, (bool, int, float)):
            return value
        if isinstance(value, bytes):
            value = value.decode("utf-8", errors="replace")
        if isinstance(value, str):
            self.text += len(value)
            if self.text > MAX_TEXT:
                raise LuaSandboxError(f"the model's strings hold more than {MAX_TEXT} characters")
            return value
        if lupa.lua_type(value) != "table":
            raise LuaSandboxError(f"the model holds a Lua {lupa.lua_type(value) or type(value).__name__}, not data")
        items = []
        for item in value.items():
            items.append(item)
            if len(items) + self.values > MAX_VALUES:
                raise LuaSandboxError(f"the model table holds more than {MAX_VALUES} values")
        keys = [k for k, _ in items]
        if keys and all(type(k) is int for k in keys) and sorted(keys) == list(range(1, len(keys) + 1)):
            ordered = sorted(items, key=lambda kv: kv[0])
            return [self.convert(v, lupa, depth + 1) for _, v in ordered]
        out = {}
        for key, item in items:
            if isinstance(key, bytes):
                key = key.decode("utf-8", errors="replace")
            if not isinstance(key, (str, int)) or isinstance(key, bool):
                raise LuaSandboxError(f"the model table has a key of Lua type {lupa.lua_type(key) or type(key).__name__}")
            out[str(key)] = self.convert(item, lupa, depth + 1)
        return out


def main() -> None:
    """The child: one request on stdin, one answer on stdout, then exit at once (closing the Lua state would run
    leftover finalizers)."""
    request = json.loads(sys.stdin.read())
    try:
        answer = {"model": evaluate_here(request["source"], request["name"])}
    except LuaSandboxError as exc:
        answer = {"error": str(exc)}
    sys.stdout.write(json.dumps(answer))
    sys.stdout.flush()
    os._exit(0)


if __name__ == "__main__":
    main()
