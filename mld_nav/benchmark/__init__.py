"""The benchmark: planners x environments x seeds, Table 1, figures and the report."""
