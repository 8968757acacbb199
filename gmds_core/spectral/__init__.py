"""The Laplace-Beltrami eigenbasis and what is built on it: commute-time coordinates, wave kernel
signatures, the orientation-aware functional map and the ZoomOut-style refinement of a dense map.
"""
