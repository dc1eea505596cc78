"""Monte Carlo robustness campaigns (thesis 4.8, 5.5; docs/design.md §7 MC1-MC3) on dask.distributed.

:mod:`.sampling` draws the trials from the campaign file's ranges, :mod:`.runner` runs and persists
them on a dask cluster, :mod:`.report` summarises the persisted trials and draws the figures.
No ROS imports here (pure Python, numpy, dask).
"""
