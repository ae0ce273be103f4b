"""The simulated biped (`i3sa sim`): a real rclpy node that stands in for a walking robot (DESIGN section 9)."""
