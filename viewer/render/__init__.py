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

from .kernelcache import forget_stale_kernels

# before any kernel loads: compiled code of changed sources is deleted (numba itself does
# not notice a change in a helper another file inlines; kernelcache.forget_stale_kernels)
forget_stale_kernels()


class _CallablePackage(types.ModuleType):
    def __call__(self, scene, shading=None):
        from .pipeline import render

        return render(scene, shading)


sys.modules[__name__].__class__ = _CallablePackage
