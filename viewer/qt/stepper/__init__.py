"""The scan-conversion stepper (Ctrl+7): one triangle, the scanline algorithm step by step.

- :mod:`.page`: the view page, its keys and the side panel with the step's numbers;
- :mod:`.canvas`: the 16 x 16 board of large pixels it draws on.

The triangle's set-up (lighting, normals) is :mod:`viewer.analysis.stepper_setup`,
the steps themselves :mod:`viewer.analysis.stepper`.
"""
