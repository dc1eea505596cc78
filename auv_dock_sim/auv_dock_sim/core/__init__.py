"""auv-dock."""
