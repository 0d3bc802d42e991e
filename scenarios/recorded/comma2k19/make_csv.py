"""Convert comma2k19's example segment into the CSV log a [recording] table reads.

    python scenarios/recorded/comma2k19/make_csv.py PATH/TO/comma2k19 [--out drive.csv]

PATH is a checkout of https://github.com/commaai/comma2k19 (MIT licence, copyright 2018
comma.ai); the segment is ``Example_1/b0c9d2329ad1606b|2018-08-02--08-34-47/40``. A bare git
directory works too (the files are then read with ``git show HEAD:...``).

Each channel keeps its own time stamps (an empty cell where a channel has no sample: the CAN
speed and steering at 83 Hz on average, irregularly spaced; the IMU at 104 Hz), times
in s from the segment's first sample. Nothing is filtered, resampled or calibrated: the gyro is
``gyro_uncalibrated`` (bias included, as a logger sees it), Android's own bias estimate
(``gyro_bias``) is written beside it as three extra columns at the rows where it changes
(and at the first and last IMU row), for checking the bias estimate, not for the replay.
Precision: time 1 us, speed 1e-4 m/s (the CAN's step is 6.9e-4 m/s), steering 0.1 deg (its
step), specific force 1e-4 m/s^2 (the sensor's step is 2.4e-3 m/s^2), gyro 1e-6 rad/s (its
step is 1.2e-3 rad/s).
"""

from __future__ import annotations

import argparse
import io
import subprocess
from pathlib import Path

import numpy as np

SEGMENT = "Example_1/b0c9d2329ad1606b|2018-08-02--08-34-47/40/processed_log"
#: (CSV column, comma2k19 file under the segment, column of a (n, k) array, decimals)
CHANNELS = (
    ("speed_m_s", "CAN/speed", 0, 4),
    ("steering_deg", "CAN/steering_angle", None, 1),
    ("acc_x", "IMU/accelerometer", 0, 4),
    ("acc_y", "IMU/accelerometer", 1, 4),
    ("acc_z", "IMU/accelerometer", 2, 4),
    ("gyro_x", "IMU/gyro_uncalibrated", 0, 6),
    ("gyro_y", "IMU/gyro_uncalibrated", 1, 6),
    ("gyro_z", "IMU/gyro_uncalibrated", 2, 6),
    ("android_gyro_bias_x", "IMU/gyro_bias", 0, 6),
    ("android_gyro_bias_y", "IMU/gyro_bias", 1, 6),
    ("android_gyro_bias_z", "IMU/gyro_bias", 2, 6),
)


def load(root: Path, name: str) -> np.ndarray:
    """One .npy file of the segment, from a checkout or a bare git directory."""
    path = root / SEGMENT / name
    if path.is_file():
        return np.load(path, allow_pickle=False)
    data = subprocess.run(["git", "-C", str(root), "show", f"HEAD:{SEGMENT}/{name}"],
                          capture_output=True, check=True).stdout
    return np.load(io.BytesIO(data), allow_pickle=False)


def _changes(values: np.ndarray) -> np.ndarray:
    """Rows where a slowly updated channel (Android's bias) changes, plus the last one."""
    keep = np.ones(len(values), dtype=bool)
    keep[1:] = np.any(np.diff(values, axis=0) != 0, axis=1)
    keep[-1] = True
    return keep


def convert(root: Path) -> str:
    series: dict[str, tuple[np.ndarray, np.ndarray, int]] = {}
    for column, source, index, decimals in CHANNELS:
        t = load(root, f"{source}/t")
        v = load(root, f"{source}/value")
        v = v if index is None else v.reshape(len(t), -1)[:, index]
        if source == "IMU/gyro_bias":
            keep = _changes(load(root, f"{source}/value").reshape(len(t), -1))
            t, v = t[keep], v[keep]
        series[column] = (t, v.astype(float), decimals)
    t0 = min(float(t[0]) for t, _, _ in series.values())
    stamps = np.unique(np.concatenate([np.round(t - t0, 6) for t, _, _ in series.values()]))
    cells = np.full((len(stamps), len(CHANNELS)), "", dtype=object)
    for j, (column, _, _, _) in enumerate(CHANNELS):
        t, v, decimals = series[column]
        rows = np.searchsorted(stamps, np.round(t - t0, 6))
        cells[rows, j] = [f"{x:.{decimals}f}" for x in v]
    lines = ["t," + ",".join(c[0] for c in CHANNELS)]
    lines += [f"{s:.6f}," + ",".join(row) for s, row in zip(stamps, cells)]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("comma2k19", type=Path, help="checkout of commaai/comma2k19")
    parser.add_argument("--out", type=Path, default=Path(__file__).with_name("drive.csv"))
    args = parser.parse_args()
    text = convert(args.comma2k19)
    header = ("# comma2k19 (MIT licence, copyright 2018 comma.ai), segment "
              "b0c9d2329ad1606b|2018-08-02--08-34-47/40: CAN speed (m/s) and steering angle "
              "(deg), IMU in [forward, right, down] axes: accelerometer specific force (m/s^2), "
              "gyro_uncalibrated (rad/s), Android's gyro_bias (rad/s). "
              "Made by scenarios/recorded/comma2k19/make_csv.py\n")
    args.out.write_text(header + text, encoding="utf-8")
    print(f"wrote {args.out} ({args.out.stat().st_size / 1e3:.0f} kB)")


if __name__ == "__main__":
    main()
