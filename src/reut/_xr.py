"""xarray Datasets of numpy arrays, built without xarray's probe of duck-array libraries.

A Variable made from a plain value makes xarray ask whether it is a dask array; with dask
installed (it is, for the sweeps' clusters) the first such question in a process imports
``dask.array`` and ``scipy.sparse``: about a second of one core, which the first sweep of a
process paid beside its workers (and every first ``to_xarray``). Every array here is already
a numpy array of its final dtype, so each Variable is made on xarray's fast path
(``Variable(..., fastpath=True)``), which takes the array as it is.
"""

from __future__ import annotations

import numpy as np

__all__ = ["dataset"]


def _variable(xr, spec):
    dims, values, *attrs = spec
    dims = (dims,) if isinstance(dims, str) else tuple(dims)
    data = np.asarray(values)
    if data.ndim != len(dims):
        raise ValueError(f"{len(dims)} dimensions {dims} for an array of shape {data.shape}")
    return xr.Variable(dims, data, attrs[0] if attrs else None, fastpath=True)


def dataset(data: dict, coords: dict | None = None, attrs: dict | None = None):
    """``xarray.Dataset(data, coords, attrs)`` where every value of ``data`` and ``coords``
    is a tuple ``(dims, array[, attrs])``."""
    import xarray as xr

    return xr.Dataset({k: _variable(xr, v) for k, v in data.items()},
                      coords={k: _variable(xr, v) for k, v in (coords or {}).items()},
                      attrs=attrs)
