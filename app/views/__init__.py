"""What is drawn: the 3D views and what they show (colours, levels, textures, blends), and the 2D plots."""
