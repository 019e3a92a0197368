# Run-time environment of every rule (snakemake --software-deployment-method conda).
# The vsi package itself is imported from the workflow's own folder.
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python>=3.11
  - numba>=0.60
  - numpy>=1.26
  - scipy>=1.11
  - pandas>=2.1
  - pyarrow>=15
  - pyyaml>=6
  - jsonschema>=4
  - matplotlib-base>=3.8
