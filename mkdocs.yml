# The documentation site: the pages in docs/ and an API reference built from the docstrings
# (make docs; tests/test_docs.py builds it with --strict).
site_name: prosgrasp
site_description: Reinforcement-learning research framework for grasping with a single-DOF prosthetic hand
docs_dir: docs
site_dir: site
theme:
  name: readthedocs

nav:
  - Home: index.md
  - The simulated hand: model.md
  - The papers in simulation: paper.md
  - Features: features.md
  - Evaluation: evaluation.md
  - Training: training.md
  - Performance: performance.md
  - API reference:
      - reference/index.md
      - envs: reference/envs.md
      - features: reference/features.md
      - agents: reference/agents.md
      - train: reference/train.md
      - eval: reference/eval.md

# The pages link to files outside docs/ (../README.md, ../results/...), which mkdocs cannot
# resolve and would otherwise warn about under --strict, so a link it cannot find is only logged;
# tests/test_docs.py fails on any such link that is not a file in the repository, including a
# broken link between pages.  A missing anchor on a page in docs/ fails the build itself.
validation:
  links:
    not_found: info
    unrecognized_links: info
    anchors: warn

markdown_extensions:
  - toc:
      permalink: true

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            # The docstrings are prose (``literal`` spans, indented "name: meaning" lines), not
            # Google or NumPy sections: render them as Markdown without parsing sections.
            docstring_style: null
            show_source: false
            members_order: source
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            show_if_no_docstring: false
            filters: ["!^_"]
            heading_level: 2
