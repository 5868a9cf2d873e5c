"""The live view: foxglove messages built from the contract's topics (scene.py) and the
node that serves them (rl_nav_tools.nodes.viz_node)."""
