"""Research commands on the simulator's physics, and the data in ``results/`` they made.

Each is ``python -m eval.experiments.<name> ...`` (``--help`` for its options).  Every physical
override is a parameter object handed to the library (``eval.paper.PaperProtocol``,
``envs.hand_model.HandParameters`` and per-material ``cup_overrides`` of ``envs.cups.CupParameters``
fields); none changes a module's attributes.

- ``calibrate``: both papers' protocols under one configuration's overrides, one JSON line out.
- ``runner``: ``calibrate`` on many configurations, two at a time, appending to a .jsonl file.
- ``independence``: the protocols on several seeds and with every knock a sample later
  (``results/paper_seeds/``).
- ``knock_phases``: one trial over 8 knock times a quarter sample apart.
- ``margin_oracle``: a grip a fixed margin over the true holding force (an upper bound).
- ``load_follow``: a rule that adds grip as the FSR-read load (``features.load``) grows.

The v0 physics' searches (``results/calibration_search/``, ``results/placement_check/``) were
made by commands retired with ``ProstheticGrasp-v0``'s wall texture; their READMEs say where to
rerun them.
"""
