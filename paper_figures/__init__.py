"""The paper's figures, the CSVs, the claims and the reproduction report, from the runs of
:mod:`robot` and the checks of :mod:`theory` (``python -m paper_figures``).

The pipeline is :mod:`paper_figures.__main__` on the runner of
:mod:`paper_figures.parallel` (a process pool and a run cache): :mod:`.robot_runs` and
:mod:`.theory_figures` declare the runs; one module per figure draws (``fig1_robot``,
``fig2_position_error``, ``fig3_direction_error``, ``fig_controls``, ``fig_hold_modes``,
``fig_long_horizon``, ``fig_theorem32_robot``, ``fig_sweeps``, :mod:`.animation`,
:mod:`.replay3d`); :mod:`.beyond` and :mod:`.comparison` run and tabulate the ``--all``
studies; :mod:`.claims` measures every claim and :mod:`.report` and :mod:`.readme` write
them out. :mod:`.widgets` and :mod:`.explore` are the course's sliders.
"""
