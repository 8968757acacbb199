"""Files in and out: meshes (with their defect checks), texture images, vertex files, textured OBJ export and
benchmark ground-truth formats. Depends only on the mesh layer.
"""
