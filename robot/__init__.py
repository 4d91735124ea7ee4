"""Sections 4–5 of Zhang & Huang (1985): the reconstructed arm, its kinematics and dynamics.

The controller (4.4)/(4.9) and the sampled simulation are not built yet.
"""
from .model import PHI0, THETA0, ArmModel, Joint, Link, paper_robot
from . import dynamics, kinematics

__all__ = ["PHI0", "THETA0", "ArmModel", "Joint", "Link", "paper_robot", "dynamics", "kinematics"]
