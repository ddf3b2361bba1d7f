"""A throwaway PostgreSQL cluster from the installed server binaries (Debian: /usr/lib/postgresql/<ver>/bin).

``initdb`` into a temporary directory, ``pg_ctl start`` on a free loopback port (and a unix socket in the
same directory), ready when ``pg_isready`` says so (polled, with a deadline), ``pg_ctl stop`` and the
directory removed at the end. PostgreSQL refuses to run as root, so as root every server command runs as
the ``postgres`` system user (Debian's package creates it) on a directory that user owns.
"""

from __future__ import annotations

import contextlib
import os
import pwd
import re
import shutil
import signal
import socket
import subprocess
import tempfile
import time
import uuid
from collections.abc import Iterator
from pathlib import Path

import psycopg

READY_TIMEOUT_S = 60.0
BIN_ENV = "RUDDERLAB_PG_BIN"


class PostgresMissingError(RuntimeError):
    pass


def find_bin() -> Path:
    """The directory holding initdb, pg_ctl and pg_isready."""
    if os.environ.get(BIN_ENV):
        return Path(os.environ[BIN_ENV])
    debian = sorted(
        Path("/usr/lib/postgresql").glob("*/bin/initdb"),
        key=lambda p: [int(x) for x in re.findall(r"\d+", p.parent.parent.name)],
    )
    if debian:
        return debian[-1].parent
    on_path = shutil.which("initdb")
    if on_path:
        return Path(on_path).parent
    raise PostgresMissingError(
        "PostgreSQL's server binaries (initdb, pg_ctl) were not found in /usr/lib/postgresql/*/bin, on PATH "
        f"or in ${BIN_ENV}: install Debian's package (apt-get install postgresql), as .ci/run does"
    )


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class Cluster:
    def __init__(self, bindir: Path) -> None:
        self.bindir = bindir
        self.user: str | None = None
        if os.geteuid() == 0:
            try:
                pwd.getpwnam("postgres")
            except KeyError as err:
                raise PostgresMissingError(
                    "running as root and there is no 'postgres' user to run the server"
                ) from err
            self.user = "postgres"
        self.dir = Path(
            tempfile.mkdtemp(prefix="rudderlab-pg-")
        )  # not under pytest's 0700 tmp: postgres reads it
        if self.user:
            shutil.chown(self.dir, self.user, self.user)
        self.data = self.dir / "data"
        self.log = self.dir / "server.log"
        self.port = _free_port()
        self.superuser = "rudderlab"

    def _run(self, *args: str) -> subprocess.CompletedProcess[str]:
        cmd = [str(self.bindir / args[0]), *args[1:]]
        res = subprocess.run(cmd, user=self.user, capture_output=True, text=True, cwd=self.dir, check=False)
        if res.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} failed ({res.returncode}): {res.stderr or res.stdout}")
        return res

    def init(self) -> None:
        self._run(
            "initdb", "-D", str(self.data), "-U", self.superuser, "--auth=trust", "-E", "UTF8", "--no-locale",
            "--no-sync",
        )  # fmt: skip

    def start(self) -> None:
        # -W: do not let pg_ctl wait; readiness is polled below with pg_isready
        opts = (
            f"-p {self.port} -k {self.dir} -c listen_addresses=127.0.0.1 -c fsync=off -c max_connections=60"
        )
        self._run("pg_ctl", "-D", str(self.data), "-l", str(self.log), "-o", opts, "-W", "start")
        self.wait_ready()

    def wait_ready(self) -> None:
        deadline = time.monotonic() + READY_TIMEOUT_S
        while True:
            res = subprocess.run(
                [str(self.bindir / "pg_isready"), "-h", "127.0.0.1", "-p", str(self.port), "-t", "1"],
                capture_output=True,
                check=False,
            )
            if res.returncode == 0:
                return
            if time.monotonic() > deadline:
                log = self.log.read_text(errors="replace") if self.log.exists() else ""
                raise RuntimeError(f"PostgreSQL not ready after {READY_TIMEOUT_S:g} s; its log:\n{log}")
            # pg_isready's own -t 1 paces the loop while the server is coming up; exit code 2 ("no response")
            # returns at once, so give the server a beat rather than spinning
            time.sleep(0.05)

    def stop(self) -> None:
        self._run("pg_ctl", "-D", str(self.data), "-m", "fast", "-w", "stop")

    def processes(self) -> list[int]:
        """The postmaster and every process it started (its backends, checkpointer, walwriter ...)."""
        postmaster = int((self.data / "postmaster.pid").read_text().split()[0])
        pids = [postmaster]
        for stat in Path("/proc").glob("[0-9]*/stat"):
            try:
                fields = stat.read_text().rpartition(")")[2].split()
            except OSError:
                continue  # a process that ended meanwhile
            if int(fields[1]) == postmaster:  # the parent pid
                pids.append(int(stat.parent.name))
        return pids

    def pause(self) -> None:
        """Stall the server: every one of its processes stopped (SIGSTOP). Its kernel still accepts
        connections and acknowledges data, as with a server that hangs."""
        for pid in self.processes():
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGSTOP)

    def resume(self) -> None:
        for pid in self.processes():
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGCONT)

    def remove(self) -> None:
        shutil.rmtree(self.dir, ignore_errors=True)

    def url(self, database: str = "postgres") -> str:
        return f"postgresql://{self.superuser}@127.0.0.1:{self.port}/{database}"

    def _admin(self) -> psycopg.Connection[tuple[object, ...]]:
        return psycopg.connect(host="127.0.0.1", port=self.port, user=self.superuser, dbname="postgres",
                               autocommit=True)  # fmt: skip

    def create_database(self) -> str:
        name = f"t_{uuid.uuid4().hex[:12]}"
        with self._admin() as conn:
            conn.execute(f'CREATE DATABASE "{name}"')
        return name

    def drop_database(self, name: str) -> None:
        with self._admin() as conn:
            conn.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')


@contextlib.contextmanager
def running_cluster() -> Iterator[Cluster]:
    cluster = Cluster(find_bin())
    try:
        cluster.init()
        cluster.start()
        yield cluster
    finally:
        with contextlib.suppress(RuntimeError):
            cluster.stop()
        cluster.remove()
