# Copyright (c) 2026 The vo authors. BSD-3-Clause.
"""Shared fixtures: the source tree, the data sets and the built programs.

The ctest entries (tests/python/CMakeLists.txt) set PYTHONPATH to the build's
package folder and VO_RUN / VO_EVAL to the built programs. Data: VO_DATA_DIR,
else <source>/../shared/data; a test whose data is missing is skipped naming
the path.
"""
import os
import pathlib
import shutil

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("VO_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
DATA_DIR = pathlib.Path(os.environ.get("VO_DATA_DIR") or SOURCE_DIR.parent / "shared" / "data")
BEST = SOURCE_DIR / "configs" / "best.yaml"


def program(name):
    """Path of a built program (VO_RUN, VO_EVAL) or skip."""
    path = os.environ.get(name)
    if not path or not os.path.exists(path):
        pytest.skip(f"{name} is not set to a built program (run through ctest)")
    return path


def data(name):
    path = DATA_DIR / name
    if not path.is_dir():
        pytest.skip(f"needs {path}")
    return path


@pytest.fixture
def kitti06():
    return data("kitti-06-000-050")


@pytest.fixture
def euroc_static():
    return data("euroc-v101-static")


def copy_kitti(src, dst, frames):
    """A KITTI folder with the given source frame numbers renumbered from 0
    (images as symbolic links into the shared data: unlink one before writing
    to it; calib, poses and times cut to match)."""
    dst = pathlib.Path(dst)
    for cam in ("image_0", "image_1"):
        (dst / cam).mkdir(parents=True)
        for k, i in enumerate(frames):
            os.symlink(src / cam / f"{i:06d}.png", dst / cam / f"{k:06d}.png")
    shutil.copy(src / "calib.txt", dst / "calib.txt")
    for name in ("poses.txt", "times.txt"):
        if (src / name).exists():
            lines = (src / name).read_text().splitlines()
            (dst / name).write_text("".join(lines[i] + "\n" for i in frames))
    return dst
