"""Mouse tools on the views: seed pairs, the mask brush, and the routing of mouse events to them."""
