"""Benchmarks (``uvms bench``): the engines and the kinematics, timed side by side."""
