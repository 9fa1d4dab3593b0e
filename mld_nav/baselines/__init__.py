"""
Classic sensor-based local planners, the paper's comparison baselines.

Each one implements `mld_nav.planner_base.Planner` and is registered by name there:
`bug2` (Lumelsky & Stepanov 1987), `dwa` (Fox, Burgard & Thrun 1997), `vfh` (VFH+, Ulrich &
Borenstein 1998) and `vo` (velocity obstacles, Fiorini & Shiller 1998). Parameters and how they
were tuned: docs/baselines.md.
"""
