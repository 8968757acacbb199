"""The Dask side of a sequence: the client (a local cluster, or a running one, over TCP or TLS)
and the check, before any task, that every worker sees the frames and the output folder."""

from __future__ import annotations

import os
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from ..errors import GMDSError

__all__ = ["TLSFiles", "check_workers_see", "dask_client"]


@dataclass(frozen=True)
class TLSFiles:
    """The certificate files of a client of a TLS scheduler (Dask's ``distributed.comm.tls`` settings).

    Attributes
    ----------
    ca_file, cert, key : str or None
        The certificate authority, the client's certificate and its key (PEM files). Left out,
        they come from Dask's configuration (``distributed.comm.tls.ca-file``, ``.client.cert``,
        ``.client.key``, e.g. in ``~/.config/dask/distributed.yaml``).
    """

    ca_file: str | None = None
    cert: str | None = None
    key: str | None = None

    def security(self):
        """A ``distributed.Security`` for these files, or None when neither they nor the configuration name any.

        Raises
        ------
        GMDSError
            A named file that is not there.
        """
        import dask
        from distributed import Security

        for flag, path in (("--tls-ca-file", self.ca_file), ("--tls-cert", self.cert), ("--tls-key", self.key)):
            if path is not None and not Path(path).is_file():
                raise GMDSError(f"{flag} {path}: no such file")
        ca_file = self.ca_file or dask.config.get("distributed.comm.tls.ca-file", None)
        cert = self.cert or dask.config.get("distributed.comm.tls.client.cert", None)
        key = self.key or dask.config.get("distributed.comm.tls.client.key", None)
        if not (ca_file and cert):
            return None
        return Security(tls_ca_file=ca_file, tls_client_cert=cert, tls_client_key=key, require_encryption=True)


@contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None,
                tls: TLSFiles | None = None) -> Iterator[object]:
    """A Dask client: on an existing cluster, or on a local one started (and stopped) here.

    Parameters
    ----------
    workers : int, optional
        Worker processes of the local cluster (one thread each, loopback only); default 1.
    scheduler : str, optional
        Address of a running scheduler, e.g. ``tcp://10.0.0.5:8786`` or ``tls://10.0.0.5:8786``.
    tls : TLSFiles, optional
        Certificates for a ``tls://`` scheduler (else Dask's configuration's).

    Raises
    ------
    GMDSError
        When the scheduler cannot be reached, a ``tls://`` one has no certificates to connect
        with, or ``workers`` is below 1.
    """
    from distributed import Client, LocalCluster

    if scheduler is not None:
        security = (tls or TLSFiles()).security()
        if scheduler.startswith("tls://") and security is None:
            raise GMDSError(f"--scheduler {scheduler} is a TLS scheduler: give --tls-ca-file and --tls-cert "
                            "(and --tls-key unless the certificate holds it), or set distributed.comm.tls in a "
                            "Dask configuration file")
        try:
            client = Client(scheduler, timeout="10s", security=security)
        except (OSError, TimeoutError, ValueError, TypeError) as exc:
            first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise GMDSError(f"--scheduler {scheduler}: cannot reach a Dask scheduler there ({first})") from None
        try:
            yield client
        finally:
            client.close()
        return
    workers = 1 if workers is None else workers
    if workers < 1:
        raise GMDSError(f"--workers {workers}: give at least 1 worker")
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster, Client(cluster) as client:
        yield client


def _sees_paths(frames: list[str], out_dir: str) -> str | None:
    """On a worker: the first frame file or output folder it cannot use, or None."""
    for path in frames:
        if not os.path.isfile(path):
            return f"cannot read the frame {path}"
    if not (os.path.isdir(out_dir) and os.access(out_dir, os.W_OK)):
        return f"cannot write into {out_dir}"
    return None


def check_workers_see(client, jobs: Sequence) -> None:
    """Stop before any task when a worker cannot read the frames or write the output.

    A remote cluster needs them on a path every worker sees (a shared file system); found in a
    task, it was one missing-file error per frame.

    Parameters
    ----------
    client : distributed.Client
    jobs : sequence of FrameJob
        The frames to paint (their ``path`` and ``map_path``).

    Raises
    ------
    GMDSError
        Naming the worker, the path and what to do.
    """
    if not jobs:
        return
    answers = client.run(_sees_paths, [str(job.path) for job in jobs], str(jobs[0].map_path.parent))
    for worker, problem in sorted(answers.items()):
        if problem is not None:
            raise GMDSError(f"Dask worker {worker} {problem}: the frames and the output folder must be on a "
                            "path every worker sees (a shared file system, mounted at the same place)")
