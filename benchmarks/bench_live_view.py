"""What a live view costs the run it draws: the loop with an ``interact.viz.LiveView`` / without.

The run is ``hold_and_press``'s arm (the SMART3-S2 under joint PD + gravity at
``(120, -60, 120)`` deg, its reference swinging joint 1 at 0.2 rad/s, the table below),
one simulated second through :func:`interact.run` at the 1 ms control period, at the
reference physics step (0.1 ms) and at the fast one (1 ms). Each variant is timed on the
wall clock (the view's cost is mostly waiting for the meshcat server, a process of its
own, which a CPU clock would not see); the figures are medians over repeats, and the
ratio is the median with the view over the median without, measured in the same run:

- the default view (25 Hz of simulated time, ``max_cost=0.1``: a frame is skipped when
  drawing it would take the drawing past 10 % of the wall time, so the ratio stays near
  1 / 0.9 = 1.11 whatever a frame costs; the server's own work on the same cores adds
  a little);
- every frame drawn (``max_cost=None``): what 25 frames per simulated second cost.

The first and the last frame of a run are always drawn (some 9 ms together): they are
most of the cost of a run much shorter than a simulated second (``--quick``'s 0.3 s
runs show ratios of 1.2-1.3). A meshcat server is started on localhost for the
measurement (no browser connected; a connected browser adds the server's websocket
writes). Run ``python benchmarks/bench_live_view.py [--quick]``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import interact
from interact.control import JointPDGravity
from interact.sim import FAST_PHYSICS_DT, REFERENCE_PHYSICS_DT, Environment, HalfPlane, Simulator

Q0 = np.radians([120.0, -60.0, 120.0])
TABLE = Environment((HalfPlane([0.0, -0.46], [0.0, 1.0]),))


def _loop(robot: interact.Robot, physics_dt: float, duration: float, viewer=None) -> float:
    """Wall time (s) of one closed-loop run, the plant built outside the timing."""
    sim = Simulator(robot, TABLE, q0=Q0, physics_dt=physics_dt)
    controller = JointPDGravity(
        robot,
        kp=[8000.0, 4000.0, 400.0],
        kd=[600.0, 200.0, 15.0],
        reference=lambda t: Q0 + np.array([0.2 * t, 0.0, 0.0]),
    )
    start = time.perf_counter()
    interact.run(sim, controller, duration, viewer=viewer)
    return time.perf_counter() - start


def main() -> int:
    """Print the table; return 0 (or 1 when the meshcat server cannot start)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="0.3 s runs, 3 repeats")
    quick = parser.parse_args().quick
    duration, repeats = (0.3, 3) if quick else (1.0, 7)
    from meshcat.servers.zmqserver import start_zmq_server_as_subprocess

    from interact.viz import LiveView

    try:
        server, zmq_url, _ = start_zmq_server_as_subprocess()
    except (OSError, RuntimeError) as error:
        print(f"the meshcat server cannot start: {error}")
        return 1
    robot = interact.load_robot("smart3s2")
    try:
        views = {
            "default view (max_cost 0.1)": LiveView(robot, TABLE, zmq_url=zmq_url),
            "every frame (max_cost None)": LiveView(robot, TABLE, max_cost=None, zmq_url=zmq_url),
        }
        print(f"{duration:g} simulated s per run, median of {repeats} (wall clock)")
        for label, physics_dt in (
            ("reference physics 0.1 ms", REFERENCE_PHYSICS_DT),
            ("fast physics 1 ms", FAST_PHYSICS_DT),
        ):
            _loop(robot, physics_dt, 0.05)  # compile and warm up
            bare = statistics.median(_loop(robot, physics_dt, duration) for _ in range(repeats))
            speed = duration / bare
            print(f"{label}: without a view {bare * 1e3:7.1f} ms ({speed:4.1f}x real time)")
            for name, view in views.items():
                times, frames, per_frame = [], [], []
                for _ in range(repeats):
                    times.append(_loop(robot, physics_dt, duration, view))
                    frames.append(view.frames)
                    per_frame.append(view.draw_time_s / max(1, view.frames))
                viewed = statistics.median(times)
                print(
                    f"  {name:<30} {viewed * 1e3:7.1f} ms  ratio {viewed / bare:4.2f}  "
                    f"{statistics.median(frames):5.1f} frames/run "
                    f"({statistics.median(frames) / viewed:5.1f} per wall s), "
                    f"{statistics.median(per_frame) * 1e3:4.1f} ms a frame"
                )
        for view in views.values():
            view.close()
    finally:
        server.kill()
        server.wait()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
