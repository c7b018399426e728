"""Monte Carlo evaluation: baselines, harness, statistics and reporting (issue 8).

ROS-free. ``baselines`` holds the single-robot reference controllers (surge-cast, casting,
pure upwind), ``metrics`` the per-run and per-configuration statistics, ``harness`` the
parallel, resumable runner, ``sweeps`` the standard and quick run sets and ``report`` the
tables and plots written under ``results/``.
"""
