"""Simulation: the lift trial (and, built on its snapshot, the action rollouts) in MuJoCo."""
