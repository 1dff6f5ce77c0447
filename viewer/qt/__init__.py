"""The desktop app (PySide6): the only package that imports Qt.

``python -m viewer`` calls :func:`viewer.qt.app.run_app`. The pieces, in
the order a frame flows through them:

- :mod:`.controller`: the scene, its Renderer, display options, file I/O;
- :mod:`.scheduler`: render on demand, once per displayed frame, reference deferred
  (previewed during a drag, by :mod:`viewer.analysis.preview`'s policy);
- :mod:`.views`: the pages and their context; :mod:`.view_modes`: their registry;
- :mod:`.viewport`: a QWidget painting a numpy image, with overlay and mouse hooks;
- :mod:`.interaction`: camera gestures (and Ctrl+drag lights); :mod:`.overlays`:
  the wireframe, silhouette and normals drawn on top;
- :mod:`.panels`: the dock-panel registry and the Shading, Geometry, Lights docks;
  :mod:`.docks`: every dock of the window;
- :mod:`.tools` and :mod:`.toolmode`: the analysis tools and the tool mode;
- one subpackage per feature, holding its tool, state, panel, overlay or page:
  :mod:`.lights` (the light handles), :mod:`.difference` (the difference view),
  :mod:`.profile`, :mod:`.inspector`, :mod:`.slopebreak`, :mod:`.stepper`,
  :mod:`.machband`, :mod:`.lesson`, :mod:`.code` (the Code dock);
- :mod:`.main_window`, :mod:`.actions`, :mod:`.statusbar`, :mod:`.export`,
  :mod:`.settings`, :mod:`.dialogs`, :mod:`.theme`; :mod:`.contexts`: the
  Protocols the pages and panels are typed against.

Logic that needs no Qt lives in :mod:`viewer.analysis` (tested without a display).
"""
