site_name: gocfdr-des
site_description: A discrete-event simulator of wireless robotic fault detection and recovery
docs_dir: docs
site_dir: out/site
strict: true
theme:
  name: material
  features: [navigation.sections, content.code.copy]
hooks:
  - docs/hooks/reference.py
exclude_docs: |
  hooks/
markdown_extensions:
  - tables
  - admonition
  - toc: {permalink: true}
  - pymdownx.superfences
  - pymdownx.snippets: {base_path: ["."], check_paths: true}
nav:
  - Home: index.md
  - Tutorial: tutorial.md
  - Using it:
      - What a run writes: outputs.md
      - Scenarios: scenarios.md
      - Reproducibility: reproducibility.md
  - The model:
      - What the model assumes: model.md
      - Perception: perception.md
      - The recovery SLM: slm.md
      - Trained models: models.md
  - Reference:
      - Scenario file: reference/scenario.md
      - CLI: reference/cli.md
  - Project:
      - Layout: layout.md
      - Benchmarks: benchmarks.md
