"""Array validation: wrong shapes, dtypes and layouts raise clean Python exceptions."""
import numpy as np
import pytest

import form

from conftest import organized_to_rings


def test_scan_views_without_copy(sim_scans):
    s = sim_scans[0].scan
    assert s.points.shape == (s.rows, s.cols, 3) and s.points.dtype == np.float32
    assert s.valid.shape == (s.rows, s.cols) and s.valid.dtype == bool
    assert s.times.shape == (s.rows, s.cols)
    assert int(s.valid.sum()) == s.num_valid
    assert not s.points.flags.writeable
    assert s.points.base is not None  # a view into the C++ scan


def test_scan_from_arrays_float32_float64_noncontiguous(sim_scans):
    s = sim_scans[0].scan
    p32 = np.array(s.points)
    a = form.Scan(p32)
    b = form.Scan(p32.astype(np.float64))
    # Non-contiguous: every other column of a twice-as-wide grid.
    wide = np.repeat(p32, 2, axis=1)[:, ::2, :]
    assert not wide.flags.c_contiguous
    c = form.Scan(wide)
    for x in (a, b, c):
        assert x.shape == s.shape
        assert np.array_equal(x.valid, s.valid)
        assert np.array_equal(np.nan_to_num(x.points), np.nan_to_num(s.points))
    t = form.Scan(p32, times=np.array(s.times))
    assert np.array_equal(t.times, s.times)


def test_bad_arrays_raise_value_or_type_errors():
    good = np.ones((4, 8, 3), np.float32)
    with pytest.raises(ValueError, match=r"points: expected shape \(rows, cols, 3\) or \(N, 3\), got \(4, 8, 2\)"):
        form.Scan(np.ones((4, 8, 2)))
    with pytest.raises(ValueError, match="points: expected float32 or float64, got dtype int64"):
        form.Scan(np.ones((4, 8, 3), np.int64))
    with pytest.raises(ValueError, match="float32 or float64"):
        form.Scan(np.ones((4, 8, 3), np.float16))
    with pytest.raises(ValueError, match="points: the array is empty"):
        form.Scan(np.ones((0, 3)), rings=np.zeros(0, int))
    with pytest.raises(ValueError, match="times: expected one time per point"):
        form.Scan(good, times=np.zeros(5))
    with pytest.raises(ValueError, match="rings: .* need per-point ring"):
        form.Scan(np.ones((10, 3)))
    with pytest.raises(ValueError, match=r"rings: expected shape \(10,\)"):
        form.Scan(np.ones((10, 3)), rings=np.zeros(9, int))
    with pytest.raises(ValueError, match="rings: expected an integer array"):
        form.Scan(np.ones((10, 3)), rings=np.zeros(10))
    with pytest.raises(ValueError, match="rings: index -1 at point 0"):
        form.Scan(np.ones((10, 3)), rings=-np.ones(10, int))
    with pytest.raises(ValueError, match="rate_hz"):
        form.Scan(np.ones((10, 3)), rings=np.zeros(10, int), rate_hz=0.0)
    with pytest.raises(form.Error, match="ring 3 out of range for 2 rows"):
        form.Scan(np.ones((10, 3)), rings=np.arange(10) % 4, rows=2)
    with pytest.raises(TypeError, match="points: expected an array, got None"):
        form.Scan(None)
    with pytest.raises((TypeError, ValueError)):
        form.Scan("not an array")
    # All points invalid: the C++ error, as form.Error with its message.
    with pytest.raises(form.Error, match="valid"):
        form.Scan(np.zeros((4, 8, 3)))


def test_estimator_bad_input_leaves_it_usable(sim_scans, one_thread):
    est = form.Estimator(one_thread)
    s0, s1 = sim_scans[0], sim_scans[1]
    est.register_scan(s0.points, s0.stamp, times=s0.times)
    with pytest.raises(ValueError):
        est.register_scan(np.ones((3, 3, 2)), 1.0)
    with pytest.raises(form.Error):  # a stamp not after the previous one
        est.register_scan(s1.points, s0.stamp, times=s1.times)
    with pytest.raises(form.Error):  # a different grid size
        est.register_scan(np.array(s1.points)[:, :100], s1.stamp)
    pose = est.register_scan(s1.points, s1.stamp, times=s1.times)
    assert pose.shape == (4, 4) and est.num_scans == 2


def test_points_with_rings_organize_to_the_same_grid(sim_scans):
    s = sim_scans[0].scan
    xyz, rings, cols, t = organized_to_rings(np.array(s.points), np.array(s.times))
    g = form.Scan(xyz, rings=rings, columns=cols, times=t, rows=s.rows, cols=s.cols)
    assert g.shape == s.shape
    assert np.array_equal(g.valid, s.valid)
    assert np.array_equal(g.points[g.valid], s.points[s.valid])
    assert np.array_equal(g.times[g.valid], s.times[s.valid])
    # float64 and shuffled order give the same grid
    perm = np.random.default_rng(0).permutation(len(xyz))
    h = form.Scan(xyz[perm].astype(np.float64), rings=rings[perm].astype(np.int32), columns=cols[perm],
                  times=t[perm], rows=s.rows, cols=s.cols)
    assert np.array_equal(h.points[h.valid], s.points[s.valid])


def test_pose_arrays_validated():
    with pytest.raises(ValueError, match="4x4"):
        form.pose_error(np.eye(3), np.eye(4))
    with pytest.raises(ValueError, match="not a rotation"):
        form.pose_error(2 * np.eye(4), np.eye(4))
    T = np.eye(4)
    T[0, 3] = 3.0
    assert form.pose_error(np.eye(4), T) == pytest.approx((3.0, 0.0))
