"""CasADi functions compiled to C once per machine and cached on disk (docs/design.md §16).

CasADi evaluates an SX function in its virtual machine. The same function generated as C
(:class:`casadi.CodeGenerator`) and compiled by the system's C compiler runs 2.5-3.5x faster at
``-O0`` (IDVD's S5 Jacobian: 850 -> 340 us, its objective Hessian: 660 -> 190 us) and gives the
same numbers to the bit: the generated code performs the virtual machine's operations in its order,
and the compiler may not contract them into fused multiply-adds (``-ffp-contract=off``, no
fast-math). So compiling changes how fast, never what.

:func:`compile_derived` keys each function by the SHA-256 of the compiler command, the CasADi
version, its name and a key the caller gives: what the functions are derived from and the code
deriving them, so a cache hit does not even build them. If every library is in the cache
directory they are loaded at once (milliseconds). Otherwise a background thread has them
generated and compiled (seconds) by a helper process (``python -m
auv_dock_guidance.core.compiled``: at low priority, the compilers in parallel, under a file lock
so concurrent processes compile each once, in a session of its own so it finishes even if the
caller is stopped) while the caller goes on with the functions themselves;
:meth:`Compilation.result` then gives the compiled ones. Any failure (no compiler, a read-only
cache) logs one warning and leaves the functions themselves, evaluated by the virtual machine.

The cache directory is ``$AUV_DOCK_CACHE_DIR``, else ``$XDG_CACHE_HOME/auv_dock``, else
``~/.cache/auv_dock``; the compiler is ``$CC``, else ``cc``.
"""

from __future__ import annotations

import argparse
import fcntl
import hashlib
import logging
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import threading
from collections.abc import Callable, Sequence
from pathlib import Path

import casadi as ca

CACHE_DIR_ENV = "AUV_DOCK_CACHE_DIR"
#: flags every compilation gets: position-independent code, and no contraction of a * b + c into
#: one rounding (which would make compiled results differ from the virtual machine's)
REQUIRED_FLAGS = ("-fPIC", "-shared", "-ffp-contract=off")
NICENESS = 10  # the compilers yield the CPU to the vehicle's own work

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


class Compilation:
    """Compiled equivalents of some functions, ready now or being compiled in the background.

    ``names`` and ``build`` (a callable making the functions) describe them; the cache key of
    each is ``key`` and its name, so a cache hit never builds them: the key must determine them
    completely (:func:`compile_derived`).
    """

    def __init__(
        self,
        names: Sequence[str],
        build: Callable[[], Sequence[ca.Function]],
        key: str,
        optimisation: int,
    ) -> None:
        self.names = list(names)
        self._build = build
        #: the functions themselves while they are being compiled (None on a cache hit)
        self.functions: list[ca.Function] | None = None
        self._result: list[ca.Function] | None = None
        self._paths: list[Path] = []
        self._thread: threading.Thread | None = None
        try:
            command = compiler_command(optimisation)
            directory = cache_dir()
            directory.mkdir(parents=True, exist_ok=True)
            self._paths = [_library_path(key, name, command, directory) for name in self.names]
            if all(p.exists() for p in self._paths):
                self._load()
            else:
                self._thread = threading.Thread(
                    target=self._compile,
                    args=([f.serialize() for f in self._built()], command, directory),
                    name="compile-" + self.names[0],
                    daemon=True,
                )
                self._thread.start()
        except (OSError, ValueError) as err:
            self._fail(err)

    def _built(self) -> list[ca.Function]:
        if self.functions is None:
            self.functions = list(self._build())
            if [f.name() for f in self.functions] != self.names:
                raise ValueError(f"built {[f.name() for f in self.functions]}, not {self.names}")
        return self.functions

    def ready(self) -> bool:
        """Whether :meth:`result` returns without waiting."""
        return self._thread is None or not self._thread.is_alive()

    def result(self) -> list[ca.Function]:
        """The compiled functions (waiting for them if needed), or the functions themselves if
        compiling failed."""
        if self._thread is not None:
            self._thread.join()
        if self._result is None:  # the thread has finished: its libraries are in the cache
            self._load()
        assert self._result is not None
        return self._result

    def _compile(self, serialised: list[str], command: list[str], directory: Path) -> None:
        """Have the helper process compile the missing libraries, and wait for it."""
        jobs: Path | None = None
        try:
            jobs = Path(tempfile.mkdtemp(prefix="jobs-", dir=directory))
            for k, (text, path) in enumerate(zip(serialised, self._paths)):
                (jobs / f"{k}.casadi").write_text(text)
                (jobs / f"{k}.target").write_text(str(path))
            # its own session: it finishes (and fills the cache) even if this process is stopped
            done = subprocess.run(
                [sys.executable, "-m", __name__, str(jobs), "--", *command],
                capture_output=True,
                text=True,
                start_new_session=True,
            )
            if done.returncode != 0:
                raise RuntimeError((done.stdout + done.stderr).strip()[-1000:])
        except (OSError, RuntimeError) as err:
            self._fail(err)
        finally:  # the helper removes its jobs itself, unless it never started
            if jobs is not None:
                shutil.rmtree(jobs, ignore_errors=True)

    def _load(self) -> None:
        if self._result is not None:
            return
        try:
            self._result = [ca.external(n, str(p)) for n, p in zip(self.names, self._paths)]
        except RuntimeError as err:
            self._fail(err)

    def _fail(self, err: Exception) -> None:
        _log.warning(
            "compiling %s failed (%s); evaluating them in CasADi's virtual machine instead",
            ", ".join(self.names),
            err,
        )
        self._result = self._built()


def compile_derived(
    names: Sequence[str],
    build: Callable[[], Sequence[ca.Function]],
    key: str,
    optimisation: int = 0,
) -> Compilation:
    """Start compiling the functions ``build()`` makes, called ``names``, keyed by ``key``: a
    text that determines them completely (e.g. the serialisation of the functions they are
    derived from and the code that derives them), so a cache hit neither builds nor serialises
    them."""
    return Compilation(names, build, key, optimisation)


def _library_path(key: str, name: str, command: Sequence[str], directory: Path) -> Path:
    digest = hashlib.sha256()
    for part in (ca.CasadiMeta.version(), " ".join(command), name, key):
        digest.update(part.encode())
        digest.update(b"\0")
    return directory / f"{name}-{digest.hexdigest()[:24]}.so"


def _build(jobs: Path, command: Sequence[str]) -> list[str]:
    """Generate C for each ``jobs/<k>.casadi`` whose library ``jobs/<k>.target`` is missing and
    compile them in parallel; each library appears under its name only when complete. Returns
    the failures."""
    running = []
    for serialised in sorted(jobs.glob("*.casadi")):
        target = Path(serialised.with_suffix(".target").read_text())
        if target.exists():  # compiled meanwhile by another process
            continue
        generator = ca.CodeGenerator("generated.c", {"with_header": False})
        generator.add(ca.Function.deserialize(serialised.read_text()))
        source = serialised.with_suffix(".c")
        source.write_text(generator.dump())
        partial = serialised.with_suffix(".so")
        argv = [*command, str(source), "-o", str(partial), "-lm"]
        try:
            proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        except OSError as err:
            return [f"{command[0]}: {err}"]
        running.append((proc, partial, target))
    failures = []
    for proc, partial, target in running:
        output = proc.communicate()[0].decode(errors="replace").strip()
        if proc.returncode != 0:
            failures.append(f"{target.name}: {command[0]} exit {proc.returncode}: {output[-400:]}")
        else:
            os.replace(partial, target)
    return failures


def main(argv: Sequence[str] | None = None) -> int:
    """The helper process (module docstring): compile the jobs of a directory, under the cache's
    lock, at low priority; the directory is removed at the end."""
    parser = argparse.ArgumentParser(description="compile serialised CasADi functions")
    parser.add_argument("jobs", type=Path, help="directory of <k>.casadi and <k>.target files")
    parser.add_argument("command", nargs="+", help="the compiler and its flags")
    args = parser.parse_args(argv)
    os.nice(NICENESS)
    try:
        with open(args.jobs.parent / ".lock", "a") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)  # one process compiles; the others then load
            failures = _build(args.jobs, args.command)
    finally:
        shutil.rmtree(args.jobs, ignore_errors=True)
    for failure in failures:
        print(failure, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
