"""Real three-view tracks from OpenCV's chessboard sample images (docs/calibrate.md §Real images).

Inputs: `left01.jpg`, `left02.jpg`, `left03.jpg` and `left_intrinsics.yml` from Debian's
`opencv-doc` package (`/usr/share/doc/opencv-doc/examples/data/`, OpenCV 4.6.0, BSD licence).
Needs `opencv-python-headless` and `numpy` from PyPI. Detects the 9 × 6 inner corners with
sub-pixel refinement, removes the lens distortion published in `left_intrinsics.yml`
(`cv2.undistortPoints` with `P = K`), writes the tracks format of docs/formats.md and prints
the published K:

    python3 scripts/chessboard_tracks.py DATA_DIR solvers/tests/data/chessboard.json
"""
import json
import sys

import cv2
import numpy as np

data, out = sys.argv[1], sys.argv[2]
fs = cv2.FileStorage(f"{data}/left_intrinsics.yml", cv2.FILE_STORAGE_READ)
k = fs.getNode("camera_matrix").mat()
dist = fs.getNode("distortion_coefficients").mat()
views = []
for name in ["left01.jpg", "left02.jpg", "left03.jpg"]:
    gray = cv2.imread(f"{data}/{name}", cv2.IMREAD_GRAYSCALE)
    found, corners = cv2.findChessboardCorners(gray, (9, 6))
    assert found, name
    corners = cv2.cornerSubPix(
        gray, corners, (11, 11), (-1, -1),
        (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 1e-3))
    views.append(cv2.undistortPoints(corners, k, dist, P=k).reshape(-1, 2))
tracks = [[[float(c) for c in views[v][p]] for v in range(3)] for p in range(len(views[0]))]
json.dump({"image_size": [640, 480], "tracks": tracks}, open(out, "w"))
print(len(tracks), "tracks; published K", k.tolist())
