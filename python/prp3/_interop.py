"""Shared pieces of the result objects' interop: flat columns that ``pandas.DataFrame``
takes, ``to_pandas`` with pandas optional, and short reprs (shapes and key figures)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np


def split(name: str, values: Any, labels: Sequence[str]) -> dict[str, Any]:
    """Columns of an (N, k) array named ``name`` + each label (``name`` is a format with
    ``{}`` for the label, or a prefix)."""
    a = np.asarray(values)
    fmt = name if "{}" in name else name + "{}"
    return {fmt.format(lab): a[:, i] for i, lab in enumerate(labels)}


def pandas(owner: str) -> Any:
    """The pandas module, or an ImportError that says what needs it and how to get it."""
    try:
        import pandas as pd
    except ImportError as exc:
        raise ImportError(f"{owner}.to_pandas needs pandas: pip install pandas") from exc
    return pd


def frame(
    owner: str, columns: Mapping[str, Any], index: str | None = None, attrs: Mapping[str, Any] | None = None
) -> Any:
    """A DataFrame of ``columns`` (equal lengths), indexed by the column ``index`` when
    given, with ``attrs`` (units, metadata) in ``DataFrame.attrs``."""
    pd = pandas(owner)
    cols = dict(columns)
    idx = pd.Index(cols.pop(index), name=index) if index is not None else None
    df = pd.DataFrame(cols, index=idx)
    df.attrs.update(dict(attrs or {}))
    return df


def span(t: Any) -> str:
    """'N samples over [t0, t1] s' (or 'no samples')."""
    a = np.asarray(t).reshape(-1)
    if a.size == 0:
        return "no samples"
    return f"{a.size} samples over [{float(a[0]):.6g}, {float(a[-1]):.6g}] s"


def point(v: Any) -> str:
    """A vector as '(305, 0, -450)'."""
    return "(" + ", ".join(f"{float(x):.6g}" for x in np.asarray(v).reshape(-1)) + ")"
