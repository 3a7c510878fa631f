"""What the robot does on the site."""
