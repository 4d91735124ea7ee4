"""Sections 4–5 of Zhang & Huang (1985): the reconstructed arm, its dynamics, the controller.

The paper's numbers in robot.paper, velocity–acceleration control (4.4)/(4.9) in
robot.controller, the sampled run in robot.simulate (the continuous one in
robot.continuous), what a run returns in robot.results. Studies beyond the paper (variants
of the law, imperfections, the comparison with other laws, the Fig. 3 mechanism) live in
robot.studies, which imports this core and is never imported by it.
"""
from .paper import PHI0, THETA0
from .model import ArmModel, Joint, Link, paper_robot
from . import dynamics, kinematics
from .backends import BACKENDS, Dynamics, make_dynamics
from .urdf import URDFError, from_urdf, to_urdf

__all__ = ["PHI0", "THETA0", "ArmModel", "Joint", "Link", "paper_robot", "dynamics", "kinematics",
           "BACKENDS", "Dynamics", "make_dynamics", "URDFError", "from_urdf", "to_urdf"]
