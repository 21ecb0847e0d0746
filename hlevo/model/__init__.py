"""The forward model: a design (acceleration profile, pack) in, its metrics out.

- :mod:`.kernel`: the Numba kernels, private behind :mod:`.forward`;
- :mod:`.forward`: ``evaluate``, ``simulate`` and the other validated entry points;
- :mod:`.spaces`: the design spaces, genes to acceleration profiles.

May import: :mod:`hlevo.physics`, :mod:`hlevo.problem`.
"""
