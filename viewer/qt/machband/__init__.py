"""The Mach-band view (Ctrl+6): the stepped strip and the ramp, with perceived brightness.

- :mod:`.page`: the view page (stimuli, plots, sliders); imported when first chosen,
  as it plots with pyqtgraph.
"""
