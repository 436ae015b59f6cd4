"""Where cases run: one BLAS thread in every process that solves cases, and the Dask client.

Results must not depend on where a case runs. BLAS libraries (OpenBLAS, MKL, BLIS) and
OpenMP split reductions by thread count, so the same case gives other last digits with 2
threads than with 1 (issue 14: robot_design mass 5.4895647 in 93 iterations in the main
process, 5.4895654 in 91 in a loky worker). :func:`pin_threads` runs before every work unit,
in the main process (sequential and threading backends) and in every worker (the process
pool of :mod:`pipeline.pool` that ``loky`` and ``multiprocessing`` select, Dask), and pins
all of them to :data:`BLAS_THREADS` thread(s).

Dask: :func:`backend` opens a client to ``parallel.dask_address`` (a scheduler started with
``dask scheduler``, workers with ``dask worker``) or, without an address, to a LocalCluster
of ``n_jobs`` single-thread worker processes, and routes joblib to it. distributed's INFO
logs are off unless ``parallel.verbose`` (or the environment variable
``MECHSWEEP_DASK_VERBOSE=1``) asks for them.

Worker loss on Dask: the scheduler moves the cases a dead worker held to the other workers
(``distributed.scheduler.allowed-failures`` = 3 deaths per task before it errs with
``KilledWorker``); rows are stored by the main process only when joblib hands back a
finished unit, so a recomputed case is stored once.
"""

from __future__ import annotations

import contextlib
import errno
import logging
import os
import sys
import threading
from collections.abc import Iterator
from typing import Any

BLAS_THREADS = 1
"""Threads of every BLAS / OpenMP pool in a process that solves cases (1)."""

# Read by OpenBLAS, MKL, BLIS, Accelerate and OpenMP when a library loads; set in this
# process so that libraries loaded later (a task importing scipy lazily) start pinned too.
THREAD_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
              "BLIS_NUM_THREADS", "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")
CONNECT_TIMEOUT_S = 3.0
"""Default time (s) to reach a Dask scheduler before giving up (parallel.dask_timeout_s)."""
WORKERS_TIMEOUT_S = 60.0
"""Default time (s) to wait for the first Dask worker (parallel.dask_workers_timeout_s)."""
VERBOSE_ENV = "MECHSWEEP_DASK_VERBOSE"
DASK_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx", "inproc")

_lock = threading.Lock()
_pinned_modules = -1  # len(sys.modules) at the last pin (a new import may load a library)


class BackendError(RuntimeError):
    """A parallel backend that cannot start (unreachable scheduler, no worker, no dask)."""


def pin_env() -> None:
    """Set the thread-count variables (:data:`THREAD_ENV`) to BLAS_THREADS: libraries
    loaded afterwards by this process and its children start their pools pinned."""
    for var in THREAD_ENV:
        os.environ[var] = str(BLAS_THREADS)


def pin_threads() -> None:
    """Pin BLAS / OpenMP thread pools of this process to BLAS_THREADS (idempotent, cheap).

    Re-pins only when modules were imported since the last call (the ~8 ms threadpoolctl
    scan is then paid once per new import, not per case). The pin is kept for the life of
    the process: a process that has solved a case runs BLAS on one thread afterwards.
    """
    global _pinned_modules
    if len(sys.modules) == _pinned_modules:
        return
    with _lock:
        n = len(sys.modules)
        if n == _pinned_modules:
            return
        from threadpoolctl import threadpool_limits

        pin_env()
        threadpool_limits(limits=BLAS_THREADS)
        _pinned_modules = len(sys.modules)


def thread_counts() -> dict[str, int]:
    """{library file name: threads} of every loaded BLAS / OpenMP pool (diagnostics)."""
    from threadpoolctl import threadpool_info

    return {os.path.basename(d["filepath"]): d["num_threads"] for d in threadpool_info()}


def _option(opts: Any, name: str, default: Any) -> Any:
    value = getattr(opts, name, None)
    return default if value is None else value


def verbose_wanted(opts: Any = None) -> bool:
    """True when distributed's INFO logs are asked for (parallel.verbose or the env var)."""
    if _option(opts, "verbose", False):
        return True
    return os.environ.get(VERBOSE_ENV, "").strip().lower() in ("1", "true", "yes", "on")


def check_address(address: str) -> str:
    """The scheduler address, or ValueError naming parallel.dask_address and the form."""
    scheme, sep, rest = address.partition("://")
    host, _, port = (rest if sep else address).rpartition(":")
    if (sep and scheme not in DASK_SCHEMES) or (scheme != "inproc" and not (
            host and port.isdigit() and 0 < int(port) < 65536)):
        raise ValueError(f"parallel.dask_address = {address!r}: expected "
                         f"<scheme>://<host>:<port> with scheme in {DASK_SCHEMES} and "
                         "port in 1..65535, e.g. tcp://scheduler:8786")
    return address


@contextlib.contextmanager
def quiet_dask(verbose: bool = False) -> Iterator[None]:
    """distributed's loggers at WARNING (INFO when verbose) in this process, for the block."""
    names = ("distributed", "distributed.client", "distributed.scheduler",
             "distributed.nanny", "distributed.worker", "distributed.core",
             "distributed.http.proxy", "distributed.batched", "distributed.comm")
    level = logging.INFO if verbose else logging.WARNING
    old = {n: logging.getLogger(n).level for n in names}
    for n in names:
        logging.getLogger(n).setLevel(level)
    try:
        yield
    finally:
        for n, lv in old.items():
            logging.getLogger(n).setLevel(lv)


def _import_distributed() -> Any:
    # Logging of distributed is set up from dask's config when it is first imported.
    try:
        import dask

        dask.config.set({"logging.distributed": "info" if verbose_wanted() else "warning"})
        import distributed
    except ImportError as exc:  # optional extra
        raise BackendError("parallel.backend = 'dask' needs the dask extra: "
                           "pip install 'mechsweep[dask]'") from exc
    return distributed


def connect(address: str | None, n_workers: int, *, timeout_s: float = CONNECT_TIMEOUT_S,
            workers_timeout_s: float = WORKERS_TIMEOUT_S,
            verbose: bool = False) -> tuple[Any, Any]:
    """(client, cluster): a client to ``address``, or a quiet LocalCluster (cluster None
    for an address). Raises BackendError with one line when nothing answers in time."""
    distributed = _import_distributed()
    if not address:
        level = logging.INFO if verbose else logging.WARNING
        cluster = distributed.LocalCluster(n_workers=n_workers, threads_per_worker=1,
                                           processes=True, dashboard_address=None,
                                           silence_logs=level)
        return distributed.Client(cluster, set_as_default=False), cluster
    check_address(address)
    try:
        client = distributed.Client(address, timeout=timeout_s, set_as_default=False)
    except (OSError, TimeoutError):
        raise BackendError(
            f"parallel.dask_address = {address!r}: no Dask scheduler answered within "
            f"{timeout_s:g} s; start one with `dask scheduler` or "
            "leave parallel.dask_address null for a local cluster") from None
    try:
        client.wait_for_workers(1, timeout=workers_timeout_s)
    except (OSError, TimeoutError):
        client.close()
        raise BackendError(
            f"parallel.dask_address = {address!r}: the scheduler answered but no worker "
            f"joined within {workers_timeout_s:g} s; start workers with "
            f"`dask worker {address} --nthreads 1`") from None
    return client, None


@contextlib.contextmanager
def backend(opts: Any) -> Iterator[None]:
    """Route joblib to the backend of ``opts`` for the block (only Dask needs a setup).

    Reads ``opts.backend``, ``opts.dask_address``, ``opts.n_jobs`` and, when present,
    ``opts.verbose``, ``opts.dask_timeout_s`` (s) and ``opts.dask_workers_timeout_s`` (s).
    """
    if opts.backend != "dask":
        yield
        return
    from joblib import parallel_config

    verbose = verbose_wanted(opts)
    n = opts.n_jobs if opts.n_jobs > 0 else max(1, (os.cpu_count() or 1) + 1 + opts.n_jobs)
    with quiet_dask(verbose):
        client, cluster = connect(
            opts.dask_address, n,
            timeout_s=float(_option(opts, "dask_timeout_s", CONNECT_TIMEOUT_S)),
            workers_timeout_s=float(_option(opts, "dask_workers_timeout_s",
                                            WORKERS_TIMEOUT_S)),
            verbose=verbose)
        try:
            with parallel_config(backend="dask", client=client):
                yield
        finally:
            client.close()
            if cluster is not None:
                cluster.close()


def pid_alive(pid: int) -> bool:
    """Whether a process of this id exists on this host (one we may not signal counts)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    except OSError as exc:
        return exc.errno != errno.ESRCH
    return True
