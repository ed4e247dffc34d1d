"""The PyBullet digital twin of the Finder TurtleBot2 setup. Every pybullet call lives here."""
