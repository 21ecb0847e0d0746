"""Many runs and their review: seed studies, sweeps, the paper's reproduction, and the
Dask jobs they run on.

- :mod:`.jobs`: explorer runs and gradient solves on a Dask cluster (a local one by default);
- :mod:`.study`: seed studies and their attainment surfaces;
- :mod:`.sweep`: a grid of experiments;
- :mod:`.reproduce`: the paper's tables, reproduced.

May import every package below it, the review included.
"""
