"""Research commands for issue 4's calibration, and the data in ``results/`` they made.

Each is ``python -m eval.experiments.<name> ...`` (``--help`` for its options); the commands that
made each data file are in ``results/calibration_search/README.md`` and
``results/placement_check/README.md``.  Every physical override is a parameter object handed to
the library (``eval.paper.PaperProtocol``, ``envs.hand_model.HandParameters`` and per-material
``cup_overrides`` of ``envs.cups.CupParameters`` fields); none changes a module's attributes.

- ``calibrate``: both papers' protocols under one configuration's overrides, one JSON line out.
- ``search``, ``grid``, ``product``, ``levers``: ``calibrate`` on many configurations, two at a
  time (``runner``), appending to a .jsonl file; ``levers --table`` prints its lines as a table.
- ``summarize``: what the searches found, read off their .jsonl files.
- ``knock_phases``: one trial over 8 knock times a quarter sample apart.
- ``rest_phases``: where the thumb's pad rests on the wall's texture after the hand-over.
- ``placement_check``: the controllers on held-out episodes, placed at phase 0 and by a draw.
"""
