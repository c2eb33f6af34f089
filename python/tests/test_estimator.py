import numpy as np
import pytest

import form

from conftest import organized_to_rings


def test_register_tracks_the_ground_truth(sim, sim_scans, one_thread):
    est = form.Estimator(one_thread)
    poses = [est.register_scan(s.points, s.stamp, times=s.times) for s in sim_scans]
    assert est.num_scans == len(sim_scans) == 30
    assert np.allclose(poses[0], np.eye(4))
    gt = sim.ground_truth()
    travelled = np.linalg.norm(gt.poses[-1][:3, 3])
    assert travelled > 10.0
    err_t, err_r = form.pose_error(gt.poses[-1], poses[-1])
    # Sanity bounds only (the C++ tests own the accuracy figures): the estimate follows the drive.
    assert err_t < 0.1 * travelled and err_r < 10.0
    st = est.last_stats
    assert st.scan == 29 and st.planar_features > 0 and st.icp_iterations >= 1
    assert st.to_dict()["planar_features"] == st.planar_features
    assert st.full_lm_iterations >= 1 and st.semilinear_lm_iterations >= 1
    assert st.icp_cycles in (0, 1) and st.to_dict()["full_lm_iterations"] == st.full_lm_iterations
    assert 0.0 <= st.ms_normals <= st.ms_extract and st.to_dict()["ms_normals"] == st.ms_normals
    assert st.feature_fraction == 1.0 and not st.late and not st.icp_budget_stop and not st.lm_budget_stop  # no budget
    # A car: the velocity gate stays shut, so no sweep is deskewed inside the smoother.
    assert st.linked_sweeps == 0 and st.to_dict()["linked_sweeps"] == 0 and not st.velocity_estimated
    assert np.allclose(est.current_pose, poses[-1])


def test_time_budget_cuts_features(sim_scans, one_thread):
    # A budget no computer meets: the fraction of planar features drops to its bound.
    est = form.Estimator(one_thread.replace(time_budget_ms=0.01))
    planar = []
    for s in sim_scans[:10]:
        est.register_scan(s.scan, s.stamp)
        planar.append(est.last_stats.planar_features)
    st = est.last_stats
    assert st.late and st.feature_fraction < 0.5 and st.to_dict()["late"] is True
    assert planar[-1] < planar[0]
    with pytest.raises(form.Error, match="time_budget_ms"):
        form.Estimator(form.Config(time_budget_ms=-1.0))
    assert form.Config().time_budget_spread == 1.5
    with pytest.raises(form.Error, match="time_budget_spread"):
        form.Estimator(form.Config(time_budget_ms=10.0, time_budget_spread=-1.0))


def test_window_smoothed_map_and_features(sim_scans, one_thread):
    est = form.Estimator(one_thread)
    left = []
    for s in sim_scans:
        est.register_scan(s.scan, s.stamp)
        left.append(est.pop_smoothed())
    w = est.window_poses()
    assert len(w) > 0 and w.pose.shape == (len(w), 4, 4) and w.scan.dtype == np.int32
    assert np.all(np.diff(w.stamp) > 0)
    smoothed_scans = np.concatenate([p.scan for p in left])
    # Every scan is either still in the window or has left it exactly once.
    assert sorted(np.concatenate([smoothed_scans, w.scan]).tolist()) == list(range(len(sim_scans)))
    m = est.world_map()
    assert m.position.shape == (len(m), 3) and set(np.unique(m.type)) <= {0, 1}
    assert set(np.unique(m.scan)) <= set(w.scan.tolist())
    f = est.last_features()
    assert f.planar_points.shape == f.planar_normals.shape and len(f) > 0
    assert np.allclose(np.linalg.norm(f.planar_normals, axis=1), 1.0)
    rc = f.planar_row_col
    assert np.array_equal(rc[:, 0] * f.cols + rc[:, 1], f.planar_index)


def test_extract_features_matches_the_estimator(sim_scans, one_thread):
    s = sim_scans[0]
    f = form.extract_features(s.points, one_thread, times=s.times)
    est = form.Estimator(one_thread)
    est.register_scan(s.points, s.stamp, times=s.times)
    g = est.last_features()
    assert len(f.planar_points) > 100
    assert np.array_equal(f.planar_index, g.planar_index)
    assert np.array_equal(f.point_index, g.point_index)
    # Features sit on valid cells of the grid
    assert np.all(s.scan.valid.reshape(-1)[f.planar_index])


def test_points_with_rings_give_the_same_poses(sim_scans, one_thread):
    a, b = form.Estimator(one_thread), form.Estimator(one_thread)
    for s in sim_scans[:5]:
        pa = a.register_scan(s.points, s.stamp, times=s.times)
        xyz, rings, cols, t = organized_to_rings(np.array(s.points), np.array(s.times))
        pb = b.register_scan(xyz, s.stamp, rings=rings, columns=cols, times=t, rows=s.scan.rows, cols=s.scan.cols)
        assert np.array_equal(pa, pb)


def test_form_run_helper(sim_scans, one_thread):
    causal, smoothed = form.run(sim_scans, one_thread)
    assert len(causal) == len(smoothed) == len(sim_scans)
    assert np.array_equal(causal.stamps, [s.stamp for s in sim_scans])
    assert np.array_equal(smoothed.stamps, causal.stamps)


def test_covariances(sim, sim_scans):
    with pytest.raises(form.Error):
        est = form.Estimator(form.Config(num_threads=1))
        est.register_scan(sim_scans[0].scan, sim_scans[0].stamp)
        est.current_covariance()
    cfg = form.Config(num_threads=1, compute_covariance=True)
    est = form.Estimator(cfg)
    left = []
    for s in sim_scans:
        est.register_scan(s.scan, s.stamp)
        P = est.current_covariance()
        if len(left) == 0:
            first = P
        assert P.shape == (6, 6) and np.allclose(P, P.T)
        assert np.linalg.eigvalsh(P).min() > 0
        left.append(est.pop_smoothed())
    assert est.last_stats.ms_covariance > 0
    cov = np.concatenate([p.covariance for p in left if len(p)] + [est.window_poses().covariance])
    assert cov.shape == (len(sim_scans), 6, 6)
    assert np.all(np.linalg.eigvalsh(cov).min(axis=1) > 0)
    # At its own step the first pose carries only its prior: first_pose_sigma^2 I, inflated.
    assert np.allclose(first, cfg.covariance_scale * cfg.first_pose_sigma**2 * np.eye(6), rtol=1e-6)
    # Scan-to-scan uncertainty is far below the uncertainty relative to the world frame.
    prev = est.window_poses().scan[-2]
    R = est.relative_covariance(int(prev))
    assert R.shape == (6, 6) and np.trace(R) < np.trace(est.current_covariance())
