"""Test-session settings shared by every test module."""

import os

# One BLAS thread per process, as the workflow's jobs run (workflow/rules/common.smk): the blind
# tests' two worker processes would otherwise oversubscribe the two cores, and the numbers stay
# those of the workflow.  Set before any test module imports numpy.
for _var in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
