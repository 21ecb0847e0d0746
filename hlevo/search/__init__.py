"""The search: NSGA-II on arrays, the edge stage, the explorer, dominance and picks.

- :mod:`.nsga`: NSGA-II on arrays (pymoo's operators, sorting and crowding);
- :mod:`.edge`: the smallest packs solved one ``Np`` at a time by SLSQP;
- :mod:`.explorer`: the pymoo problem, NSGA-II then the edge stage, its state and frames;
- :mod:`.dominance`: non-dominated fronts and the picks (O1, O2, knee, pseudo-weights);
- :mod:`.forks`: the one way hlevo forks a child, and Ctrl-C held until a step ends.

May import: :mod:`hlevo.physics`, :mod:`hlevo.problem`, :mod:`hlevo.model`. Nothing of run
folders or of the review: a search runs without matplotlib or plotly.
"""
