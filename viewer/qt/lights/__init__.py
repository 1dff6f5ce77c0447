"""The light handles: the lights drawn over the software views and moved with the mouse.

- :mod:`.handles`: where each handle is drawn, which one is under the cursor,
  and the drag that turns (directional) or slides (point) its light.
"""
