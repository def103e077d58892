#!/usr/bin/env python3
"""Reference values for crates/metrics, from the real fastdtw 0.3.4 (pure Python).

    python3 -m venv /tmp/mvenv && /tmp/mvenv/bin/pip install numpy cython setuptools
    pip download fastdtw==0.3.4 --no-deps --no-binary :all: -d /tmp/fdtw && cd /tmp/fdtw
    tar xzf fastdtw-0.3.4.tar.gz && cd fastdtw-0.3.4
    /tmp/mvenv/bin/python setup.py build_ext --inplace   # the compiled _fastdtw module
    PYTHONPATH=$PWD /tmp/mvenv/bin/python /work/main/tools/metrics_reference.py \
        > /work/main/crates/metrics/tests/data/reference.json

The shipped _fastdtw.cpp no longer compiles on Python 3.11, hence Cython; without the
build step the compiled cases are left out ("compiled": null) and the pure-Python ones stay.

Series are 3D random walks from a fixed numpy seed, some on a 0.25 m grid so
that DTW meets many exact ties (the predecessor order then decides the path).
The episode section re-runs VLN-CE's measures (habitat_extensions/measures.py
and habitat's nav.py) on hand-made traces with the same formulas.
"""
import json
import math

import numpy as np
import fastdtw as fastdtw_pkg
from fastdtw.fastdtw import dtw, fastdtw  # the pure-Python 0.3.4 module

try:  # the compiled module, where the C++ extension was built (see the docstring)
    from fastdtw._fastdtw import fastdtw as fastdtw_compiled
except ImportError:
    fastdtw_compiled = None

SUCCESS_DISTANCE = 3.0


def euclidean_distance(pos_a, pos_b):
    """VLN-CE's habitat_extensions/measures.py::euclidean_distance."""
    return np.linalg.norm(np.array(pos_b) - np.array(pos_a), ord=2)


def walk(rng, n, grid=False):
    if grid:
        steps = rng.integers(-1, 2, size=(n, 3)) * 0.25
        steps[:, 1] = 0.0
    else:
        steps = rng.normal(scale=0.3, size=(n, 3))
    return (np.cumsum(steps, axis=0) + rng.normal(size=3)).tolist()


def run_or_none(f, x, y, with_path=True, **kw):
    try:
        d, path = f(x, y, dist=euclidean_distance, **kw)
        if not with_path:
            return {"distance": float(d)}
        return {"distance": float(d), "path": [list(p) for p in path]}
    except Exception as e:  # fastdtw itself fails (radius 0 on odd lengths)
        return {"error": type(e).__name__}


def dtw_case(name, x, y):
    case = {"name": name, "x": x, "y": y, "exact": run_or_none(dtw, x, y)}
    for r in (0, 1, 2, 3):
        case["fast_r%d" % r] = run_or_none(fastdtw, x, y, r == 1, radius=r)
    case["compiled"] = None
    if fastdtw_compiled is not None:
        case["compiled"] = {
            "r%d" % r: run_or_none(fastdtw_compiled, x, y, r == 1, radius=r)
            for r in (1, 2, 3)
        }
    return case


def dtw_cases():
    rng = np.random.default_rng(20240611)
    cases = []
    pairs = [(1, 1), (1, 5), (5, 1), (2, 2), (2, 3), (3, 2), (3, 3), (3, 7),
             (4, 4), (5, 8), (7, 13), (10, 10), (16, 31), (25, 60), (33, 47),
             (60, 60), (59, 17), (123, 77), (200, 150), (200, 200),
             (150, 90), (200, 60), (97, 180), (180, 181)]
    for grid in (False, True):
        for n, m in pairs:
            tag = "grid" if grid else "walk"
            cases.append(dtw_case("%s_%dx%d" % (tag, n, m),
                                  walk(rng, n, grid), walk(rng, m, grid)))
    same = walk(rng, 20)
    cases.append(dtw_case("identical_20", same, same))
    cases.append(dtw_case("one_vs_many", walk(rng, 1), walk(rng, 40)))
    cases.append(dtw_case("constant_10x15", [[1.0, 0.0, -2.0]] * 10,
                          walk(rng, 15, True)))
    cases.append(dtw_case("both_constant_9x6", [[0.5, 0.0, 0.5]] * 9,
                          [[0.0, 0.0, 0.0]] * 6))
    return cases


def vlnce_episode(positions, distances, stopped, gt, d0):
    """VLN-CE's measures, step by step as habitat calls them."""
    path_length = 0.0
    for a, b in zip(positions, positions[1:]):
        path_length += euclidean_distance(b, a)
    locations = [positions[0]]
    for p in positions[1:]:
        if p != locations[-1]:
            locations.append(p)
    dtw_distance = fastdtw(locations, gt, dist=euclidean_distance)[0]
    ndtw = np.exp(-dtw_distance / (len(gt) * SUCCESS_DISTANCE))
    ne = distances[-1]
    success = 1.0 if stopped and ne < SUCCESS_DISTANCE else 0.0
    return {
        "distance_to_goal": float(ne),
        "success": success,
        "spl": float(success * (d0 / max(d0, path_length))),
        "ndtw": float(ndtw),
        "sdtw": float(success * ndtw),
        "path_length": float(path_length),
        "oracle_success": float(any(d < SUCCESS_DISTANCE for d in distances)),
        "steps_taken": float(len(positions) - 1),
    }


def follow(rng, gt, n):
    """An agent that loosely follows `gt` on a 0.25 m grid, turning in place."""
    positions = []
    for t in range(n):
        target = np.array(gt[min(len(gt) - 1, t * len(gt) // n)])
        p = np.round((target + rng.normal(scale=0.4, size=3)) * 4) / 4
        p[1] = 0.0
        if positions and rng.random() < 0.4:
            p = np.array(positions[-1])  # a turn: the position does not change
        positions.append(p.tolist())
    return positions


def episode_cases():
    rng = np.random.default_rng(7)
    cases = []
    shapes = [(1, 5), (2, 3), (12, 9), (40, 30), (120, 55), (500, 80), (61, 61)]
    for k, (n, m) in enumerate(shapes):
        gt = walk(rng, m)
        for row in gt:
            row[1] = 0.0
        positions = follow(rng, gt, n)
        goal = gt[-1]
        distances = [float(math.dist(p, goal)) for p in positions]
        d0 = float(math.dist(gt[0], goal)) + 0.5
        stopped = k != 5
        cases.append({
            "name": "episode_%d" % k, "positions": positions,
            "distance_to_goal_m": distances, "stopped": stopped,
            "gt_locations": gt, "d0": d0,
            "expected": vlnce_episode(positions, distances, stopped, gt, d0),
        })
    return cases


print(json.dumps({
    "generator": "tools/metrics_reference.py",
    "fastdtw_module": fastdtw.__module__,
    "compiled_module": fastdtw_compiled and fastdtw_compiled.__module__,
    "fastdtw_version": getattr(fastdtw_pkg, "__version__", "0.3.4"),
    "numpy_version": np.__version__,
    "dtw": dtw_cases(),
    "episodes": episode_cases(),
}))
