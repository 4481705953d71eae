"""The PNG plots draw a long series through its min/max envelope per pixel column
(hydrofmu.master.plot.envelope): the extremes the plot shows are the data's, exactly, in every
column, and the CSV keeps every row."""
from __future__ import annotations

import numpy as np
import pytest

from hydrofmu.master.plot import COLUMNS, envelope, result_figure
from hydrofmu.master.results import Result


def _series(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A swing with noise and two narrow spikes (an overspeed and a nadir, one sample each)."""
    rng = np.random.default_rng(seed)
    time = np.linspace(0.0, 600.0, n)
    values = 1.0 + 0.02 * np.sin(time / 7.0) + 1e-4 * rng.standard_normal(n)
    values[rng.integers(n)] += 0.3
    values[rng.integers(n)] -= 0.2
    return time, values


@pytest.mark.parametrize("n, seed", [(60001, 1), (10 ** 5 + 7, 2), (4 * COLUMNS + 1, 3)])
def test_the_envelope_keeps_every_columns_extremes_in_time_order(n, seed):
    time, values = _series(n, seed)
    t, v = envelope(time, values)
    assert len(v) <= 4 * COLUMNS + 2
    assert np.all(np.diff(t) > 0)  # a subset, in time order
    assert v.max() == values.max() and v.min() == values.min()
    assert t[0] == time[0] and t[-1] == time[-1]
    edges = np.linspace(0, n, COLUMNS + 1).astype(int)
    for start, stop in zip(edges[:-1], edges[1:]):
        inside = (t >= time[start]) & (t <= time[stop - 1])
        assert v[inside].max() == values[start:stop].max()
        assert v[inside].min() == values[start:stop].min()


def test_a_short_series_is_drawn_whole():
    time, values = _series(4 * COLUMNS, 4)
    t, v = envelope(time, values)
    assert t is time and v is values


def test_the_plot_shows_the_datas_peaks_with_far_fewer_points():
    time, speed = _series(60001, 5)
    _, gate = _series(60001, 6)
    result = Result(["time", "rotor.speed", "governor.gate"], np.column_stack([time, speed,
                                                                              gate]))
    figure = result_figure(result, ["rotor.speed", "governor.gate"])
    lines = {line.get_label(): line for axis in figure.axes for line in axis.get_lines()}
    for name, data in (("rotor.speed", speed), ("governor.gate", gate)):
        ydata = np.asarray(lines[name].get_ydata())
        assert ydata.max() == data.max() and ydata.min() == data.min()
        assert len(ydata) <= 4 * COLUMNS + 2
    import matplotlib.pyplot as plt

    plt.close(figure)
