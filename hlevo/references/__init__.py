"""The gradient references: the paper's weighted-sum method and the epsilon-constraint
reference (IPOPT through CasADi on a direct transcription of the model).

- :mod:`.gradient`: the NLP (``WeightedSumNLP``), the solves and the designs they give.

May import: :mod:`hlevo.physics`, :mod:`hlevo.problem`, :mod:`hlevo.model`,
:mod:`hlevo.search`. Nothing of run folders or of the review.
"""
