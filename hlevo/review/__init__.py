"""The design review, drawn from run folders: figures, report.md, the HTML pages and the
comparison of runs.

- :mod:`.figures`: matplotlib figures (``Drawing``: drawn beside other work);
- :mod:`.designs`: a chosen design as the review shows it;
- :mod:`.report`: ``report.md``, ``summary.md``, ``picks.csv`` and their figures;
- :mod:`.html`: ``report.html``, ``compare.html``, ``study.html`` (templates, JS and CSS
  as package data in ``assets/``);
- :mod:`.compare`: fronts of several runs side by side.

May import every package below it: :mod:`hlevo.physics`, :mod:`hlevo.problem`,
:mod:`hlevo.model`, :mod:`hlevo.search`, :mod:`hlevo.references`, :mod:`hlevo.runs`.
"""
