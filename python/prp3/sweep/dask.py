"""Dask support (the optional extra ``prp3[dask]``): connect to a scheduler with a bounded
timeout and hand its executor to :func:`prp3.sweep.run`."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from .._arrays import _invalid, number, text
from ..errors import Prp3Error

__all__ = ["SchedulerError", "dask_executor"]


class SchedulerError(Prp3Error, ConnectionError):
    """A Dask scheduler that cannot be reached (or Dask is not installed)."""


@contextmanager
def dask_executor(address: str, timeout: float = 5.0) -> Iterator[Any]:
    """``with dask_executor("tcp://host:8786") as ex: prp3.sweep.run(..., executor=ex)``.

    Parameters
    ----------
    address : str
        The scheduler's address (``tcp://host:port``).
    timeout : float
        Seconds to wait for the connection before :class:`SchedulerError`.
    """
    text("address", address)
    timeout = number("timeout", timeout)
    if not (timeout > 0 and timeout < 1e6):
        raise _invalid("timeout", timeout, "finite and > 0 s")
    try:
        import distributed
    except ImportError as exc:
        raise SchedulerError("a Dask scheduler needs dask: pip install 'prp3[dask]'") from exc
    client_class: Any = distributed.Client
    try:
        client = client_class(address, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as exc:
        raise SchedulerError(f"cannot reach the Dask scheduler at {address!r} within {timeout} s: {exc}") from None
    try:
        yield client.get_executor()
    finally:
        client.close()
