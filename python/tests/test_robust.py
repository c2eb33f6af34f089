"""Robust matching parameters and the simulator's moving clutter from Python."""
import numpy as np
import pytest

import form


def test_robust_kernel_is_a_string_parameter():
    c = form.Config(robust_kernel="cauchy", robust_scale=2.0)
    assert c.robust_kernel == "cauchy" and c.robust_scale == 2.0
    assert c.to_dict()["robust_kernel"] == "cauchy"
    assert form.Config.from_yaml(c.to_yaml()) == c
    assert "robust_kernel='cauchy'" in repr(c)
    c.robust_kernel = "geman_mcclure"
    assert c.replace(robust_kernel="huber").robust_kernel == "huber"
    with pytest.raises(TypeError, match="robust_kernel"):
        form.Config(robust_kernel=1)
    with pytest.raises(form.Error, match="unknown robust kernel 'tukey'"):
        form.Config(robust_kernel="tukey")
    with pytest.raises(form.Error, match="robust_scale"):
        form.Config(robust_scale=-1.0).validate()


def test_moving_objects_change_the_scans():
    still = form.Simulator(sensor="vlp16", duration=1.0, noise=False)[5]
    busy = form.Simulator(sensor="vlp16", duration=1.0, noise=False, moving_objects=30)[5]
    again = form.Simulator(sensor="vlp16", duration=1.0, noise=False, moving_objects=30)[5]
    assert np.array_equal(busy.points, again.points, equal_nan=True)
    assert not np.array_equal(still.points, busy.points, equal_nan=True)
    with pytest.raises(form.Error, match="outlier_rate"):
        form.Simulator(outlier_rate=0.9)
