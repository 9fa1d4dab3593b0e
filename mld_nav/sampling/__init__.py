"""
Sampling-based, map-based comparison planners of the paper (Kamil et al. 2017, Figs. 19-24).

PRM (Kavraki et al. 1996), RRT (LaValle 1998), the randomized bridge builder (Hsu et al. 2003)
and Gaussian sampling (Boor, Overmars & van der Stappen 1999). They know the static map at the
start, plan a path against the robot's inflated footprint, follow it with a differential-drive
path tracker and replan when the scan shows the path blocked. See docs/sampling.md.
"""
