"""One texture carried along a sequence of frames: in this process or on a Dask cluster.
"""
