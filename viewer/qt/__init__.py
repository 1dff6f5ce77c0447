"""The desktop app (PySide6): the only package that imports Qt.

``python -m viewer`` calls :func:`viewer.qt.app.run_app`. The pieces, in
the order a frame flows through them:

- :mod:`.controller`: the scene, its Renderer, display options, file I/O;
- :mod:`.scheduler`: render on demand, once per displayed frame, reference deferred;
- :mod:`.views` (+ :mod:`.difference`): the view-mode registry and its pages;
- :mod:`.viewport`: a QWidget painting a numpy image, with overlay and mouse hooks;
- :mod:`.interaction`, :mod:`.overlays`: camera and light gestures, what is drawn on top;
- :mod:`.panels`: the dock-panel registry and the Shading, Geometry, Lights, Lesson docks;
- :mod:`.main_window`, :mod:`.actions`, :mod:`.statusbar`, :mod:`.export`,
  :mod:`.settings`, :mod:`.dialogs`, :mod:`.theme`.
"""
