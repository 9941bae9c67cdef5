"""Sim-to-real gap diagnosis: where the gap lies (actuation / object dynamics / sensing), which
unmodelled effect of a switchable library explains it on held-out runs, and how far it shrinks.

Modules: ``config`` (GapConfig, config/gap.yaml), ``bags`` (read/split/validate rosbag2, write synthetic
bags), ``stages`` (per-run statistics of each stage), ``effects`` (the candidate library), ``fit``
(simulations, leave-one-out fits, ranking, verdict), ``report`` (report.json / report.html), ``validate``
(blind cases with a withheld effect), ``parallel`` (local processes or a Dask cluster).
"""
