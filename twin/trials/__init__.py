"""Trials: episode datasets, metrics (SR, MSPL, progress, PPL), batch runner, statistics and reports.

Pure python/numpy/scipy: nothing here imports pybullet at module level.
"""
