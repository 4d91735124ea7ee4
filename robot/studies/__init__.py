"""Beyond the paper: studies of the reconstructed robot that the paper does not make.

=====================  ===================================================================
``variants``           changes of the law (remedies, the alternatives' building blocks),
                       each a part the paper's controller holds (``changes``)
``imperfect``          a sensor, a delay, a torque limit: wrappers of a controller
``sensing``            measured θ and differenced θ̇, a target known by its samples
``alternatives``       four other laws on the paper's scenario
``comparison``         the five laws measured side by side
``degradation``        model mismatch, payloads, estimates, torque limits
``robustness``         every imperfection on five laws, under two rules
``remedies``           what would make the Fig. 3 claim hold at T = 0.05 s
``convergence``        the sampled run as T → 0; the reconstruction rule
``mechanism``          the Fig. 3 excursions split into their causes
``metrics``            time-to-grasp, accuracy, late d_a, sweeps
``foreign_laws``       Modern Robotics' computed torque as a law of Section 3
``screw_form``         the arm in Modern Robotics' screw form
=====================  ===================================================================

The wing imports the core (:mod:`robot`), never the reverse (``tests/test_structure.py``).
"""
