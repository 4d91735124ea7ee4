"""Sections 4–5 of Zhang & Huang (1985): the reconstructed arm, its dynamics, the controller.

Velocity–acceleration control (4.4)/(4.9) in robot.controller, the sampled run in robot.simulate.
"""
from .model import PHI0, THETA0, ArmModel, Joint, Link, paper_robot
from . import dynamics, kinematics
from .backends import BACKENDS, Dynamics, make_dynamics
from .urdf import URDFError, from_urdf, to_urdf

__all__ = ["PHI0", "THETA0", "ArmModel", "Joint", "Link", "paper_robot", "dynamics", "kinematics",
           "BACKENDS", "Dynamics", "make_dynamics", "URDFError", "from_urdf", "to_urdf"]
