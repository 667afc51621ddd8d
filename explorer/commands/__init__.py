"""explorer/commands package."""
