"""The lessons: the Lesson dock, the lesson sheet, the lessons' own overlays and live error.

- :mod:`.panel`: the Lesson dock (the list of lessons and the open one's text);
- :mod:`.sheet`: the lesson text beside the views (L, presentation mode);
- :mod:`.overlays`: the halfway vectors and the clip vertices some lessons draw;
- :mod:`.live_error`: the error against the ideal surface, while the scene changes.
"""
