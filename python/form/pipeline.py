"""An evalio-style pipeline around form.Estimator, so FORM drops into a harness written
for evalio's pipeline interface (names as evalio's `Pipeline`; both the 0.4 style, where
`add_lidar` returns the features and `pose()` is polled, and the 0.5 style, where estimates
are saved and drained with `saved_estimates()`)."""
from dataclasses import dataclass

try:
    import numpy as np
except ImportError:  # `import form` still works; the array functions need NumPy
    np = None

from ._form import Config, Error, Estimator


@dataclass
class LidarParams:
    """The fields of evalio's LidarParams that FORM uses."""

    num_rows: int = 0
    num_columns: int = 0
    min_range: float = 1.0
    max_range: float = 100.0
    rate: float = 10.0
    brand: str = ""
    model: str = ""


def _stamp_seconds(stamp):
    """evalio Stamp (to_sec()), or seconds as a number."""
    if hasattr(stamp, "to_sec"):
        return float(stamp.to_sec())
    return float(stamp)


def _se3_matrix(value):
    """evalio SE3 (rot.qx..qw, trans) or a 4x4 array -> 4x4 float64 array."""
    if hasattr(value, "rot") and hasattr(value, "trans"):
        q = value.rot
        x, y, z, w = float(q.qx), float(q.qy), float(q.qz), float(q.qw)
        n = np.sqrt(x * x + y * y + z * z + w * w)
        x, y, z, w = x / n, y / n, z / n, w / n
        T = np.eye(4)
        T[:3, :3] = [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
        T[:3, 3] = np.asarray(value.trans, dtype=float).reshape(3)
        return T
    T = np.asarray(value, dtype=float)
    if T.shape != (4, 4):
        raise ValueError(f"expected an SE3 or a 4x4 array, got shape {T.shape}")
    return T


def _measurement_arrays(measurement):
    """(points, rings, columns, times) from an evalio LidarMeasurement (points with x, y, z,
    t, row, col) or any object with `points` as an (N, 3) / (rows, cols, 3) array."""
    pts = measurement.points
    if isinstance(pts, np.ndarray):
        return pts, getattr(measurement, "rings", None), getattr(measurement, "columns", None), getattr(measurement, "times", None)
    n = len(pts)
    xyz = np.empty((n, 3), dtype=np.float64)
    rows = np.empty(n, dtype=np.int64)
    cols = np.empty(n, dtype=np.int64)
    times = np.empty(n, dtype=np.float64)
    for i, p in enumerate(pts):
        xyz[i] = (p.x, p.y, p.z)
        rows[i] = p.row
        cols[i] = p.col
        t = p.t
        times[i] = t.to_sec() if hasattr(t, "to_sec") else float(t)
    return xyz, rows, cols, times


class Pipeline:
    """FORM with evalio's pipeline method names.

    p = form.Pipeline()
    p.set_params({"num_threads": 1})                    # returns the unused parameters
    p.set_lidar_params(form.LidarParams(num_rows=16, num_columns=1824))
    p.initialize()
    feats = p.add_lidar(measurement)                     # {"planar": (P,3), "point": (Q,3)} world frame
    p.pose()                                             # 4x4 pose of the last scan
    p.map()                                              # {"planar": (M,3), "point": (K,3)}
    """

    @staticmethod
    def name():
        return "form"

    @staticmethod
    def version():
        from . import __version__

        return __version__

    @staticmethod
    def url():
        return "https://github.com/rpl-cmu/form"  # the method's reference implementation

    @staticmethod
    def default_params():
        return Config().to_dict()

    def __init__(self):
        if np is None:
            raise ImportError("form.Pipeline needs NumPy (Debian: apt-get install python3-numpy)")
        self._params = Config().to_dict()
        self._lidar = LidarParams()
        self._lidar_T_imu = np.eye(4)
        self._estimator = None
        self._pose = np.eye(4)
        self._saved = []

    # --- setters ---
    def set_params(self, params):
        """Takes the known parameters (exact types checked by form.Config); returns the
        unused ones as a dict, as evalio's set_params does."""
        known = set(Config.parameter_names())
        unused = {k: v for k, v in dict(params).items() if k not in known}
        used = {k: v for k, v in dict(params).items() if k in known}
        merged = dict(self._params)
        merged.update(used)
        Config.from_dict(merged).validate()  # raises now rather than at initialize()
        self._params = merged
        return unused

    def set_lidar_params(self, params):
        """num_rows, num_columns, min_range, max_range and rate of an evalio LidarParams
        (or form.LidarParams)."""
        self._lidar = LidarParams(
            num_rows=int(getattr(params, "num_rows", 0)),
            num_columns=int(getattr(params, "num_columns", 0)),
            min_range=float(getattr(params, "min_range", 1.0)),
            max_range=float(getattr(params, "max_range", 100.0)),
            rate=float(getattr(params, "rate", 10.0)),
            brand=str(getattr(params, "brand", "")),
            model=str(getattr(params, "model", "")),
        )

    def set_imu_params(self, params):
        """FORM is LiDAR-only: accepted and ignored."""

    def set_imu_T_lidar(self, imu_T_lidar):
        """Poses are reported in the IMU frame, as evalio's wrappers do."""
        self._lidar_T_imu = np.linalg.inv(_se3_matrix(imu_T_lidar))

    # --- doers ---
    def initialize(self):
        cfg = Config.from_dict(self._params)
        cfg = cfg.replace(min_range=self._lidar.min_range, max_range=self._lidar.max_range)
        self._estimator = Estimator(cfg)

    def add_imu(self, measurement):
        """FORM is LiDAR-only: accepted and ignored."""

    def add_lidar(self, measurement):
        """Registers one scan (an evalio LidarMeasurement: stamp at the sweep start, points
        row major). Returns the scan's features in the world frame as
        {"planar": (P, 3), "point": (Q, 3)} (the evalio 0.4 return value)."""
        if self._estimator is None:
            self.initialize()
        stamp = _stamp_seconds(measurement.stamp)
        xyz, rings, columns, times = _measurement_arrays(measurement)
        rows, cols = self._lidar.num_rows, self._lidar.num_columns
        xyz = np.asarray(xyz)
        if xyz.ndim == 2 and rows > 0 and cols > 0 and xyz.shape[0] == rows * cols:
            # Dense row-major, as evalio promises: the grid is the buffer itself.
            grid = xyz.reshape(rows, cols, 3)
            t = None if times is None else np.asarray(times).reshape(rows, cols)
            world_T_lidar = self._estimator.register_scan(grid, stamp, times=t)
        elif xyz.ndim == 3:
            world_T_lidar = self._estimator.register_scan(xyz, stamp, times=times)
        else:
            if rings is None:
                raise Error(
                    f"add_lidar: {xyz.shape[0]} points is not num_rows x num_columns = {rows} x {cols}, and no rings"
                )
            world_T_lidar = self._estimator.register_scan(
                xyz, stamp, rings=rings, columns=columns, times=times, rows=rows, cols=cols, rate_hz=self._lidar.rate
            )
        self._pose = world_T_lidar @ self._lidar_T_imu
        self._saved.append((stamp, self._pose.copy()))
        f = self._estimator.last_features()
        R, p = world_T_lidar[:3, :3], world_T_lidar[:3, 3]
        return {"planar": f.planar_points @ R.T + p, "point": f.point_points @ R.T + p}

    # --- outputs ---
    def pose(self):
        """The pose of the last scan (IMU frame when set_imu_T_lidar was called), 4x4."""
        return self._pose.copy()

    def saved_estimates(self):
        """(stamp [s], 4x4 pose) of every scan since the last call (evalio 0.5 style)."""
        out, self._saved = self._saved, []
        return out

    def map(self):
        """The world map keypoints: {"planar": (M, 3), "point": (K, 3)}."""
        if self._estimator is None:
            return {"planar": np.empty((0, 3)), "point": np.empty((0, 3))}
        m = self._estimator.world_map()
        pos, kind = m.position, m.type
        return {"planar": pos[kind == 0], "point": pos[kind == 1]}
