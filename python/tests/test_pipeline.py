"""form.Pipeline with evalio's method names, fed evalio-like objects."""
from types import SimpleNamespace

import numpy as np
import pytest

import form


def measurement(sim_scan, dense=True):
    """An evalio-like LidarMeasurement: stamp with to_sec(), row-major Point objects."""
    pts = np.nan_to_num(np.array(sim_scan.points), nan=0.0).reshape(-1, 3)
    rows, cols = sim_scan.scan.rows, sim_scan.scan.cols
    t = np.array(sim_scan.times).reshape(-1)
    points = [
        SimpleNamespace(x=float(p[0]), y=float(p[1]), z=float(p[2]), t=float(t[i]), row=i // cols, col=i % cols)
        for i, p in enumerate(pts)
        if dense or np.any(p != 0)
    ]
    return SimpleNamespace(stamp=SimpleNamespace(to_sec=lambda: sim_scan.stamp), points=points)


def test_evalio_interface(sim, sim_scans):
    p = form.Pipeline()
    assert p.name() == "form" and p.version() == form.__version__
    defaults = p.default_params()
    assert defaults["max_num_keyscans"] == 50 and defaults["point_feats_per_sector"] == 3
    assert p.set_params({"num_threads": 1, "not_a_form_param": 3}) == {"not_a_form_param": 3}
    with pytest.raises(TypeError):
        p.set_params({"num_threads": 1.5})
    p.set_lidar_params(SimpleNamespace(num_rows=sim.rows, num_columns=sim.cols, min_range=1.0, max_range=100.0, rate=10.0))
    p.set_imu_T_lidar(np.eye(4))
    p.initialize()

    est = form.Estimator(form.Config(num_threads=1))
    for i, s in enumerate(sim_scans[:3]):
        feats = p.add_lidar(measurement(s, dense=(i != 2)))  # the last one sparse: organized from row/col
        ref = est.register_scan(np.nan_to_num(np.array(s.points), nan=0.0), s.stamp, times=s.times)
        assert np.allclose(p.pose(), ref, atol=1e-9)
        assert feats["planar"].shape[1] == 3 and len(feats["planar"]) > 0
    saved = p.saved_estimates()
    assert [st for st, _ in saved] == [s.stamp for s in sim_scans[:3]] and p.saved_estimates() == []
    m = p.map()
    assert m["planar"].shape[1] == 3 and len(m["planar"]) > 0


def test_imu_frame_and_array_measurements(sim_scans):
    p = form.Pipeline()
    p.set_params({"num_threads": 1})
    imu_T_lidar = np.eye(4)
    imu_T_lidar[:3, 3] = [0.1, -0.2, 0.3]
    rot = SimpleNamespace(qx=0.0, qy=0.0, qz=np.sin(0.25), qw=np.cos(0.25))
    p.set_imu_T_lidar(SimpleNamespace(rot=rot, trans=imu_T_lidar[:3, 3]))
    p.set_lidar_params(form.LidarParams())
    p.initialize()
    est = form.Estimator(form.Config(num_threads=1))
    T = None
    for s in sim_scans[:2]:
        p.add_lidar(SimpleNamespace(stamp=s.stamp, points=np.array(s.points), times=np.array(s.times)))
        T = est.register_scan(s.points, s.stamp, times=s.times)
    c, sn = np.cos(0.5), np.sin(0.5)
    imu_T_lidar[:3, :3] = [[c, -sn, 0], [sn, c, 0], [0, 0, 1]]
    assert np.allclose(p.pose(), T @ np.linalg.inv(imu_T_lidar), atol=1e-9)
