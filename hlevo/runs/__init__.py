"""Run folders, as data: written atomically by one writer, read back checked.

- :mod:`.store`: atomic writes, the folder lock, run.json, reuse keys, checkpoints (arrays
  and JSON) and checked reads;
- :mod:`.folder`: ``load_run``, ``Run`` and one subclass per kind of folder;
- :mod:`.explorer`: the explorer's run folder (reused, resumed or computed);
- :mod:`.gradient`: the gradient references' run folders and their stored solves.

May import: :mod:`hlevo.physics`, :mod:`hlevo.problem`, :mod:`hlevo.model`,
:mod:`hlevo.search`, :mod:`hlevo.references`. Nothing of the review: figures are drawn
from a run folder by :mod:`hlevo.review`.
"""
