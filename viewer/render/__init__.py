"""The software pipeline: transform, clip, rasterize, shade. numpy + numba, no Qt, no VTK.

The contract (``docs/ARCHITECTURE.md``, "Contract: Python API") names both
a package ``viewer.render`` and a function ``viewer.render(scene)``. Python
binds a subpackage as an attribute of its parent on import, so the two
would shadow each other; instead this package
*is* callable: ``viewer.render(scene, shading=None)`` renders with
:func:`viewer.render.pipeline.render`. The kernels load on the first call.
"""

import sys
import types


class _CallablePackage(types.ModuleType):
    def __call__(self, scene, shading=None):
        from .pipeline import render

        return render(scene, shading)


sys.modules[__name__].__class__ = _CallablePackage
