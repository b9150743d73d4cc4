"""photogram.io: every file format photogram reads or writes, and the workspace folder.

Owns the COLMAP-compatible SQLite database (:mod:`.colmap_db`), COLMAP sparse models in text and
binary (:mod:`.colmap_model`), PLY points and meshes, images with their EXIF metadata and video frames,
known-camera files (COLMAP, OpenCV YAML/XML, K matrices, Metashape, Middlebury, Strecha), BAL problems,
Metashape exports, the course's given-matches format, the size limits every reader applies, atomic
writes, and the :class:`~photogram.io.workspace.Workspace` with its stage records. Readers raise
errors that name the file and the problem; writers write atomically. It builds on camera, geometry and
scene (the records it reads and writes) and knows nothing of the stages that use it.
"""
