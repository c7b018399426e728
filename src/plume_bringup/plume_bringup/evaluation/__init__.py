"""Monte Carlo evaluation: per-run and per-configuration statistics and the comparison report.

ROS-free. ``metrics`` holds the per-run metrics (alpha, team alpha, eps, SPL, the follower's
true errors; computed once per run by :func:`plume_bringup.sweep.run_row`) and the
per-configuration statistics; ``report`` writes the method comparison's tables and plots under
``results/``. The runs themselves are sweeps over mission files (:mod:`plume_bringup.sweep`,
:mod:`plume_bringup.experiments`).
"""
