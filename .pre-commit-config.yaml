# Lint and format with ruff, configured in pyproject.toml ([tool.ruff]).
#   pip install pre-commit && pre-commit install     (then it runs on every commit)
#   pre-commit run --all-files                       (the whole tree once)
repos:
  - repo: https://github.com/astral-sh/ruff-pre-commit
    rev: v0.17.8
    hooks:
      - id: ruff-check
      - id: ruff-format
