"""The desktop app (PySide6): the only package that imports Qt.

``python -m viewer`` calls :func:`viewer.qt.app.run_app`. The pieces, in
the order a frame flows through them:

- :mod:`.controller`: the scene, its Renderer, display options, file I/O;
- :mod:`.scheduler`: render on demand, once per displayed frame, reference deferred;
- :mod:`.views` (+ :mod:`.difference`: its page and colour bar): the pages;
  :mod:`.view_modes`: their registry;
- :mod:`.viewport`: a QWidget painting a numpy image, with overlay and mouse hooks;
- :mod:`.interaction`, :mod:`.overlays`: camera and light gestures, what is drawn on top;
  :mod:`.lights`: the light handles (drawn, hit-tested, dragged);
- :mod:`.panels`: the dock-panel registry and the Shading, Geometry, Lights docks;
  :mod:`.docks`: every dock of the window;
- :mod:`.tools` and :mod:`.toolmode`: the analysis tools and the tool mode;
- one subpackage per feature, holding its tool, state, panel, overlay or page:
  :mod:`.profile`, :mod:`.inspector`, :mod:`.slopebreak`, :mod:`.stepper`,
  :mod:`.machband`, :mod:`.lesson`;
- :mod:`.main_window`, :mod:`.actions`, :mod:`.statusbar`, :mod:`.export`,
  :mod:`.settings`, :mod:`.dialogs`, :mod:`.theme`; :mod:`.contexts`: the
  Protocols the pages and panels are typed against.
"""
