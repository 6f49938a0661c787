# Copyright (c) 2026 The vo authors. BSD-3-Clause.
"""vo: stereo visual odometry, a C++17 library driven from Python.

The stages (detector, stereo matcher, tracker, outlier rejectors, motion
solvers) run in C++; Python builds pipelines, feeds frames, reads datasets
and evaluates. Images are numpy arrays (2-D, C-contiguous, uint8), passed
without a copy; poses are 4x4 float64 arrays, ``T_a_b`` mapping frame-b
points into frame a (``T_prev_curr``: the current camera in the previous
camera's frame).

    import vo
    seq = vo.KittiSequence("kitti/06")
    pipe = vo.Pipeline.from_config("configs/best.yaml", seq.camera)
    for left, right, t, T_gt in seq:
        r = pipe.process(left, right, t)
    print(pipe.T_world_curr)

    summary = vo.run("configs/best.yaml", kitti="kitti/06", out="out/k06")
    vo.evaluate("kitti/06/poses.txt", "out/k06/trajectory_kitti.txt")["t_err_pct"]

Many sequences on a Dask cluster: ``python3 -m vo.batch --help``.
Errors raise subclasses of vo.Error (also ValueError, FileNotFoundError, ...)
carrying the library's message. See docs/python.md.
"""

from ._vo import (  # noqa: F401  (the public API)
    DataLossError,
    Error,
    EurocSequence,
    FailedPreconditionError,
    Frame,
    InternalError,
    InvalidArgumentError,
    KittiSequence,
    MotionResult,
    NotFoundError,
    OutOfRangeError,
    Pipeline,
    StereoCamera,
    UnimplementedError,
    evaluate,
    load_plugin,
    loaded_plugins,
    run,
    set_num_threads,
    stages,
)

# help() and repr() name the public module, not the extension.
for _cls in (Error, EurocSequence, Frame, KittiSequence, MotionResult, Pipeline, StereoCamera):
    _cls.__module__ = "vo"
del _cls

__all__ = [
    "DataLossError", "Error", "EurocSequence", "FailedPreconditionError", "Frame",
    "InternalError", "InvalidArgumentError", "KittiSequence", "MotionResult", "NotFoundError",
    "OutOfRangeError", "Pipeline", "StereoCamera", "UnimplementedError", "evaluate",
    "load_plugin", "loaded_plugins", "run", "set_num_threads", "stages",
]
