"""The course: each notebook's figures, exercises and experiments, and their registries.

Imports every layer below it (core, models, formats, render, ui). The figure framework and
style live in :mod:`skinlab.course.figures`, the exercise engine in
:mod:`skinlab.course._checking`.
"""
