"""Geometry and normals panel: the mesh source, tessellation, normals, and the transform."""

from __future__ import annotations

from pathlib import Path

from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QFileDialog,
    QFormLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QPushButton,
    QVBoxLayout,
)

from ...scene.schema import NormalMatrix, NormalsMode, NormalWeighting, SceneError
from ..widgets import LabeledSlider, Vec3Edit
from .base import Panel, register_panel

MAX_UI_RESOLUTION = 256  # the slider's end; larger values can be typed into a scene file

WEIGHTING_TEXT = {
    NormalWeighting.UNIFORM: "Uniform (as VTK)",
    NormalWeighting.AREA: "Area-weighted",
    NormalWeighting.ANGLE: "Angle-weighted",
}
NORMAL_MATRIX_TEXT = {
    NormalMatrix.INVERSE_TRANSPOSE: "Inverse-transpose (M⁻¹)ᵀ",
    NormalMatrix.MODEL: "Model matrix M (wrong)",
}
NORMALS_TEXT = {
    NormalsMode.COMPUTED: "Computed from faces",
    NormalsMode.FILE: "From the file",
    NormalsMode.ANALYTIC: "Analytic (ideal surface)",
}


@register_panel
class GeometryPanel(Panel):
    title = "Geometry and normals"
    tab_title = "Geometry"
    order = 20
    # a scene of several objects: the selected object's (see SceneController.apply)
    watches = ("mesh", "transform", "objects", "render.normal_matrix", "render.renormalize")

    def __init__(self, ctx):
        super().__init__(ctx)
        from ...scene.sources import BUILTINS

        c = self.controller
        src = self.mesh_box = QGroupBox("Mesh")
        form = QFormLayout(src)
        row = QHBoxLayout()
        self.source = QComboBox()
        for name in BUILTINS:
            self.source.addItem(name, name)
        self.source.activated.connect(self._source_chosen)
        self.open_button = QPushButton("Open...")
        self.open_button.setToolTip("A mesh file: OBJ, PLY, STL, VTK, VTP, VTU, glTF or 3DS")
        self.open_button.clicked.connect(self._open_clicked)
        row.addWidget(self.source, 1)
        row.addWidget(self.open_button)
        form.addRow("Source", row)
        self.resolution = LabeledSlider(
            "", 3, MAX_UI_RESOLUTION, integer=True, tip="segments around (parametric sources only)"
        )
        self.resolution.valueChanged.connect(
            lambda v: c.apply({"mesh": {"resolution": int(v)}}, title="Invalid resolution")
        )
        self.drag_hooks(self.resolution)
        form.addRow("Resolution", self.resolution)
        self.counts = QLabel("")
        form.addRow("", self.counts)
        self.body.addWidget(src)

        nrm = QGroupBox("Normals")
        nform = QFormLayout(nrm)
        self.crease = LabeledSlider(
            "", 0.0, 180.0, 1, tip="edges sharper than this get split normals"
        )
        self.crease.valueChanged.connect(lambda v: c.apply({"mesh": {"crease_angle": v}}))
        self.drag_hooks(self.crease)
        nform.addRow("Crease angle", self.crease)
        self.weighting = QComboBox()
        self.weighting.setToolTip(
            "How face normals are averaged into vertex normals: uniform = the normalised sum "
            "of unit face normals (VTK's vtkPolyDataNormals), area = the sum of unnormalised "
            "face normals, angle = weighted by the corner angle"
        )
        for w, text in WEIGHTING_TEXT.items():
            self.weighting.addItem(text, w.value)
        self.weighting.activated.connect(
            lambda i: c.apply({"mesh": {"normal_weighting": self.weighting.itemData(i)}})
        )
        nform.addRow("Weighting", self.weighting)
        self.mode = QComboBox()
        for m, text in NORMALS_TEXT.items():
            self.mode.addItem(text, m.value)
        self.mode.activated.connect(
            lambda i: c.apply({"mesh": {"normals": self.mode.itemData(i)}}, "Normals unavailable")
        )
        nform.addRow("Normals", self.mode)
        self.normal_matrix = QComboBox()
        self.normal_matrix.setToolTip(
            "How normals follow the model transform M: the inverse transpose (M⁻¹)ᵀ keeps them "
            "perpendicular to the surface; M itself tilts them wrongly under non-uniform "
            "scale (lesson 10)"
        )
        for nmx, text in NORMAL_MATRIX_TEXT.items():
            self.normal_matrix.addItem(text, nmx.value)
        self.normal_matrix.activated.connect(
            lambda i: c.apply({"render": {"normal_matrix": self.normal_matrix.itemData(i)}})
        )
        nform.addRow("Normal matrix", self.normal_matrix)
        self.renormalize = QCheckBox("Renormalise")
        self.renormalize.setToolTip(
            "Divide every normal by its length after the transform and after interpolation; "
            "off, the shading scales with the normals' lengths (lesson 17)"
        )
        self.renormalize.toggled.connect(lambda on: c.apply({"render": {"renormalize": on}}))
        nform.addRow("Unit length", self.renormalize)
        show = QVBoxLayout()
        self.vertex_normals = QCheckBox("Vertex normals  [N]")
        self.vertex_normals.toggled.connect(lambda on: c.set_display(vertex_normals=on))
        self.face_normals = QCheckBox("Face normals")
        self.face_normals.toggled.connect(lambda on: c.set_display(face_normals=on))
        show.addWidget(self.vertex_normals)
        show.addWidget(self.face_normals)
        nform.addRow("Show", show)
        self.length = LabeledSlider("", 0.02, 0.5, 2, tip="as a fraction of the mesh's radius")
        self.length.valueChanged.connect(lambda v: c.set_display(normal_length=v))
        nform.addRow("Length", self.length)
        self.body.addWidget(nrm)

        xf = self.transform_box = QGroupBox("Transform")
        xf.setToolTip("Applied to the mesh: scale, then rotate about x, y, z, then translate")
        col = QVBoxLayout(xf)
        tform = QFormLayout()
        self.scale = Vec3Edit(-100.0, 100.0, 0.1)
        self.scale.valueChanged.connect(lambda v: self._transform("scale", v))
        self.rotate = Vec3Edit(-360.0, 360.0, 5.0, 1)
        self.rotate.valueChanged.connect(lambda v: self._transform("rotate", v))
        self.translate = Vec3Edit(-1e4, 1e4, 0.1)
        self.translate.valueChanged.connect(lambda v: self._transform("translate", v))
        tform.addRow("Scale", self.scale)
        tform.addRow("Rotate x y z °", self.rotate)
        tform.addRow("Translate", self.translate)
        col.addLayout(tform)
        reset = QPushButton("Reset transform")
        reset.clicked.connect(
            lambda: c.apply(
                {"transform": {"scale": [1.0] * 3, "rotate": [0.0] * 3, "translate": [0.0] * 3}}
            )
        )
        col.addWidget(reset)
        self.body.addWidget(xf)
        c.display_changed.connect(lambda _n: self._sync_display())
        self.finish()

    def _open_clicked(self) -> None:
        """A mesh file: the scene's (File > Open mesh), or, among several objects, the
        selected object's, placed and sized as the mesh it replaces."""
        if not self.controller.scene.config.has_objects:
            self.ctx.window.open_mesh_dialog()
            return
        from ...assets import ASSETS
        from ..main_window import OPEN_FILTER

        path, _ = QFileDialog.getOpenFileName(
            self,
            f"A mesh for {self.controller.object.name}",
            str(ASSETS / "meshes"),
            OPEN_FILTER.split(";;", 1)[0] + ";;All files (*)",
        )
        if path:
            self.controller.open_object_mesh(path)

    def _source_chosen(self, i: int) -> None:
        name = self.source.itemData(i)
        if name is None or name.startswith("file:"):
            return
        if not self.controller.open_source(name):
            self.sync(None)

    def _transform(self, key: str, v) -> None:
        if not self.controller.apply({"transform": {key: list(v)}}, "Invalid transform"):
            self.sync(None)

    def sync(self, _changed) -> None:
        from ...scene.sources import BUILTINS, PARAMETRIC

        cfg, obj = self.controller.scene.config, self.controller.object
        m = obj.mesh
        # whose mesh and transform these are, when there are several
        of = f" of {obj.name}" if len(cfg.effective_objects) > 1 else ""
        self.mesh_box.setTitle(f"Mesh{of}")
        self.transform_box.setTitle(f"Transform{of}")
        self.source.blockSignals(True)
        # a file source shows as its own entry at the end of the list
        for i in range(self.source.count() - 1, -1, -1):
            if str(self.source.itemData(i)).startswith("file:"):
                self.source.removeItem(i)
        if m.source in BUILTINS:
            self.source.setCurrentIndex(self.source.findData(m.source))
        else:
            self.source.addItem(f"File: {Path(m.source).name}", f"file:{m.source}")
            self.source.setCurrentIndex(self.source.count() - 1)
            self.source.setToolTip(m.source)
        self.source.blockSignals(False)
        self.resolution.set_value(min(m.resolution, MAX_UI_RESOLUTION))
        self.resolution.setEnabled(m.source in PARAMETRIC)
        self.crease.set_value(m.crease_angle)
        self.weighting.setCurrentIndex(self.weighting.findData(m.normal_weighting.value))
        self.mode.setCurrentIndex(self.mode.findData(m.normals.value))
        r = cfg.render
        self.normal_matrix.setCurrentIndex(self.normal_matrix.findData(r.normal_matrix.value))
        self.renormalize.blockSignals(True)
        self.renormalize.setChecked(r.renormalize)
        self.renormalize.blockSignals(False)
        if cfg.has_objects:
            self.on_frame({})  # the counts of the object now selected
        self.scale.set_value(obj.transform.scale)
        self.rotate.set_value(obj.transform.rotate)
        self.translate.set_value(obj.transform.translate)
        self._sync_display()

    def on_frame(self, _stats: dict) -> None:
        c = self.controller
        if c.scene.config.has_objects:  # the selected object's mesh, as its source made it
            from ...scene.sources import load_mesh

            try:
                nm = load_mesh(c.object.mesh, c.scene.base_dir)  # cached: no second read
            except SceneError:
                return
        else:
            nm = c.renderer.frame.normal_mesh
        if nm is not None:
            text = f"{nm.triangles.shape[0]:,} triangles · {len(nm.positions):,} vertices"
            if text != self.counts.text():
                self.counts.setText(text)

    def _sync_display(self) -> None:
        d = self.controller.display
        for box, on in (
            (self.vertex_normals, d.vertex_normals),
            (self.face_normals, d.face_normals),
        ):
            box.blockSignals(True)
            box.setChecked(on)
            box.blockSignals(False)
        self.length.set_value(d.normal_length)
