"""The course: one module per notebook, holding that notebook's figures, exercises and experiments.

``start`` (00), ``complex_numbers`` (01), ``quaternions`` (02), ``bone_chains`` (03),
``binding_weights`` (04), ``shader`` (05), ``keyframes`` (06), ``artifacts`` (07), ``speed``
(08), ``inverse_kinematics`` (09), ``real_rigs`` (10), ``blending`` (11) and ``beyond_lbs`` (12);
``gallery`` holds the thesis's figures 13 to 22 (06 draws the pose gallery and the helix).
:mod:`skinlab.course.registry` lists every figure and exercise explicitly; the figure
framework (style, palette, the ``figure`` decorator, ``export``, ``export_many``) is
:mod:`skinlab.course._style`, the exercise engine :mod:`skinlab.course._checking`, and
:mod:`skinlab.course.grading` the summative grader behind ``skinlab grade`` (each answer alone
in a fresh process, on hidden cases).

Imports every layer below it (core, models, formats, render, ui).
"""

from skinlab.course._style import export, export_many

__all__ = ["export", "export_many"]
