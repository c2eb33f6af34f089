"""FORM LiDAR odometry (Fixed-Lag Odometry with Reparative Mapping) from Python.

The C++ library `form` bound with pybind11; arrays are NumPy arrays.

    import form
    sim = form.Simulator(scene="urban", sensor="vlp16", duration=3.0)
    est = form.Estimator(form.Config(num_threads=1))
    for s in sim:
        pose = est.register_scan(s.points, s.stamp, times=s.times)   # 4x4 world_T_sensor
"""
from ._form import (  # noqa: F401  (re-exported API)
    Aligned,
    AteResult,
    Config,
    Error,
    Estimator,
    EvalReport,
    Features,
    FeatureType,
    Frame,
    MapPoints,
    PoseSet,
    RteResult,
    Scan,
    ScanSource,
    ScanStats,
    SimScan,
    Simulator,
    Trajectory,
    __version__,
    align,
    ate,
    detect_format,
    evaluate,
    extract_features,
    motion_names,
    open_source,
    pose_error,
    read_trajectory,
    rte,
    scene_names,
    sensor_names,
    write_trajectory,
)
from .pipeline import LidarParams, Pipeline  # noqa: F401


def read_scans(path, **options):
    """Iterates the scans of any recording `form run` reads, as form.Frame objects
    (frame.points (rows, cols, 3), frame.times, frame.valid, frame.stamp). Options as
    form.open_source (format, topic, metadata, rows, cols, rate_hz, last_return, ...)."""
    return open_source(path, **options)


def simulate(**options):
    """Yields the form.SimScan objects of a simulated sequence; options as form.Simulator."""
    sim = Simulator(**options)
    for i in range(sim.num_scans):
        yield sim.scan(i)


def run(scans, config=None):
    """Runs an Estimator over (points, stamp) pairs, form.Frame or form.SimScan objects.
    Returns (causal, smoothed) form.Trajectory objects, like `form run`'s
    poses_causal.tum and poses_smoothed.tum. As there, a scan the estimator rejects
    (form.Error) is skipped with a warning."""
    import warnings

    import numpy as np

    est = Estimator(config if config is not None else Config())
    causal_t, causal_p, smoothed = [], [], {}

    def take(pose_set):
        for scan, stamp, pose in zip(pose_set.scan, pose_set.stamp, pose_set.pose):
            smoothed[int(scan)] = (stamp, pose)

    for item in scans:
        if isinstance(item, tuple):
            points, stamp = item
        else:
            points, stamp = item.scan, item.stamp
        try:
            pose = est.register_scan(points, stamp)
        except Error as e:
            warnings.warn(f"form.run: scan at {stamp} skipped: {e}")
            continue
        causal_p.append(pose)
        causal_t.append(stamp)
        take(est.pop_smoothed())
    take(est.pop_smoothed())
    take(est.window_poses())
    if not causal_t:
        raise Error("run: no scan could be registered")
    keys = sorted(smoothed)
    causal = Trajectory(np.array(causal_t), np.array(causal_p))
    smooth = Trajectory(np.array([smoothed[k][0] for k in keys]), np.array([smoothed[k][1] for k in keys]))
    return causal, smooth
