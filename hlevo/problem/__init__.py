"""What is asked: experiment and problem files read into validated records, and the
quantities a designer reads.

- :mod:`.schema`: YAML into validated dataclasses; ``UserError`` and ``ConfigError``;
- :mod:`.quantities`: every metric's label, unit and scale; objectives, constraints and the
  limits a review reads margins against;
- :mod:`.parts`: the problem's parts (route, capsule, cell, propulsion, pack, service sizing);
- :mod:`.config`: the experiment that composes them with the search's settings; loading.

May import: :mod:`hlevo.physics`. Nothing here computes a design.
"""
