"""Generalized MDS (Sections 2-4 of the paper): the problem and its options, the stress objectives, the
Armijo line search on the target's triangles, the multiresolution levels with their automatic start,
basin escapes and partial embedding, the dense map, its quality flags and the result object.
"""
