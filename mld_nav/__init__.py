"""mld_nav: the MLD local planner for dynamic environments (Kamil et al. 2017), ROS 2 Jazzy."""

__version__ = '0.1.0'
