# Conda environment for `snakemake --use-conda` users: the postflight package with its
# pinned dependencies (pyproject.toml), installed from this checkout.
channels:
  - conda-forge
dependencies:
  - python>=3.11,<3.14
  - pip
  - pip:
      - -e ../..
