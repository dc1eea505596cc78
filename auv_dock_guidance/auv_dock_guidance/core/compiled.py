"""CasADi functions compiled to C once per machine and cached on disk (docs/design.md §16).

CasADi evaluates an SX function in its virtual machine. The same function generated as C
(:class:`casadi.CodeGenerator`) and compiled by the system's C compiler runs 2.5-3.5x faster at
``-O0`` (IDVD's S5 Jacobian: 850 -> 340 us, its objective Hessian: 660 -> 190 us) and gives the
same numbers to the bit: the generated code performs the virtual machine's operations in its order,
and the compiler may not contract them into fused multiply-adds (``-ffp-contract=off``, no
fast-math). So compiling changes how fast, never what.

:func:`compiled` keys a function by the SHA-256 of its serialisation, the compiler command and the
CasADi version; a library already in the cache directory is loaded (milliseconds), a missing one is
generated and compiled there first (seconds, in parallel for several functions, under a file lock
so concurrent processes compile it once). Any failure to compile or load (no compiler, a read-only
cache) logs one warning and returns the functions themselves, evaluated by the virtual machine.

The cache directory is ``$AUV_DOCK_CACHE_DIR``, else ``$XDG_CACHE_HOME/auv_dock``, else
``~/.cache/auv_dock``; the compiler is ``$CC``, else ``cc``.
"""

from __future__ import annotations

import fcntl
import hashlib
import logging
import os
import shlex
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path

import casadi as ca

CACHE_DIR_ENV = "AUV_DOCK_CACHE_DIR"
#: flags every compilation gets: position-independent code, and no contraction of a * b + c into
#: one rounding (which would make compiled results differ from the virtual machine's)
REQUIRED_FLAGS = ("-fPIC", "-shared", "-ffp-contract=off")

_log = logging.getLogger(__name__)


def cache_dir() -> Path:
    """Where compiled libraries are kept (module docstring)."""
    if os.environ.get(CACHE_DIR_ENV):
        return Path(os.environ[CACHE_DIR_ENV])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "auv_dock"


def compiler_command(optimisation: int) -> list[str]:
    """The compiler and its flags for optimisation level ``optimisation`` (0-3)."""
    if not 0 <= optimisation <= 3:
        raise ValueError(f"optimisation level must be 0-3, got {optimisation}")
    return [*shlex.split(os.environ.get("CC") or "cc"), f"-O{optimisation}", *REQUIRED_FLAGS]


def _library_path(function: ca.Function, command: Sequence[str], directory: Path) -> Path:
    digest = hashlib.sha256()
    for part in (ca.CasadiMeta.version(), " ".join(command), function.serialize()):
        digest.update(part.encode())
        digest.update(b"\0")
    return directory / f"{function.name()}-{digest.hexdigest()[:24]}.so"


def compiled(functions: Sequence[ca.Function], optimisation: int = 0) -> list[ca.Function]:
    """``functions`` compiled to C (module docstring), in order; on any failure to compile or load
    them, ``functions`` themselves (one warning says why)."""
    command = compiler_command(optimisation)
    directory = cache_dir()
    try:
        directory.mkdir(parents=True, exist_ok=True)
        paths = [_library_path(f, command, directory) for f in functions]
        with open(directory / ".lock", "a") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)  # one process compiles; the others then load
            missing = [(f, p) for f, p in zip(functions, paths) if not p.exists()]
            if missing:
                _compile(missing, command, directory)
        return [ca.external(f.name(), str(p)) for f, p in zip(functions, paths)]
    except (OSError, RuntimeError, subprocess.SubprocessError) as err:
        _log.warning(
            "compiling %s failed (%s); evaluating them in CasADi's virtual machine instead",
            ", ".join(f.name() for f in functions),
            err,
        )
        return list(functions)


def _compile(
    jobs: Sequence[tuple[ca.Function, Path]], command: Sequence[str], directory: Path
) -> None:
    """Generate and compile each (function, library) of ``jobs``, the compilers running in
    parallel; each library appears under its name only when complete."""
    _log.info(
        "compiling %s to C (once per machine, cached in %s)",
        ", ".join(f.name() for f, _ in jobs),
        directory,
    )
    with tempfile.TemporaryDirectory(dir=directory) as tmp:
        running = []
        for function, path in jobs:
            source = Path(tmp) / f"{function.name()}.c"
            generator = ca.CodeGenerator(source.name, {"with_header": False})
            generator.add(function)
            source.write_text(generator.dump())
            partial = Path(tmp) / path.name
            argv = [*command, str(source), "-o", str(partial), "-lm"]
            proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
            running.append((proc, partial, path, argv))
        failures = []
        for proc, partial, path, argv in running:
            output = proc.communicate()[0].decode(errors="replace").strip()
            if proc.returncode != 0:
                failures.append(f"{' '.join(argv)} exited {proc.returncode}: {output[-500:]}")
            else:
                os.replace(partial, path)
        if failures:
            raise RuntimeError("; ".join(failures))
