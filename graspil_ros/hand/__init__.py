"""The simulated Elumotion-like hand: joint and actuator names shared by every layer."""
