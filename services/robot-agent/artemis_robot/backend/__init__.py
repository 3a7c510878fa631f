"""How the agent reaches a body: sensors in, velocity and speech out (simulated world or a Go1)."""
