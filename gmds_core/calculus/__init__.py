"""The calculus of Section 5-6 on a found map: texture transfer and painting, blending and exaggeration,
ensembles (average shape, caricature), rigid alignment and inversion of a dense map.
"""
