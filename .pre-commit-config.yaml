# pre-commit hooks: the fast checks of .ci/run before each commit.
#   pip install pre-commit && pre-commit install
#   pre-commit run --all-files      # once over the whole tree
# ruff's version is the one of constraints/dev.txt; clippy and mypy run from the local toolchain
# and environment (mypy needs the package installed: pip install -e .[test,dev]).
repos:
  - repo: https://github.com/astral-sh/ruff-pre-commit
    rev: v0.17.8
    hooks:
      - id: ruff-check
        files: ^(python|tests|benches)/
      - id: ruff-format
        files: ^(python|tests|benches)/
  - repo: local
    hooks:
      - id: cargo-fmt
        name: cargo fmt
        entry: cargo fmt --all --check
        language: system
        types: [rust]
        pass_filenames: false
      - id: cargo-clippy
        name: cargo clippy
        entry: cargo clippy --workspace --all-targets --locked -- -D warnings
        language: system
        types: [rust]
        pass_filenames: false
      - id: mypy
        name: mypy
        entry: python -m mypy python/mrrotor
        language: system
        types: [python]
        files: ^python/
        pass_filenames: false
