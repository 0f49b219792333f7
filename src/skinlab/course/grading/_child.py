"""The process one answer runs in: ``python -I _child.py FD``, started by :mod:`._sandbox`.

It reads its setup (one JSON line) and then one line per call from stdin, and writes one JSON
line per reply to file descriptor ``FD`` (its stdout and stderr go nowhere, so an answer's
prints cannot pose as replies). Before the answer's code runs it

* lowers its own resource limits (CPU seconds, address space, file size, no core files);
* builds the answer's namespace: ``np``, ``math`` and ``quat`` (the exercise's allowed part of
  :mod:`._toolkit`, also what ``from skinlab import quaternion as quat`` gives); skinlab's
  package itself is never imported here;
* replaces the exercise's forbidden functions outside skinlab (``np.polyfit``, ``complex``, ...)
  by stubs wherever a loaded module holds them;
* installs an audit hook (:func:`sys.addaudithook`, which no code can remove) that refuses
  imports of the blocked packages (skinlab, scipy, ...), new processes, signals, sockets,
  native calls (ctypes), the garbage collector's object lists, file changes, and opening any
  file outside the standard library, the site packages (skinlab's own folder excluded) and its
  temporary working folder (and this module's own three files, which a traceback reads).

Every refusal is sent to the grader the moment it happens (a ``forbidden`` line), so an answer
that catches the exception or tampers with this module afterwards cannot take it back.
It imports the standard library, numpy and :mod:`._codec` only (loaded from its own folder by path).
"""

import ast
import builtins
import os
import resource
import sys
import warnings

_DENIED_EVENTS = (
    "os.system", "os.exec", "os.posix_spawn", "os.spawn", "os.fork", "os.forkpty", "os.kill", "os.killpg",
    "signal.pthread_kill", "subprocess.", "socket.", "ctypes.", "gc.get_", "os.remove", "os.rename", "os.rmdir",
    "os.mkdir", "os.chmod", "os.chown", "os.symlink", "os.link", "os.truncate", "os.utime", "shutil.",
    "sys.remote_exec", "_posixsubprocess", "pty.", "mmap.",
)  # fmt: skip
_COMPLEX = (complex,)  # the type, kept before an exercise that forbids complex replaces the builtin
_WRITE_FLAGS = os.O_WRONLY | os.O_RDWR | os.O_CREAT | os.O_TRUNC | os.O_APPEND


class Forbidden(BaseException):
    """Raised where an answer uses what its exercise forbids (a BaseException: ``except Exception`` misses it)."""


def _refuser(out: int):
    """``refuse(what, stop=True)``: tell the grader at once (so no later code can take it back), then raise."""
    write, dumps = os.write, __import__("json").dumps

    def refuse(what: str, stop: bool = True):
        write(out, dumps({"forbidden": what}).encode("utf-8") + b"\n")
        if stop:
            raise Forbidden(what)

    return refuse


def _limit(limits: dict) -> None:
    cpu = int(limits["cpu"]) + 1
    resource.setrlimit(resource.RLIMIT_CPU, (cpu, cpu))
    resource.setrlimit(resource.RLIMIT_AS, (limits["memory"], limits["memory"]))
    resource.setrlimit(resource.RLIMIT_FSIZE, (limits["fsize"], limits["fsize"]))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


def _inside(path: str, roots) -> bool:
    return any(path == root or path.startswith(root.rstrip(os.sep) + os.sep) for root in roots)


def _audit_hook(setup: dict, refuse):
    blocked = tuple(setup["blocked"])
    readable, hidden = tuple(setup["readable"]), tuple(setup["hidden"])
    here = os.path.realpath(os.getcwd())
    folder = os.path.dirname(os.path.realpath(__file__))
    own = tuple(os.path.join(folder, name) for name in ("_child.py", "_codec.py", "_toolkit.py"))

    def hook(event, args):
        if event == "import":
            module = str(args[0])
            if any(module == b or module.startswith(b + ".") for b in blocked):
                refuse(f"import {module}", stop=False)
                raise ImportError(f"{module} cannot be imported when grading")
        elif event == "open":
            _check_open(args, (here, *own), readable, hidden, refuse)
        elif event.startswith(_DENIED_EVENTS):
            refuse(event)

    return hook


def _check_open(args, free, readable, hidden, refuse) -> None:
    path, mode, flags = args
    if isinstance(path, int):
        return
    real = os.path.realpath(os.fsdecode(path))
    writes = any(c in str(mode or "") for c in "wax+") or bool((flags or 0) & _WRITE_FLAGS)
    if _inside(real, free[:1]) or (real in free[1:] and not writes):
        return
    if writes or _inside(real, hidden) or not _inside(real, readable):
        refuse(f"open {real}")


def _module(name: str, refuse, package: bool = False, withheld=None):
    """An empty module ``name`` whose missing attributes are refused.

    With ``withheld`` (the toolkit's names), only those are refused (the exercise forbids them);
    another missing name is an :class:`AttributeError` saying what the grader's module offers.
    """
    import types

    module = types.ModuleType(name)
    if package:
        module.__path__ = []

    def missing(attribute: str):
        if attribute.startswith("__"):
            raise AttributeError(attribute)
        if withheld is not None and attribute not in withheld:
            offered = sorted(n for n in vars(module) if not n.startswith("_"))
            raise AttributeError(f"the grader's {name} has no {attribute}; it offers {offered}")
        refuse(f"{name}.{attribute}")

    module.__getattr__ = missing
    return module


def _toolkit(names, folder: str, np, refuse):
    """skinlab's quaternion module as the answer may see it: the offered :mod:`._toolkit` functions alone.

    It is also what ``from skinlab import quaternion as quat`` (the notebooks' import) gives: the
    modules ``skinlab``, ``skinlab.core``, ``skinlab.quaternion`` and ``skinlab.core.quaternion``
    are these stand-ins, and any other name of skinlab is refused.
    """
    with open(os.path.join(folder, "_toolkit.py"), encoding="utf-8") as file:
        tree = ast.parse(file.read())
    functions = {node.name: node for node in tree.body if isinstance(node, ast.FunctionDef)}
    quat = _module("skinlab.core.quaternion", refuse, withheld=set(functions) - set(names))
    for name in names:
        scope = {"np": np, "__name__": quat.__name__}
        exec(compile(ast.Module([functions[name]], []), quat.__name__, "exec"), scope)
        setattr(quat, name, scope[name])
    package, core = _module("skinlab", refuse, package=True), _module("skinlab.core", refuse, package=True)
    package.core, package.quaternion, core.quaternion = core, quat, quat
    sys.modules.update(
        {"skinlab": package, "skinlab.core": core, "skinlab.quaternion": quat, "skinlab.core.quaternion": quat}
    )
    return quat


def _stub(description: str, refuse):
    def forbidden(*args, **kwargs):
        refuse(description)

    forbidden.__name__ = description.rsplit(".", 1)[-1]
    return forbidden


def _forbid(pairs, refuse) -> None:
    """Replace each ``(module, attribute)`` by a stub in every loaded module that holds it."""
    import importlib

    for module_name, attribute in pairs:
        target = getattr(importlib.import_module(module_name), attribute)
        stub = _stub(f"{module_name}.{attribute}" if module_name != "builtins" else attribute, refuse)
        for module in list(sys.modules.values()):
            space = getattr(module, "__dict__", None)
            if not isinstance(space, dict):
                continue
            for key, value in list(space.items()):
                if value is target:
                    space[key] = stub


def _constants(code):
    for constant in code.co_consts:
        if hasattr(constant, "co_consts"):
            yield from _constants(constant)
        else:
            yield constant


def _load(setup: dict, namespace: dict, refuse):
    """Run the answer's statements one by one; the first error's line, or None."""
    try:
        tree = ast.parse(setup["source"], "<answer>")
    except SyntaxError as error:
        return f"SyntaxError: {error.msg} (line {error.lineno})"
    first = None
    for statement in tree.body:
        code = compile(ast.Module([statement], []), "<answer>", "exec")
        if setup["no_complex"] and any(isinstance(c, _COMPLEX) for c in _constants(code)):
            refuse("complex numbers", stop=False)
        try:
            exec(code, namespace)
        except BaseException as error:  # noqa: BLE001 - an answer's bug (or exit) is reported, never raised
            first = first or f"line {statement.lineno}: {type(error).__name__}: {error}"
    return first


def _reply(out, message: dict, codec) -> None:
    try:
        line = codec.dumps(message)
    except TypeError as error:
        line = codec.dumps({"error": f"TypeError: your answer returned {error}, not numbers or text", "type": "Type"})
    os.write(out, line)


def _answer(setup: dict, namespace: dict, problem) -> dict:
    name = setup["name"]
    if name not in namespace:
        return {"error": problem or f"NameError: your cell does not define {name}", "type": "NameError"}
    if setup["value"]:
        if namespace[name] is Ellipsis or namespace[name] is None:
            return {"error": f"not attempted yet: {name} is still `...`", "type": "NotImplementedError"}
        return {"value": namespace[name]}
    if not callable(namespace[name]):
        return {"error": f"TypeError: {name} is a {type(namespace[name]).__name__}, not a function", "type": "Type"}
    return {"ready": True}


def _call(function, request, codec) -> dict:
    try:
        args = codec.loads(request, views=True)["args"]
        return {"result": function(*args)}
    except BaseException as error:  # noqa: BLE001 - whatever the answer raises is its result
        return {"error": f"{type(error).__name__}: {error}"[:300], "type": type(error).__name__}


def main() -> None:
    """Set up, load the answer, then answer one call per line of stdin until it closes."""
    out, folder = int(sys.argv[1]), os.path.dirname(os.path.abspath(__file__))
    stdin = sys.stdin.buffer
    import json

    setup = json.loads(stdin.readline())
    _limit(setup["limits"])
    import importlib.util
    import math

    import numpy as np

    spec = importlib.util.spec_from_file_location("_codec", os.path.join(folder, "_codec.py"))
    codec = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(codec)
    refuse = _refuser(out)
    namespace = {
        "__name__": "__answer__",
        "np": np,
        "math": math,
        "quat": _toolkit(setup["toolkit"], folder, np, refuse),
    }
    _forbid(setup["forbidden"], refuse)
    sys.addaudithook(_audit_hook(setup, refuse))
    builtins.__dict__.pop("breakpoint", None)
    warnings.simplefilter("ignore")  # an answer's warnings are no grade, and printing them reads source files
    problem = _load(setup, namespace, refuse)
    _reply(out, _answer(setup, namespace, problem), codec)
    while True:
        request = stdin.readline()
        if not request:
            return
        _reply(out, _call(namespace[setup["name"]], request, codec), codec)


if __name__ == "__main__":
    main()
