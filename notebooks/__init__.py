"""The course: six Jupyter lessons on the paper (the ``.ipynb`` files of this folder) and
the tools that teach with them, installed with the package so that they import without
touching ``sys.path``:

- :mod:`notebooks.checks`: the lessons' checks and claims (copied beside each built lesson,
  where the lessons import it as ``checks``);
- :mod:`notebooks.build`: the teacher's and the student's versions, optionally executed
  (``python -m notebooks.build``);
- :mod:`notebooks.handout`: the student's hand-out, with the answers sealed;
- :mod:`notebooks.build_site`: the course's web site;
- :mod:`notebooks.grade`: the grader of a class's submissions;
- :mod:`notebooks.gradescope_kit`: the same grader packaged for Gradescope.

``exercises.py`` (the reference computations) is the teacher's: ``checks`` loads it where
it finds it beside itself, and a student's hand-out does not hold it.
"""
