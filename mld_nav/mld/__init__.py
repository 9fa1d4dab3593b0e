"""The MLD (multilayer decision) planner of Kamil et al. 2017."""
