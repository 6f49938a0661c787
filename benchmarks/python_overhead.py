#!/usr/bin/env python3
# Copyright (c) 2026 The vo authors. BSD-3-Clause.
"""Per-frame cost of driving the pipeline from Python against the C++ loop.

C++ side: the Google Benchmark BM_Pipeline/<preset> of
benchmarks/pipeline_benchmark.cpp (an iteration = Reset + kitti-06-000-050,
frame 0 untimed, frames 1..50 timed; its ms_per_frame counter, one OpenCV
thread). Python side: the same loop in this process, on the same frames held
as numpy arrays (read once by vo.KittiSequence), timed with
time.perf_counter(); each frame reads r.T_world_curr (the C++ loop does
DoNotOptimize on it), and vo.set_num_threads(1) as in the C++ benchmark.

The two alternate for --rounds rounds (each about --seconds long) so that the
load of a shared machine hits both alike; the figure is the median over
rounds of each side (min in brackets). A load-independent figure comes with
it: the binding's own cost per call, the wall time of pipe.process() minus
the pipeline's MotionResult.total_ms (which times Process() inside C++), less
the same quantity in the C++ loop (the benchmark's outside_us_per_call
counter: Process()'s own checks and return); what remains is the argument
checks, the no-copy image views, the GIL release and the result object.

    /usr/bin/python3 benchmarks/python_overhead.py [--preset best] [--rounds 5]

Needs the built module on the path (PYTHONPATH=build/python, or
scripts/python_path.sh) and build/benchmarks/pipeline_benchmark.
"""
import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]


def cpp_ms_per_frame(binary, preset, seconds):
    out = subprocess.run([str(binary), f"--benchmark_filter=^BM_Pipeline/{preset}(/|$)",
                          f"--benchmark_min_time={seconds}", "--benchmark_format=json"],
                         check=True, capture_output=True, text=True).stdout
    bench = json.loads(out)["benchmarks"][0]
    return bench["ms_per_frame"], bench["outside_us_per_call"] * 1e-3


def python_ms_per_frame(vo, pipe, frames, seconds):
    """Mean wall ms per timed frame over whole passes, and the mean binding
    cost per call (wall minus MotionResult.total_ms)."""
    timed = 0
    wall = 0.0
    inside = 0.0
    start = time.perf_counter()
    while time.perf_counter() - start < seconds or timed == 0:
        pipe.reset()
        pipe.process(frames[0][0], frames[0][1], frames[0][2])
        t0 = time.perf_counter()
        for left, right, t in frames[1:]:
            c0 = time.perf_counter()
            r = pipe.process(left, right, t)
            c1 = time.perf_counter()
            r.T_world_curr
            inside += (c1 - c0) * 1e3 - r.total_ms
        wall += (time.perf_counter() - t0) * 1e3
        timed += len(frames) - 1
    return wall / timed, inside / timed


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--preset", default="best")
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--seconds", type=float, default=2.0, help="length of each side's round")
    p.add_argument("--data", default=os.environ.get("VO_DATA_DIR", ROOT.parent / "shared" / "data"))
    p.add_argument("--benchmark", default=ROOT / "build" / "benchmarks" / "pipeline_benchmark")
    args = p.parse_args()
    import vo
    vo.set_num_threads(1)
    seq = vo.KittiSequence(pathlib.Path(args.data) / "kitti-06-000-050")
    frames = [(f.left, f.right, f.timestamp) for f in seq]
    pipe = vo.Pipeline.from_config(ROOT / "configs" / f"{args.preset}.yaml", seq.camera)
    cpp, py, binding = [], [], []
    for k in range(args.rounds):
        ms, cpp_outside = cpp_ms_per_frame(args.benchmark, args.preset, args.seconds)
        cpp.append(ms)
        ms, py_outside = python_ms_per_frame(vo, pipe, frames, args.seconds)
        py.append(ms)
        binding.append(py_outside - cpp_outside)
        cost = binding[-1]
        print(f"round {k + 1}: C++ {cpp[-1]:.3f} ms/frame, Python {py[-1]:.3f} ms/frame, "
              f"binding {cost * 1e3:.1f} us/call", file=sys.stderr)
    c, q, b = statistics.median(cpp), statistics.median(py), statistics.median(binding)
    print(f"preset {args.preset}, kitti-06-000-050 frames 1..50, {args.rounds} alternating rounds:")
    print(f"  C++ loop    {c:.3f} ms/frame (min {min(cpp):.3f})")
    print(f"  Python loop {q:.3f} ms/frame (min {min(py):.3f})")
    print(f"  difference  {100 * (q - c) / c:+.2f} % of the C++ loop (medians; mins "
          f"{100 * (min(py) - min(cpp)) / min(cpp):+.2f} %)")
    print(f"  binding     {b * 1e3:.1f} us per process() call = {100 * b / c:.3f} % of a frame")


if __name__ == "__main__":
    main()
