"""Building result datasets: units from the names, station tables over wind speed."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import xarray as xr

#: unit of a result key, by its suffix (the names carry their units)
_SUFFIX_UNITS = (("_m_s", "m/s"), ("_deg", "deg"), ("_hz", "Hz"), ("_m", "m"), ("_n", "N"),
                 ("_s", "s"), ("_per_s", "1/s"))


def unit_of(key: str) -> str:
    """The unit of a result named with a unit suffix (``vertical_ptp_m`` → ``"m"``).

    Keys without a unit suffix (ratios, counts, flags) are dimensionless: ``"1"``.
    """
    for suffix, unit in sorted(_SUFFIX_UNITS, key=lambda p: -len(p[0])):
        if key.endswith(suffix):
            return unit
    return "1"


def station_dataset(speeds, stations: dict[str, dict[str, np.ndarray]]) -> xr.Dataset:
    """Values at stations over wind speed as a dataset with dimensions (station, speed).

    Parameters
    ----------
    speeds : array_like, shape (m,)
        Wind speeds [m/s].
    stations : dict
        ``{station: {key: array (m,)}}``, the same keys at every station.
    """
    import xarray as xr  # here: xarray (and pandas) take 0.4 s to import

    names = list(stations)
    keys = list(next(iter(stations.values())))
    data = {k: (("station", "speed"), np.array([stations[s][k] for s in names]),
                {"units": unit_of(k)}) for k in keys}
    return xr.Dataset(data, coords={"station": names,
                                    "speed": ("speed", np.asarray(speeds, dtype=float),
                                              {"units": "m/s"})})
